"""benchmarks/robotics/coverage.py: the maze coverage of the data collectors' exploratory behaviour, from checkpoints."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmarks.common import make_eval_env
from benchmarks.robotics import coverage


@pytest.fixture
def u_maze():
    from gymnasium_robotics.envs.maze.maps import U_MAZE
    from gymnasium_robotics.envs.maze.maze_v4 import Maze

    return Maze(U_MAZE, maze_size_scaling=1.0, maze_height=0.4)


def test_coverage_of_hand_made_trajectories(u_maze):
    center = u_maze.cell_rowcol_to_xy
    # along the top row from (1, 1) to (1, 3), then down to (2, 3): 4 of the 7 cells, 3 cells from the start
    first = np.array([center(np.array([1, column])) for column in (1, 2, 3)] + [center(np.array([2, 3]))])
    second = np.array([center(np.array([3, 1])), center(np.array([3, 1])) + 0.3])  # stays in its cell
    result = coverage.coverage(u_maze, [first, second], squares=2)
    assert result["cells"] == pytest.approx(5 / 7)
    assert result["cells per episode"] == pytest.approx((4 / 7 + 1 / 7) / 2)
    assert result["farthest"] == pytest.approx((3 + 0) / 2)
    # cell centres lie on a corner of 4 squares of half a cell; the first trajectory visits 4 squares, the second 2
    assert result["area"] == pytest.approx(6 / (7 * 4))
    assert coverage.square(u_maze, center(np.array([1, 1])) + np.array([-0.1, 0.1]), 2) == (2, 2)


def test_noisy_action_stays_in_the_action_space(robotics_envs):
    from stable_baselines3 import TD3

    env = make_eval_env("PointMaze_UMaze-v3", 0)
    model = TD3("MultiInputPolicy", env, policy_kwargs={"net_arch": [8]}, buffer_size=10, seed=0)
    obs, _ = env.reset()
    rng = np.random.default_rng(0)
    actions = np.array([coverage.noisy_action(model, obs, 5.0, rng) for _ in range(200)])
    assert actions.shape == (200, 2) and np.all(np.abs(actions) <= 1.0)
    assert np.mean(np.abs(actions) == 1.0) > 0.5  # noise of std 5 saturates most actions
    deterministic, _ = model.predict(obs, deterministic=True)
    small = np.array([coverage.noisy_action(model, obs, 0.01, rng) for _ in range(20)])
    assert np.allclose(small, deterministic, atol=0.05) and not np.allclose(small, deterministic, atol=1e-6)
    env.close()


def test_command_line_on_a_gcsl_checkpoint(tmp_path, robotics_envs):
    from sb3_gcsl import GCSL

    env = make_eval_env("PointMaze_UMaze-v3", 0)
    model = GCSL("MultiInputPolicy", env, seed=0, policy_kwargs={"net_arch": [16]}, learning_starts=100)
    model.learn(200)  # under 1 episode: no training, the checkpoint's policy is its initial one
    env.close()
    checkpoints = tmp_path / "run" / "run_state" / "checkpoints"
    checkpoints.mkdir(parents=True)
    model.save(checkpoints / "rl_model_200_steps.zip")
    output = tmp_path / "coverage.csv"
    command = [sys.executable, "-m", "benchmarks", "coverage", "--episodes", "2", "--output", str(output),
               "--run", "gcsl", str(checkpoints / "rl_model_200_steps.zip")]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=300, cwd=Path(__file__).resolve().parents[1])
    assert result.returncode == 0, result.stderr[-2000:]
    with open(output) as file:
        (row,) = list(csv.DictReader(file))
    assert list(row) == list(coverage.COLUMNS)
    assert (row["algo"], row["run"], row["steps"], row["episodes"]) == ("gcsl", "run", "200", "2")
    assert 1 / 7 <= float(row["cells"]) <= 1 and 1 / 7 <= float(row["cells per episode"]) <= float(row["cells"])
    assert 0 <= float(row["success"]) <= float(row["reached"]) <= 1
    assert "| gcsl | run | 200 | 2 |" in result.stdout
