"""The wheel a user installs: the version of the CHANGELOG, ``py.typed``, every subpackage and the zoo hook's file."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from sb3_gcsl import __version__

ROOT = Path(__file__).resolve().parents[1]


def test_the_changelog_names_the_version():
    headings = re.findall(r"^## (\S+)", (ROOT / "CHANGELOG.md").read_text(), flags=re.MULTILINE)
    assert headings and headings[0] == __version__ == "0.2.0"


@pytest.mark.slow
def test_the_wheel_ships_py_typed_and_every_module(tmp_path):
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q", "-w", str(tmp_path), str(ROOT)],
        check=True,
        timeout=300,
    )
    (wheel,) = tmp_path.glob("sb3_gcsl-*.whl")
    assert wheel.name.startswith(f"sb3_gcsl-{__version__}-")
    names = set(zipfile.ZipFile(wheel).namelist())
    sources = {path.relative_to(ROOT).as_posix() for path in (ROOT / "sb3_gcsl").rglob("*.py")}
    assert sources <= names
    assert {"sb3_gcsl/py.typed", "sb3_gcsl_zoo.pth", "_sb3_gcsl_zoo.py"} <= names
    assert not [name for name in names if name.startswith(("benchmarks/", "tests/"))]
