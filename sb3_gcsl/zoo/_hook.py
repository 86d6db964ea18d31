"""
Import hook that registers GCSL in the RL Baselines3 Zoo.

rl_zoo3 has no plugin mechanism: ``--algo`` choices are the keys of ``rl_zoo3.utils.ALGOS`` and Optuna samplers
live in ``rl_zoo3.hyperparams_opt.HYPERPARAMS_SAMPLER`` / ``HYPERPARAMS_CONVERTER``; ``rl_zoo3.exp_manager`` gets a
fix that makes ``--trial-id 0`` work for GCSL. ``sb3_gcsl_zoo.pth`` installs the finder of the top-level module
``_sb3_gcsl_zoo`` at every interpreter start; when one of the modules of :data:`REGISTRATIONS` is imported, it imports
this module and defers to :func:`find_spec`, which finds the real module and wraps its loader so that the
registration runs right after the module has executed, before anyone can read the dicts. An interpreter that never
imports rl_zoo3 never imports this module, nor sb3_gcsl. Without the hook, the same takes two lines (docs/zoo.md).
"""

import functools
from collections.abc import Callable, Sequence
from importlib.machinery import ModuleSpec, PathFinder
from types import ModuleType
from typing import Any

# The --algo names this hook adds
ZOO_ALGOS = ("gcsl", "wgcsl", "hgcsl")


def _register_algorithm(utils: ModuleType) -> None:
    """
    Add ``gcsl``, ``wgcsl`` and ``hgcsl`` to ``rl_zoo3.utils.ALGOS`` (the dict ``train``, ``enjoy`` and ``exp_manager`` share).

    :param utils: the freshly executed ``rl_zoo3.utils``
    """
    from sb3_gcsl import GCSL, HGCSL, WGCSL

    utils.ALGOS["gcsl"] = GCSL
    utils.ALGOS["wgcsl"] = WGCSL
    utils.ALGOS["hgcsl"] = HGCSL


def _register_sampler(hyperparams_opt: ModuleType) -> None:
    """
    Add the GCSL sampler (``-optimize``) and converter (``--trial-id``) to ``rl_zoo3.hyperparams_opt``, for every
    algorithm of :data:`ZOO_ALGOS` (it samples GCSL's hyperparameters, which WGCSL and HGCSL share; their own keep
    their defaults).

    :param hyperparams_opt: the freshly executed ``rl_zoo3.hyperparams_opt``
    """
    from sb3_gcsl.zoo.sampler import convert_gcsl_params, sample_gcsl_params

    for algo in ZOO_ALGOS:
        hyperparams_opt.HYPERPARAMS_SAMPLER[algo] = sample_gcsl_params
        hyperparams_opt.HYPERPARAMS_CONVERTER[algo] = convert_gcsl_params


class _TrialIndex(int):
    """A trial index that is true also when it is 0; it indexes ``study.trials`` as the plain int does."""

    def __bool__(self) -> bool:
        return True


def _register_trial_zero(exp_manager: ModuleType) -> None:
    """
    Make ``--trial-id 0`` load trial 0 for ``--algo gcsl`` (and ``wgcsl``, ``hgcsl``). rl_zoo3 2.9.2 loads a stored trial only
    ``if self.storage and self.study_name and self.trial_id``, which skips trial 0 without a word; after
    ``ExperimentManager.__init__``, a ``trial_id`` of 0 becomes a :class:`_TrialIndex` 0, which is true.
    Other algorithms keep rl_zoo3's behaviour.

    :param exp_manager: the freshly executed ``rl_zoo3.exp_manager``
    """
    manager = exp_manager.ExperimentManager
    init = manager.__init__

    @functools.wraps(init)
    def __init__(self: Any, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **kwargs)
        if self.algo in ZOO_ALGOS and self.trial_id == 0:
            self.trial_id = _TrialIndex(0)

    manager.__init__ = __init__


REGISTRATIONS: dict[str, Callable[[ModuleType], None]] = {
    "rl_zoo3.utils": _register_algorithm,
    "rl_zoo3.hyperparams_opt": _register_sampler,
    "rl_zoo3.exp_manager": _register_trial_zero,
}


class _RegisteringLoader:
    """
    Loader that runs the module's own loader, then a registration on the executed module.
    Every other loader attribute (``get_source``, ``get_code``, ``is_package``, ...) is the wrapped loader's.

    :param loader: the module's loader
    :param register: called with the module once it has executed
    """

    def __init__(self, loader: Any, register: Callable[[ModuleType], None]) -> None:
        self.loader = loader
        self.register = register

    def create_module(self, spec: ModuleSpec) -> ModuleType | None:
        return self.loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self.loader.exec_module(module)
        self.register(module)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.loader, name)


def find_spec(fullname: str, path: Sequence[str] | None, target: ModuleType | None = None) -> ModuleSpec | None:
    """
    ``MetaPathFinder.find_spec`` for the modules of :data:`REGISTRATIONS`: the spec the path-based finder gives,
    with its loader wrapped to register GCSL after execution.

    :param fullname: a key of :data:`REGISTRATIONS`
    :param path: the parent package's ``__path__`` (``rl_zoo3.__path__``)
    :param target: the module being reloaded, if any
    :return: the wrapped spec, or None (the next finders then look) if the path-based finder finds nothing
    """
    spec = PathFinder.find_spec(fullname, path, target)
    if spec is None or spec.loader is None:
        return spec
    spec.loader = _RegisteringLoader(spec.loader, REGISTRATIONS[fullname])
    return spec
