"""A short rl_zoo3 train + enjoy of one of this package's algorithms on GoalFourRooms-v0 (the zoo integration tests)."""

import subprocess
import sys
from pathlib import Path

CONF_DIR = Path(__file__).resolve().parents[1] / "zoo_hyperparams"


def train_and_enjoy(algo: str, folder: Path) -> Path:
    """
    ``rl_zoo3.train`` for 200 steps (learning from step 100, random actions for 150) with ``zoo_hyperparams/<algo>.yml``,
    then ``rl_zoo3.enjoy`` of the run for 100 steps, in ``folder``; each must succeed and enjoy print a success rate.

    :param algo: the zoo's ``--algo``
    :param folder: the working folder (its ``logs/``)
    :return: the trained model's file
    """
    env_args = ["--env", "GoalFourRooms-v0", "--gym-packages", "sb3_gcsl.envs", "--num-threads", "1"]
    commands = [
        ["-m", "rl_zoo3.train", "--algo", algo, *env_args, "-conf", str(CONF_DIR / f"{algo}.yml"), "-n", "200",
         "--seed", "0", "--eval-freq", "-1", "-params", "learning_starts:100", "random_exploration_steps:150"],
        ["-m", "rl_zoo3.enjoy", "--algo", algo, *env_args, "-f", "logs/", "--no-render", "-n", "100"],
    ]  # fmt: skip
    for command in commands:
        result = subprocess.run([sys.executable, *command], cwd=folder, capture_output=True, text=True, timeout=240)
        assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "Success rate:" in result.stdout
    return folder / "logs" / algo / "GoalFourRooms-v0_1" / "GoalFourRooms-v0.zip"
