"""
Every code block of README.md and docs/*.md that a user is told to run, and every script in examples/, runs here,
as written but with small budgets, in a fresh interpreter.

Which blocks: the fence's language says what a block is. ``python`` blocks run; one whose first line reads
``# NAME.py: python NAME.py ARGS`` is a script: it is written to NAME.py and run with that command. ``bash`` blocks
run command by
command (``&&`` splits a line, a trailing backslash continues it, ``#`` starts a comment), except the commands that
match :data:`NOT_RUN`, each with its reason (installs, the test suite itself, benchmarks that take minutes to hours,
whose results the docs quote). Other fences (``text``, ``yaml``) are not code to run; a fence without a language fails
:func:`test_every_block_has_a_language`.

Small budgets, so that the docs can show real ones:

- python blocks: every integer literal of at least 1,000 is divided by 1,000 before the block runs (``30_000`` ->
  30, ``200_000`` -> 200, ``10_000`` -> 10). This keeps the ratios between budgets: the checkpoint recipe of
  docs/reliability.md saves every 10 of 200 steps and resumes from step 120.
- bash commands: the options of :data:`SMALL_BUDGET` for the program are appended; argparse keeps the last value of
  an option, so they override the command's own (``--n-trials 50`` ... ``--n-trials 2``).

Each document runs in its own temporary folder, which links to the checkout's ``zoo_hyperparams``, ``examples`` and
``benchmarks`` as if the commands ran in the checkout: first its python blocks, in order, in one interpreter (as a
reader pastes them into one session; a traceback names the document and its line), then its scripts, then its bash
commands, in order (``rl_zoo3.enjoy`` reads the ``logs/`` that ``rl_zoo3.train`` wrote before it).
"""

import json
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
# Fence languages that are code to run, and the others the docs may use
RUN_LANGUAGES = ("python", "bash")
OTHER_LANGUAGES = ("text", "yaml")
FENCE = re.compile(r"^```(\S*)\s*$")
SCRIPT = re.compile(r"^# (?P<name>\w+\.py): (?P<command>python (?P=name)\b.*)$")

NOT_RUN = {
    r"^pip install ": "installs packages; the tests run in the installed environment",
    r"^python -m pytest\b": "the test suite itself",
    r"^(nice -n \d+ |PYTHONPATH=\S+ )*python -m benchmarks\b": "a benchmark (minutes to hours); the docs quote its results",
}

# Appended to every command of that program
SMALL_BUDGET = {
    # before "python -m sb3_gcsl", its prefix (the first matching program wins)
    "python -m sb3_gcsl.demonstrations": ["--episodes", "2"],
    "python -m sb3_gcsl.envs.ogbench generate": ["--episodes", "2", "--steps", "100"],
    "python -m sb3_gcsl": ["--timesteps", "300", "--eval-episodes", "2"],
    "python -m rl_zoo3.train": ["-n", "200", "--eval-freq", "-1", "--num-threads", "1"],
    "python -m rl_zoo3.enjoy": ["-n", "100", "--num-threads", "1"],
    # docs/zoo.md's registration by hand, a wrapper around rl_zoo3.train
    "python train_gcsl.py": ["-n", "200", "--eval-freq", "-1", "--num-threads", "1"],
}
OPTIMIZE_BUDGET = ["--n-trials", "2", "--n-timesteps", "100", "--eval-episodes", "2"]

# Arguments of each script in examples/ for a small run; None: the script is a README snippet, run with the README's
# python blocks (test_readme_snippets_are_the_examples checks that they are the same code)
EXAMPLE_ARGS = {
    "quickstart.py": None,
    "plot_trajectories.py": ["GoalFourRooms-v0", "--timesteps", "200", "--episodes", "2", "--output-dir", "figures"],
}

# The python blocks run by this driver, with the literal scaling of the module docstring
DRIVER = """
import ast, json, sys

class SmallBudget(ast.NodeTransformer):
    def visit_Constant(self, node):
        if type(node.value) is int and node.value >= 1000:
            return ast.copy_location(ast.Constant(max(1, node.value // 1000)), node)
        return node

namespace = {"__name__": "__main__"}
for block in json.loads(sys.argv[1]):
    tree = ast.fix_missing_locations(SmallBudget().visit(ast.parse(block["code"])))
    ast.increment_lineno(tree, block["line"])
    exec(compile(tree, block["document"], "exec"), namespace)
"""


def code_blocks(document: Path) -> list[dict]:
    """The fenced blocks of a markdown file: language, the line before the first code line, code."""
    blocks, current = [], None
    for number, line in enumerate(document.read_text().splitlines(), start=1):
        match = FENCE.match(line)
        if current is None and match:
            current = {"language": match.group(1), "line": number, "lines": []}
        elif current is not None and line.startswith("```"):
            blocks.append({"language": current["language"], "line": current["line"], "code": "\n".join(current["lines"])})
            current = None
        elif current is not None:
            current["lines"].append(line)
    assert current is None, f"{document.name}: unclosed code block at line {current['line']}"
    return blocks


def bash_commands(code: str) -> list[str]:
    """The commands of a bash block: continuations joined, comments dropped, ``&&`` split."""
    commands = []
    for line in code.replace("\\\n", " ").splitlines():
        line = line.split(" #")[0].strip() if not line.lstrip().startswith("#") else ""
        commands.extend(part.strip() for part in line.split("&&") if part.strip())
    return [" ".join(command.split()) for command in commands]


def not_run_reason(command: str) -> str | None:
    return next((reason for pattern, reason in NOT_RUN.items() if re.search(pattern, command)), None)


def with_small_budget(command: str) -> list[str]:
    """The command's argv with the small-budget options appended and ``python`` as this interpreter."""
    argv = shlex.split(command)
    assert argv[0] == "python", f"only python commands are run: {command!r}"
    extra = next((args for prefix, args in SMALL_BUDGET.items() if command.startswith(prefix)), None)
    assert extra is not None, f"no small budget for {command!r}: add its program to SMALL_BUDGET or NOT_RUN"
    if "-optimize" in argv:
        extra = [*extra, *OPTIMIZE_BUDGET]
    return [sys.executable, *argv[1:], *extra]


def run(argv: list[str], cwd: Path, what: str) -> subprocess.CompletedProcess:
    # One thread per process: the tests run side by side on small machines
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    result = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, f"{what} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


def checkout_like(folder: Path) -> Path:
    """``folder`` with links to the checkout's folders that the docs' commands name."""
    for name in ("zoo_hyperparams", "examples", "benchmarks"):
        (folder / name).symlink_to(ROOT / name)
    return folder


def test_every_block_has_a_language():
    for document in DOCUMENTS:
        for block in code_blocks(document):
            assert block["language"] in RUN_LANGUAGES + OTHER_LANGUAGES, (
                f"{document.name}:{block['line']}: fence language {block['language']!r}; use python / bash for code to "
                f"run, one of {OTHER_LANGUAGES} otherwise"
            )


def test_every_exclusion_is_used():
    commands = [
        command
        for document in DOCUMENTS
        for block in code_blocks(document)
        if block["language"] == "bash"
        for command in bash_commands(block["code"])
    ]
    for pattern in NOT_RUN:
        assert any(re.search(pattern, command) for command in commands), f"NOT_RUN entry {pattern!r} matches nothing"


def test_bash_block_parsing():
    code = "# a comment\npip install -e . && python -m sb3_gcsl  # trains\npython -m rl_zoo3.train --algo gcsl \\\n    -n 5\n"
    assert bash_commands(code) == ["pip install -e .", "python -m sb3_gcsl", "python -m rl_zoo3.train --algo gcsl -n 5"]
    assert with_small_budget("python -m rl_zoo3.train -optimize --n-trials 50")[-6:] == OPTIMIZE_BUDGET


def runnable_code(document: Path) -> tuple[list[dict], list[dict], list[str]]:
    """A document's python blocks (with the document and line), scripts (name, code, command) and bash commands."""
    blocks = code_blocks(document)
    python_blocks, scripts = [], []
    for block in blocks:
        if block["language"] != "python":
            continue
        script = SCRIPT.match(block["code"].split("\n", 1)[0])
        if script:
            scripts.append({"name": script["name"], "code": block["code"], "command": script["command"]})
        else:
            python_blocks.append({"document": str(document.relative_to(ROOT)), "line": block["line"], "code": block["code"]})
    commands = [
        command
        for block in blocks
        if block["language"] == "bash"
        for command in bash_commands(block["code"])
        if not_run_reason(command) is None
    ]
    return python_blocks, scripts, commands


# Documents with something to run (docs/benchmarks.md and docs/RESULTS.md hold benchmark commands only)
RUNNABLE_DOCUMENTS = [document for document in DOCUMENTS if any(runnable_code(document))]


@pytest.mark.parametrize("document", RUNNABLE_DOCUMENTS, ids=lambda path: path.name)
def test_document_code_runs(document, tmp_path):
    python_blocks, scripts, commands = runnable_code(document)
    cwd = checkout_like(tmp_path)
    if python_blocks:
        run([sys.executable, "-c", DRIVER, json.dumps(python_blocks)], cwd, f"the python blocks of {document.name}")
    for script in scripts:
        (cwd / script["name"]).write_text(script["code"])
        run(with_small_budget(script["command"]), cwd, f"{document.name}: {script['command']}")
    for command in commands:
        run(with_small_budget(command), cwd, f"{document.name}: {command}")


def test_every_example_has_small_run_arguments():
    assert sorted(EXAMPLE_ARGS) == [example.name for example in EXAMPLES]


def test_readme_snippets_are_the_examples():
    readme_code = [block["code"] for block in code_blocks(ROOT / "README.md") if block["language"] == "python"]
    for name in (name for name, args in EXAMPLE_ARGS.items() if args is None):
        source = (ROOT / "examples" / name).read_text()
        # The example is the snippet, after its module docstring
        code = source.split('"""\n\n', 1)[1].rstrip("\n")
        assert code in readme_code, f"examples/{name} is not the code of a README python block"


@pytest.mark.parametrize(
    "example", [path for path in EXAMPLES if EXAMPLE_ARGS[path.name] is not None], ids=lambda path: path.name
)
def test_example_runs(example, tmp_path):
    run([sys.executable, str(example), *EXAMPLE_ARGS[example.name]], tmp_path, example.name)
