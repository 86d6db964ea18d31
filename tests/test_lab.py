"""The lab's one entry point (``python -m benchmarks``) and its declarative suites."""

import subprocess
import sys
from pathlib import Path

from benchmarks.__main__ import modules, shown
from benchmarks.suites import DOC_TABLES, SUITES, all_tables

ROOT = Path(__file__).resolve().parents[1]


def lab(*args: str) -> str:
    result = subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    return result.stdout


def test_every_suite_command_names_a_module_of_the_lab():
    commands = [command for suite in SUITES.values() for command in (*suite.runs, *suite.tables)]
    assert commands and {command[0] for command in commands} <= set(modules())
    assert all(command[0].startswith("plot_") or command == DOC_TABLES for command in all_tables())


def test_list_and_dry_runs_print_the_commands():
    assert all(name in lab("--list") for name in SUITES)
    printed = lab("suite", "robotics", "--dry-run").splitlines()
    assert printed == [f"+ {shown(command)}" for command in (*SUITES["robotics"].runs, *SUITES["robotics"].tables)]
    assert lab("tables", "--dry-run").splitlines() == [f"+ {shown(command)}" for command in all_tables()]


def test_a_module_runs_with_its_own_command_line():
    assert "--budgets" in lab("plot_figure3", "--help")


def test_every_module_with_a_command_line_is_run_by_a_suite():
    # resumable_train is the runner figure3, ablation, figure4 and figure6 start for each zoo run
    named = {command[0] for command in (*(run for suite in SUITES.values() for run in suite.runs), *all_tables())}
    assert set(modules()) - named == {"resumable_train"}


def test_every_ogbench_command_of_the_suites_parses():
    from benchmarks.offline.ogbench_offline import parse_args

    commands = [run[1:] for suite in SUITES.values() for run in suite.runs if run[0] == "ogbench_offline"]
    assert commands and all(parse_args(list(command)).variants for command in commands)
