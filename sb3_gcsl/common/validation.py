"""Checks of user-given numbers, shared by every constructor, so that a bad value gets the same clear error everywhere."""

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
