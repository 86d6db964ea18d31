"""benchmarks/paper/success_by_goal.py: episodes split by the kind of goal, success against the env's own threshold."""

import subprocess
import sys
from pathlib import Path

import numpy as np

import sb3_gcsl.envs  # noqa: F401
from benchmarks.paper import success_by_goal
from sb3_gcsl import GCSL


class ZeroAction:
    """Engines off: the lander falls, reaching landed goals near the pad and leaving the hovering ones it passes."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(2, dtype=np.float32), state


def test_lunar_lander_goals_are_split_into_landed_and_hovering():
    results = success_by_goal.episodes(ZeroAction(), "GoalLunarLanderContinuous-v0", seed=0, n_episodes=20)
    assert {result["group"] for result in results} == {"landed", "hovering"}
    for result in results:
        assert result["success"] == (result["final"] < 0.08) and result["reached"] == (result["closest"] < 0.08)
        assert result["closest"] <= result["final"]
    rows = success_by_goal.table_rows("zero", success_by_goal.LANDER_GOALS, results)
    assert [row["goals"] for row in rows] == ["landed", "hovering", "all"]
    assert sum(row["episodes"] for row in rows[:2]) == rows[2]["episodes"] == 20
    assert rows[1]["success"] == "0.00"  # a falling lander ends on the ground, not above it


def test_command_line_on_four_rooms(tmp_path):
    path = tmp_path / "model.zip"
    GCSL("MultiInputPolicy", "GoalFourRooms-v0", seed=0).save(path)
    result = subprocess.run(
        [sys.executable, "-m", "benchmarks", "success_by_goal", "--episodes", "8", "--sampled", str(path)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=Path(__file__).resolve().parents[1],
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert "| model (0 steps, greedy) | bottom-left (start) |" in result.stdout and "sampled) | all | 8 |" in result.stdout


def test_point_maze_groups_count_cells_along_the_shortest_path():
    from gymnasium_robotics.envs.maze.maps import MEDIUM_MAZE, U_MAZE
    from gymnasium_robotics.envs.maze.maze_v4 import Maze

    maze = Maze(U_MAZE, maze_size_scaling=1.0, maze_height=0.4)  # free cells: the top row, (2, 3), the bottom row
    center = maze.cell_rowcol_to_xy
    assert success_by_goal.free_cells(maze) == [(1, 1), (1, 2), (1, 3), (2, 3), (3, 1), (3, 2), (3, 3)]
    noise = np.array([0.24, -0.24])  # within the env's position noise, 0.25 of a cell
    assert success_by_goal.maze_cell(maze, center(np.array([1, 2])) + noise) == (1, 2)
    # (1, 1) and (3, 1) are side by side in the map but 6 cells apart around the U's wall
    assert success_by_goal.cells_apart(maze, center(np.array([1, 1])), center(np.array([3, 1]))) == 6
    assert success_by_goal.cells_apart(maze, center(np.array([3, 3])), center(np.array([1, 3]))) == 2

    class Env:  # a PointMaze env as maze_group reads it
        unwrapped = type("Unwrapped", (), {"maze": maze})

    group_of = success_by_goal.GROUPS["PointMaze_UMaze-v3"][1]
    pairs = {((1, 1), (1, 2)): "same or next cell", ((1, 3), (2, 3)): "same or next cell", ((1, 2), (2, 3)): "2-3 cells",
             ((1, 3), (3, 1)): "around the bend (4+ cells)", ((3, 2), (1, 1)): "around the bend (4+ cells)",
             ((1, 1), (1, 1)): "same or next cell", ((1, 1), (3, 3)): "around the bend (4+ cells)"}  # fmt: skip
    for (start, goal), group in pairs.items():
        assert group_of(Env(), center(np.array(start)) + 0.2, center(np.array(goal)) - 0.2) == group, (start, goal)
    medium = Maze(MEDIUM_MAZE, maze_size_scaling=1.0, maze_height=0.4)
    assert max(success_by_goal.cell_distances(medium, (1, 1)).values()) == 11
    assert set(success_by_goal.cell_distances(medium, (1, 1))) == set(success_by_goal.free_cells(medium))


def test_point_maze_episodes_record_the_start(robotics_envs):
    results = success_by_goal.episodes(ZeroAction(), "PointMaze_UMaze-v3", seed=0, n_episodes=6)
    groups = success_by_goal.GROUPS["PointMaze_UMaze-v3"][0]
    assert {result["group"] for result in results} <= set(groups)
    for result in results:  # the ball stays where it starts, over 0.5 from the goal
        assert not result["reached"] and not result["success"] and result["closest"] > 0.45
    rows = success_by_goal.table_rows("zero", groups, results)
    assert rows[-1]["goals"] == "all" and rows[-1]["reached at any step"] == "0.00"
