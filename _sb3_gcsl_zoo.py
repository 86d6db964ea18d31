"""
Entry point of sb3-gcsl's rl_zoo3 import hook, run at every interpreter start by ``sb3_gcsl_zoo.pth`` (docs/zoo.md).

A top-level module, outside the ``sb3_gcsl`` package, so that starting Python imports neither sb3_gcsl nor torch: the
``.pth`` line (:data:`PTH_LINE`) calls :func:`install`, which puts a :class:`Sb3GcslZooFinder` at the front of
``sys.meta_path``. The finder answers ``None`` (look elsewhere) for every import except the rl_zoo3 modules of
:data:`PATCHED_MODULES`; for those it hands over to :func:`sb3_gcsl.zoo._hook.find_spec`, which registers GCSL in the
module right after it has executed. It imports nothing (``sys`` is always loaded), since it runs in every
interpreter of the environment.
"""

import sys

#: The file that installs the hook, in site-packages
PTH_NAME = "sb3_gcsl_zoo.pth"
#: The whole .pth file: ``site`` executes its lines that start with ``import``
PTH_LINE = "import _sb3_gcsl_zoo; _sb3_gcsl_zoo.install()\n"
#: The rl_zoo3 modules the finder answers for: the keys of ``sb3_gcsl.zoo._hook.REGISTRATIONS`` (tests/test_zoo.py
#: checks that they agree)
PATCHED_MODULES = frozenset({"rl_zoo3.utils", "rl_zoo3.hyperparams_opt", "rl_zoo3.exp_manager"})


class Sb3GcslZooFinder:
    """A ``sys.meta_path`` finder that only answers for :data:`PATCHED_MODULES`, through ``sb3_gcsl.zoo._hook``."""

    @staticmethod
    def find_spec(fullname: str, path=None, target=None):  # unannotated: typing is not imported at start-up
        """
        :param fullname: the module being imported
        :param path: the parent package's ``__path__``
        :param target: the module being reloaded, if any
        :return: None for other modules; for the patched ones, their spec with a registering loader
        """
        if fullname not in PATCHED_MODULES:
            return None
        from sb3_gcsl.zoo._hook import find_spec

        return find_spec(fullname, path, target)


def install() -> None:
    """Put the finder first in ``sys.meta_path``, once: ``site`` may run the ``.pth`` line twice (CPython 3.11 venvs)."""
    if not any(type(finder).__name__ == Sb3GcslZooFinder.__name__ for finder in sys.meta_path):
        sys.meta_path.insert(0, Sb3GcslZooFinder())
