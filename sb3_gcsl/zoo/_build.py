"""
setuptools ``build_py`` that also ships ``sb3_gcsl_zoo.pth`` (see ``_sb3_gcsl_zoo`` and :mod:`sb3_gcsl.zoo._hook`)
into site-packages.

Named in ``setup.cfg`` (``[options] cmdclass``); setuptools loads this file by path at build time, without
importing ``sb3_gcsl`` (whose dependencies the isolated build environment lacks). The ``.pth`` file's name and line
come from ``_sb3_gcsl_zoo.py`` (a ``py_modules`` entry), read by path too.
"""

import os
import runpy
from pathlib import Path

from setuptools.command.build_py import build_py as _build_py

_HOOK = runpy.run_path(str(Path(__file__).parents[2] / "_sb3_gcsl_zoo.py"))


class build_py(_build_py):
    """``build_py`` writing ``sb3_gcsl_zoo.pth`` to the root of the (editable or regular) wheel."""

    def run(self) -> None:
        super().run()
        # Files at the root of a wheel land in site-packages. A regular wheel is made of ``build_lib``; an editable
        # one (PEP 660) drops ``build_lib`` and keeps only what is written to its root, where setuptools points
        # ``install_lib`` during the editable build.
        wheel_root = self.get_finalized_command("install").install_lib if self.editable_mode else self.build_lib
        Path(wheel_root, _HOOK["PTH_NAME"]).write_text(_HOOK["PTH_LINE"])

    def get_outputs(self, include_bytecode: bool = True) -> list[str]:
        outputs = super().get_outputs(include_bytecode)
        if self.editable_mode:  # not in build_lib, so strict editable mode must not link it
            return outputs
        return [*outputs, os.path.join(self.build_lib, _HOOK["PTH_NAME"])]
