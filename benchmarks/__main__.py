"""``python -m benchmarks``: the lab's one entry point (see the package docstring)."""

import argparse
import pkgutil
import runpy
import shlex
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from benchmarks.suites import SUITES, Command, all_tables

REPO = Path(__file__).resolve().parents[1]
LAB = Path(__file__).resolve().parent
# Modules that are not command lines of their own
LIBRARY_MODULES = ("common", "suites")


def modules() -> dict[str, str]:
    """
    :return: the modules that have a command line, by name (unique over the lab): the dotted path of each, in its
        suite's folder (``paper``, ``offline``, ``robotics``, ``speed``) or at the top (``resumable_train``)
    """
    found = {}
    for module in pkgutil.walk_packages([str(LAB)], prefix="benchmarks."):
        name = module.name.rsplit(".", 1)[-1]
        if module.ispkg or name.startswith("_") or name in LIBRARY_MODULES:
            continue
        if name in found:
            raise RuntimeError(f"Two lab modules are named {name}: {found[name]} and {module.name}; rename one.")
        found[name] = module.name
    return dict(sorted(found.items()))


def shown(command: Command) -> str:
    """:return: the command line a user types for ``command``"""
    return shlex.join(["python", "-m", "benchmarks", *command])


def run_commands(commands: Sequence[Command], dry_run: bool) -> None:
    """
    Run each command in a fresh interpreter from the repository root, in order, stopping at the first that fails.

    :param commands: the commands (module, then arguments)
    :param dry_run: print them only
    """
    for command in commands:
        print(f"+ {shown(command)}", flush=True)
        if not dry_run:
            subprocess.run([sys.executable, "-m", "benchmarks", *command], check=True, cwd=REPO)


def list_all() -> None:
    """Print the suites with their questions and numbers of runs, then the modules."""
    print("suites (python -m benchmarks suite NAME):")
    for name, suite in SUITES.items():
        print(f"  {name:22} {len(suite.runs):3} run command(s)  {suite.question}")
    print("modules (python -m benchmarks MODULE --help), by folder:")
    by_folder: dict[str, list[str]] = {}
    for name, dotted in modules().items():
        by_folder.setdefault(dotted.split(".")[1] if dotted.count(".") > 1 else ".", []).append(name)
    for folder, names in by_folder.items():
        print(f"  {folder:9} {' '.join(names)}")


def main(argv: Sequence[str] | None = None) -> None:
    """
    :param argv: the command line (None: ``sys.argv[1:]``)
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in modules():
        # A module's own command line: it parses the rest
        sys.argv = [f"python -m benchmarks {argv[0]}", *argv[1:]]
        runpy.run_module(modules()[argv[0]], run_name="__main__", alter_sys=True)
        return
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("--list", action="store_true", help="list the suites and the modules")
    commands = parser.add_subparsers(dest="command")
    suite = commands.add_parser("suite", help="run a suite's runs, then make its tables")
    suite.add_argument("name", choices=list(SUITES))
    suite.add_argument("--tables-only", action="store_true", help="only make the tables, from the CSVs")
    suite.add_argument("--dry-run", action="store_true", help="print the commands only")
    tables = commands.add_parser("tables", help="make every published table and figure from the CSVs")
    tables.add_argument("--dry-run", action="store_true", help="print the commands only")
    args = parser.parse_args(argv)
    if args.list or args.command is None:
        list_all()
    elif args.command == "suite":
        chosen = SUITES[args.name]
        run_commands((() if args.tables_only else chosen.runs) + chosen.tables, args.dry_run)
    else:
        run_commands(all_tables(), args.dry_run)


if __name__ == "__main__":
    main()
