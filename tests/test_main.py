"""``python -m sb3_gcsl``, the README's main job, run as a user runs it: in a fresh interpreter from a temporary folder."""

import functools
import inspect
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import sb3_gcsl.__main__ as sb3_gcsl_main
from sb3_gcsl import GCSL
from sb3_gcsl.__main__ import main, parse_args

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


# In-process runs of main(argv): a tiny budget, no progress bar, the model saved under tmp_path


@pytest.mark.parametrize(
    "option, value, message",
    [
        ("--timesteps", "-5", "must be a positive integer"),
        ("--timesteps", "0", "must be a positive integer"),
        ("--timesteps", "1e4", "must be a positive integer"),
        ("--eval-episodes", "0", "must be a positive integer"),
        ("--random-steps", "-1", "must be an integer >= 0"),
        ("--seed", "-1", "must be an integer >= 0"),
    ],
)
def test_invalid_numbers_are_refused_before_training(option, value, message, tmp_path, monkeypatch, capsys):
    def no_learning(*args, **kwargs):
        raise AssertionError("main trained before refusing the arguments")

    monkeypatch.setattr(GCSL, "learn", no_learning)
    with pytest.raises(SystemExit) as exit_info:
        main([option, value, "--save", str(tmp_path / "model"), "--no-progress-bar"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert f"argument {option}: {message}, got {value!r}" in error
    assert not (tmp_path / "model.zip").exists()


def test_model_is_saved_before_evaluation(tmp_path, monkeypatch):
    def failing_evaluation(*args, **kwargs):
        raise RuntimeError("evaluation failed")

    monkeypatch.setattr(sb3_gcsl_main, "evaluate_goal_policy", failing_evaluation)
    with pytest.raises(RuntimeError, match="evaluation failed"):
        main(["--timesteps", "50", "--eval-episodes", "1", "--save", str(tmp_path / "model"), "--no-progress-bar"])
    assert GCSL.load(tmp_path / "model.zip").num_timesteps == 50


def test_training_time_excludes_building_the_model(tmp_path, monkeypatch, capsys):
    build = GCSL.__init__

    @functools.wraps(build)
    def slow_build(self, *args, **kwargs):
        time.sleep(2.0)
        build(self, *args, **kwargs)

    monkeypatch.setattr(GCSL, "__init__", slow_build)
    main(["--timesteps", "50", "--eval-episodes", "1", "--save", str(tmp_path / "model"), "--no-progress-bar"])
    # building takes 2 s here; 50 steps of an untrained model (no gradient step before learning_starts) far less
    seconds = re.search(r"timesteps: 50  training time: (\d+) s", capsys.readouterr().out)
    assert seconds and int(seconds.group(1)) < 2
