"""``python -m sb3_gcsl``, the README's main job, run as a user runs it: in a fresh interpreter from a temporary folder."""

import inspect
import subprocess
import sys
from pathlib import Path

import pytest

from sb3_gcsl import GCSL
from sb3_gcsl.__main__ import parse_args

# gymnasium-robotics prints this on import (an unrelated note about its AdroitHand envs)
ROBOTICS_IMPORT_WARNING = "AdroitHand"


def run_main(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    result = subprocess.run([sys.executable, "-m", "sb3_gcsl", *args], cwd=cwd, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, f"{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


@pytest.mark.slow
def test_help_names_the_command_and_shows_defaults(tmp_path):
    out = run_main("--help", cwd=tmp_path).stdout
    assert out.startswith("usage: python -m sb3_gcsl")
    for default in ("(default: GoalFourRooms-v0)", "(default: 20000)", "(default: 10000)", "(default: 50)"):
        assert default in out


def test_random_steps_default_is_the_library_default():
    library_default = inspect.signature(GCSL).parameters["random_exploration_steps"].default
    assert parse_args([]).random_steps == library_default == 10_000


@pytest.mark.slow
def test_paper_env_run_shows_progress_without_robotics_warning(tmp_path):
    result = run_main("--timesteps", "300", "--eval-episodes", "2", "--save", "model_<env>", cwd=tmp_path)
    assert "300/300" in result.stdout  # SB3's progress bar (tqdm + rich), on by default
    assert "greedy success rate over 2 episodes:" in result.stdout
    assert ROBOTICS_IMPORT_WARNING not in result.stderr + result.stdout
    assert (tmp_path / "model_GoalFourRooms-v0.zip").is_file()


@pytest.mark.slow
@pytest.mark.usefixtures("robotics_envs")  # the CLI imports gymnasium-robotics itself; skip where missing
def test_robotics_env_id_imports_gymnasium_robotics(tmp_path):
    result = run_main("--env", "FetchReach-v4", "--timesteps", "50", "--eval-episodes", "1", "--no-progress-bar",
                      cwd=tmp_path)  # fmt: skip
    assert "env: FetchReach-v4  timesteps: 50" in result.stdout and "50/50" not in result.stdout
    assert (tmp_path / "gcsl_FetchReach-v4.zip").is_file()
