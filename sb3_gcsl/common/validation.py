"""Checks of user-given numbers, shared by every constructor, so that a bad value gets the same clear error everywhere."""

import argparse
from numbers import Real
from typing import Any

import numpy as np


def is_int(value: Any) -> bool:
    """:return: whether ``value`` is an int (Python's or numpy's), not a bool"""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_real(value: Any) -> bool:
    """:return: whether ``value`` is a real number (int or float, Python's or numpy's), not a bool"""
    return isinstance(value, (Real, np.number)) and not isinstance(value, (bool, np.bool_, complex, np.complexfloating))


def check_int(name: str, value: Any, low: int | None = None, allow_none: bool = False) -> None:
    """
    Raise a ``TypeError`` unless ``value`` is an int (or None, where allowed), a ``ValueError`` if it is below ``low``.

    :param name: the argument's name, for the message
    :param value: the value given
    :param low: smallest valid value (None: no bound)
    :param allow_none: whether None is valid
    """
    if value is None and allow_none:
        return
    if not is_int(value):
        raise TypeError(f"{name} must be {'None or ' if allow_none else ''}an int, got {value!r}.")
    if low is not None and value < low:
        raise ValueError(f"{name} must be at least {low}, got {value}.")


def check_layer_sizes(name: str, value: Any, allow_none: bool = True) -> None:
    """
    Raise a ``ValueError`` unless ``value`` is a list of positive layer sizes (or None, where allowed).

    :param name: the argument's name, for the message
    :param value: the value given
    :param allow_none: whether None is valid
    """
    if value is None and allow_none:
        return
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__") or not all(is_int(n) and n > 0 for n in value):
        default = " (or None for the default)" if allow_none else ""
        raise ValueError(f"{name} must be a list of positive layer sizes such as [400, 300]{default}, got {value!r}.")


def _parse_int(text: str, low: int, requirement: str) -> int:
    """
    The integer a command line option gives, or an ``argparse.ArgumentTypeError`` (argparse names the option).
    Integers (``20000``, ``20_000``) and whole numbers in float notation (``2e4``, ``20000.0``) are accepted, so
    that a budget is written the same way everywhere; ``2.5`` or ``1e-3`` are refused, never rounded.

    :param text: the option's value as typed
    :param low: smallest valid value
    :param requirement: what a valid value is, for the message
    :return: the integer
    """
    try:
        value = int(text)
    except ValueError:
        try:
            number = float(text)
        except ValueError:
            number = float("nan")
        value = int(number) if number.is_integer() else None
    if value is None or value < low:
        raise argparse.ArgumentTypeError(f"must be {requirement} (such as 20000 or 2e4), got {text!r}")
    return value


def positive_int(text: str) -> int:
    """
    ``argparse`` type of an option that counts something that must happen at least once (steps, episodes).

    :param text: the option's value as typed
    :return: the integer, at least 1
    """
    return _parse_int(text, 1, "a positive integer")


def non_negative_int(text: str) -> int:
    """
    ``argparse`` type of an integer option that may be 0 (a number of random steps, a seed).

    :param text: the option's value as typed
    :return: the integer, at least 0
    """
    return _parse_int(text, 0, "an integer >= 0")


def non_negative_float(text: str) -> float:
    """
    ``argparse`` type of a finite real option that may be 0 (a noise level).

    :param text: the option's value as typed
    :return: the number, finite and at least 0
    """
    try:
        value = float(text)
    except ValueError:
        value = None
    if value is None or not 0 <= value < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value
