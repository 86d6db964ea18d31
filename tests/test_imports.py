"""The package's modules import no cycle, and each imports on its own (as a user's first import of it would)."""

import ast
import pkgutil
import subprocess
import sys
from pathlib import Path

import pytest

import sb3_gcsl

PACKAGE = Path(sb3_gcsl.__file__).parent


def _modules() -> dict[str, Path]:
    modules = {"sb3_gcsl": PACKAGE / "__init__.py"}
    for module in pkgutil.walk_packages(sb3_gcsl.__path__, "sb3_gcsl."):
        relative = Path(*module.name.split(".")[1:])
        modules[module.name] = PACKAGE / relative / "__init__.py" if module.ispkg else (PACKAGE / relative).with_suffix(".py")
    return modules


def _is_type_checking(node: ast.If) -> bool:
    return isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING"


def _imports(path: Path, modules: dict[str, Path]) -> set[str]:
    """The package's modules that ``path`` imports anywhere (functions included), ``if TYPE_CHECKING:`` blocks excluded."""
    imported = set()
    package = path.parent.relative_to(PACKAGE.parent).as_posix().replace("/", ".")
    nodes = list(ast.parse(path.read_text()).body)
    while nodes:
        node = nodes.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            nodes.extend(node.orelse)
            continue
        if isinstance(node, ast.Import):
            imported.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{parent}.{base}" if base else parent
            for alias in node.names:
                imported.add(f"{base}.{alias.name}" if f"{base}.{alias.name}" in modules else base)
        nodes.extend(ast.iter_child_nodes(node))
    return {name for name in imported if name in modules and modules[name] != path}


def test_no_import_cycle():
    modules = _modules()
    graph = {name: _imports(path, modules) for name, path in modules.items()}
    cycles, done = [], set()

    def visit(name: str, stack: list[str]) -> None:
        if name in stack:
            cycles.append(" -> ".join([*stack[stack.index(name) :], name]))
            return
        if name in done:
            return
        for imported in sorted(graph[name]):
            visit(imported, [*stack, name])
        done.add(name)

    for name in sorted(graph):
        visit(name, [])
    assert not cycles, "import cycles among sb3_gcsl's modules:\n" + "\n".join(sorted(set(cycles)))


@pytest.mark.slow
def test_each_module_imports_alone():
    names = [name for name in _modules() if not name.endswith("__main__")]
    script = (
        "import importlib, sys\n"
        f"for name in {names!r}:\n"
        "    for loaded in [m for m in sys.modules if m == 'sb3_gcsl' or m.startswith('sb3_gcsl.')]:\n"
        "        del sys.modules[loaded]\n"
        "    importlib.import_module(name)\n"
    )
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]


def _imported_roots(paths) -> set[str]:
    """The top-level packages that the given Python files import (absolute imports)."""
    roots = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                roots.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                roots.add(node.module.split(".")[0])
    return roots


def test_the_library_imports_neither_the_lab_nor_the_tests():
    assert not _imported_roots(_modules().values()) & {"benchmarks", "tests"}


def test_the_lab_does_not_import_the_tests():
    assert "tests" not in _imported_roots(sorted((PACKAGE.parent / "benchmarks").rglob("*.py")))


def test_no_library_file_is_over_600_lines():
    lengths = {str(path.relative_to(PACKAGE)): len(path.read_text().splitlines()) for path in _modules().values()}
    assert {name: n for name, n in lengths.items() if n > 600} == {}
