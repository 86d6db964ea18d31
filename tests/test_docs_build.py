"""The documentation (docs/: Sphinx, autodoc, the Markdown guides) builds with warnings as errors, so that a broken
reference or docstring fails CI, and every public module has an API page."""

import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

import sb3_gcsl

DOCS = Path(__file__).resolve().parents[1] / "docs"


@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    pytest.importorskip("sphinx", reason="the docs extra (in tests) installs Sphinx, on Python >= 3.11")
    command = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", str(DOCS), str(tmp_path / "html")]
    result = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-5000:]
    assert (tmp_path / "html" / "api" / "gcsl.html").is_file() and (tmp_path / "html" / "zoo.html").is_file()


def test_every_public_module_has_an_api_page():
    modules = {
        module.name
        for module in pkgutil.walk_packages(sb3_gcsl.__path__, "sb3_gcsl.")
        if not module.ispkg and not any(part.startswith("_") for part in module.name.split("."))
    }
    pages = "\n".join(path.read_text() for path in (DOCS / "api").glob("*.rst"))
    documented = set(re.findall(r"automodule:: (\S+)", pages))
    missing = sorted(modules - documented - {"sb3_gcsl.version"})
    assert not missing, f"add an automodule directive for {missing} to a page in docs/api/ (and the page to docs/index.rst)"
