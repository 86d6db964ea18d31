"""``python -m sb3_gcsl``, the README's main job, run as a user runs it: in a fresh interpreter from a temporary folder."""

import functools
import inspect
import re
import signal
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
ROOT = Path(__file__).resolve().parents[1]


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
        ("--timesteps", "2.5e0", "must be a positive integer"),
        ("--timesteps", "ten", "must be a positive integer"),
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
    assert f"argument {option}: {message} (such as 20000 or 2e4), got {value!r}" in error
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


@pytest.mark.parametrize("text, value", [("20000", 20_000), ("20_000", 20_000), ("2e4", 20_000), ("2.0E4", 20_000)])
def test_budgets_take_integers_and_whole_floats(text, value):
    assert parse_args(["--timesteps", text]).timesteps == value


def test_unknown_env_is_a_one_line_error_naming_the_known_ids(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--env", "NoSuchEnv-v0", "--no-progress-bar"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and error.startswith("python -m sb3_gcsl: error: unknown env 'NoSuchEnv-v0'")
    for hint in ("GoalFourRooms-v0", "GoalPusher-v0", "FetchReach-v4", "--gym-packages MODULE"):
        assert hint in error


def test_a_misspelt_env_gets_the_closest_id(capsys):
    with pytest.raises(SystemExit):
        main(["--env", "GoalFourRoom-v0"])
    assert "(did you mean GoalFourRooms-v0?)" in capsys.readouterr().err


def test_gym_packages_register_other_envs(tmp_path, capsys):
    # tests.goal_envs registers PointGoal-v0 on import (already imported here, as the zoo's --gym-packages would)
    main(["--env", "PointGoal-v0", "--gym-packages", "tests.goal_envs", "--timesteps", "40", "--eval-episodes", "1",
          "--save", str(tmp_path / "model"), "--no-progress-bar"])  # fmt: skip
    assert "env: PointGoal-v0  timesteps: 40" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit_info:
        main(["--gym-packages", "no_such_module"])
    assert exit_info.value.code == 2 and "--gym-packages no_such_module: No module named" in capsys.readouterr().err


def test_resume_of_a_finished_run_trains_to_the_new_budget(tmp_path):
    common = ["--timesteps", "60", "--eval-episodes", "1", "--save", str(tmp_path / "model"), "--no-progress-bar"]
    main(common)
    # The budget is already spent: learn(0) trains nothing; a larger one trains the difference
    main([*common, "--resume"])
    assert GCSL.load(tmp_path / "model.zip").num_timesteps == 60
    main([*common, "--resume", "--timesteps", "100"])
    assert GCSL.load(tmp_path / "model.zip").num_timesteps == 100


def test_resume_without_a_saved_model_says_what_to_do(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--save", str(tmp_path / "none"), "--resume"])
    assert exit_info.value.code == 2 and "--resume: no saved model at" in capsys.readouterr().err


@pytest.mark.slow
def test_ctrl_c_saves_the_model_and_buffer_and_says_how_to_continue(tmp_path):
    # The progress bar on (the default), as a user runs it; 1e6 steps would take far longer than the test waits
    process = subprocess.Popen(
        [sys.executable, "-m", "sb3_gcsl", "--timesteps", "1e6", "--save", "run", "--eval-episodes", "2"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    assert process.stdout.readline().startswith("training GCSL on GoalFourRooms-v0 to 1000000 steps")
    time.sleep(8)  # some training
    process.send_signal(signal.SIGINT)
    stdout, stderr = process.communicate(timeout=120)
    assert process.returncode == 130, stderr
    assert "Traceback" not in stderr and "Exception ignored" not in stderr, stderr
    step = int(re.search(r"interrupted at step (\d+) of 1000000", stdout).group(1))
    assert step > 0
    model = GCSL.load(tmp_path / "run.zip")
    assert model.num_timesteps == step
    model.load_replay_buffer(tmp_path / "run_replay_buffer.pkl")
    # The step that saw the signal is counted but not stored (as with SB3's callbacks)
    assert model.replay_buffer.size() == step - 1
    command = re.search(r"to continue: (.*)", stdout).group(1)
    assert (
        command
        == "python -m sb3_gcsl --env GoalFourRooms-v0 --timesteps 1000000 --save run --seed 0 --eval-episodes 2 --resume"
    )
    # The printed command, with a budget a little above the saved step, trains on from there
    resumed = run_main(*command.split()[3:], "--timesteps", str(step + 100), "--no-progress-bar", cwd=tmp_path)
    assert f"timesteps: {step + 100}" in resumed.stdout


def test_every_command_line_parses_counts_with_the_one_parser():
    # Budgets, seeds and counts go through sb3_gcsl.common.validation (integers and whole floats such as 2e4) in the
    # library's, the benchmarks' and the examples' command lines alike: no option parses them with int() alone
    sources = [path for folder in ("sb3_gcsl", "benchmarks", "examples") for path in (ROOT / folder).rglob("*.py")]
    offenders = [str(path.relative_to(ROOT)) for path in sources if re.search(r"\btype=(int|positive)\b", path.read_text())]
    assert offenders == []
