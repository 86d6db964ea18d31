"""
Sphinx configuration of the sb3-gcsl documentation: the guides (the Markdown files of this folder, through
myst-parser) and an API reference built by autodoc from the docstrings.

Why Sphinx and not MkDocs with mkdocstrings: the docstrings are reStructuredText with ``:param name:`` fields and
roles such as ``:class:``, as SB3's are, which Sphinx's autodoc renders natively and whose references it resolves
(``nitpicky`` below: a broken one is an error); SB3's own documentation is Sphinx with ``sphinx_rtd_theme``, so this
reference reads like SB3's; and myst-parser brings the Markdown guides of this folder in unchanged.

Build (warnings are errors, as in ``tests/test_docs_build.py``)::

    python -m sphinx -W -b html docs docs/_build/html
"""

import sb3_gcsl

project = "sb3-gcsl"
author = "sb3-gcsl contributors"
release = version = sb3_gcsl.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.viewcode", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
html_theme = "sphinx_rtd_theme"  # Stable-Baselines3's theme

# The docstrings use Sphinx's own ``:param name:`` fields (as SB3 does), so no napoleon
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_default_options = {"members": True, "show-inheritance": True}
# Methods without a docstring of their own (reset, step, render) would show gymnasium's, written for another parser
autodoc_inherit_docstrings = False
# Every reference into sb3_gcsl must resolve: a renamed class or function fails the build. Third-party types in type
# hints cannot be resolved offline (no intersphinx inventories), so they are exempt, as are the names that SB3's and
# gymnasium's type aliases expand to; add a new third-party name here when a type hint needs it.
nitpicky = True
_THIRD_PARTY = "numpy|np|torch|th|gymnasium|gym|spaces|stable_baselines3|sb3_contrib|optuna|matplotlib|rl_zoo3|minari|onnx"
_STDLIB = r"collections\.abc|typing|types|importlib|_frozen_importlib|os|pathlib|io|setuptools"
_ALIASED = r"VecEnv|VecNormalize|BaseCallback|Env|Wrapper\w*|ModuleSpec|TensorDict|PyTorchObs|Schedule|MinariDataset"
nitpick_ignore_regex = [
    (r"py:.*", rf"({_THIRD_PARTY})\b.*"),
    (r"py:.*", rf"({_STDLIB})\..*"),
    (r"py:class", rf"({_ALIASED})"),
    (r"py:class", r"sb3_gcsl\.\w+(\.\w+)*\.Self\w+"),  # TypeVars of the "returns self" methods
]
# Markdown guides: GitHub-style heading anchors, so that links like zoo.md#hyperparameter-search resolve
myst_heading_anchors = 3
