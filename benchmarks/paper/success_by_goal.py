"""
Where a policy fails: the success rate of saved models by the kind of goal. Each model is evaluated with the paper's
protocol on ``common.make_eval_env``'s goals (greedy episodes, success = the env's ``info["is_success"]`` at the last
step: final distance under its ``distance_threshold``, 0.45 in PointMaze), and every episode is also classified by its
start and goal (``GROUPS``) and by whether the agent came within the success radius at any step (so a failure that
reached the goal and left it is told apart from one that never got there). ``--sampled`` also evaluates each model with
actions sampled from its policy instead of its most likely actions. The goal groups:

- GoalFourRooms-v0: the goal's room (the start is in the bottom-left room; the top-right room is two doorways away);
- GoalLunarLander-v0 and GoalLunarLanderContinuous-v0: landed goals (both legs down on the ground) and goals
  hovering above the pad, half of each;
- PointMaze_UMaze-v3 and PointMaze_Medium-v3 (random start and goal cells): how many maze cells the shortest path from
  the start's cell to the goal's cell crosses (``cells_apart``; in the U maze, 4 and more is around the bend).

    python -m benchmarks success_by_goal --algo gcsl --seed 0 --episodes 200 --sampled \\
        logs/figure3/gcsl_GoalFourRooms-v0_seed0_n200000/run_state/checkpoints/rl_model_200000_steps.zip
    python -m benchmarks success_by_goal --env GoalLunarLander-v0 --algo gcsl --seed 0 --episodes 200 \\
        logs/figure3/gcsl_GoalLunarLander-v0_seed0_n200000/run_state/checkpoints/rl_model_200000_steps.zip
    python -m benchmarks success_by_goal --env PointMaze_UMaze-v3 --algo gcsl --seed 0 --episodes 200 --sampled \\
        logs/robotics/gcsl_PointMaze_UMaze-v3_seed0_n100000/run_state/checkpoints/rl_model_100000_steps.zip
    python -m benchmarks success_by_goal --env PointMaze_UMaze-v3 --algo td3 --seed 0 --episodes 200 \\
        logs/robotics/td3_sb3her_PointMaze_UMaze-v3_seed0_n100000/run_state/checkpoints/rl_model_100000_steps.zip
"""

import argparse
from collections import deque
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import make_eval_env, print_table
from sb3_gcsl.common.validation import non_negative_int, positive_int

ROOMS = ("bottom-left (start)", "bottom-right", "top-left", "top-right")
LANDER_GOALS = ("landed", "hovering")
# PointMaze groups: (name, fewest cells between the start's and the goal's cell), in order. Start and goal cells differ
# (the env keeps the start cell's centre over 0.5 from the goal), so the U maze's 42 ordered pairs of its 7 cells give
# 12 pairs 1 cell apart, 18 pairs 2-3 apart and 12 pairs 4-6 apart; the medium maze's 26 cells give 56, 130, 268, 196
U_MAZE_GROUPS = (("same or next cell", 0), ("2-3 cells", 2), ("around the bend (4+ cells)", 4))
MEDIUM_MAZE_GROUPS = (("0-1 cells", 0), ("2-3 cells", 2), ("4-6 cells", 4), ("7+ cells", 7))
STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1))  # moves between neighbouring maze cells (row, column)


def room(goal: np.ndarray) -> str:
    """:return: the name of the room of a GoalFourRooms-v0 goal position (x, y)"""
    return ROOMS[int(goal[0] > 0) + 2 * int(goal[1] > 0)]


def lander_goal(goal: np.ndarray) -> str:
    """:return: whether a Lunar Lander goal (x, y, angle, left contact, right contact) is landed or hovering"""
    return LANDER_GOALS[0] if goal[3] > 0.5 else LANDER_GOALS[1]


def maze_cell(maze: Any, position: np.ndarray) -> tuple[int, int]:
    """
    :param maze: a gymnasium-robotics ``Maze`` (a maze env's ``unwrapped.maze``)
    :param position: an (x, y) position in the maze (an achieved or desired goal)
    :return: the (row, column) of its cell in ``maze.maze_map``
    """
    row, column = maze.cell_xy_to_rowcol(np.asarray(position, dtype=np.float64))
    return int(row), int(column)


def free_cells(maze: Any) -> list[tuple[int, int]]:
    """:return: the (row, column) of every cell of ``maze.maze_map`` that is not a wall (1), in row order"""
    return [(row, column) for row, cells in enumerate(maze.maze_map) for column, cell in enumerate(cells) if cell != 1]


def cell_distances(maze: Any, cell: tuple[int, int]) -> dict[tuple[int, int], int]:
    """
    :param maze: a gymnasium-robotics ``Maze``
    :param cell: a free cell (row, column)
    :return: the number of moves to a neighbouring cell (up, down, left, right) along the shortest path from ``cell``
        to every free cell it connects to (``cell`` itself: 0)
    """
    free, distances, queue = set(free_cells(maze)), {cell: 0}, deque([cell])
    while queue:
        row, column = current = queue.popleft()
        for d_row, d_column in STEPS:
            neighbour = (row + d_row, column + d_column)
            if neighbour in free and neighbour not in distances:
                distances[neighbour] = distances[current] + 1
                queue.append(neighbour)
    return distances


def cells_apart(maze: Any, start: np.ndarray, goal: np.ndarray) -> int:
    """:return: the length in cells of the shortest path in ``maze`` from the cell of ``start`` to that of ``goal``"""
    return cell_distances(maze, maze_cell(maze, start))[maze_cell(maze, goal)]


def maze_group(groups: tuple[tuple[str, int], ...], env: Any, start: np.ndarray, goal: np.ndarray) -> str:
    """
    :param groups: (name, fewest cells apart) of each group, in increasing order (``U_MAZE_GROUPS``)
    :param env: a PointMaze env (its ``unwrapped.maze``)
    :param start: the episode's first achieved goal (the start position)
    :param goal: the episode's goal
    :return: the name of the last group whose fewest cells is at most ``cells_apart(start, goal)``
    """
    cells = cells_apart(env.unwrapped.maze, start, goal)
    return [name for name, fewest in groups if fewest <= cells][-1]


def goal_only(group_of: Callable[[np.ndarray], str]) -> Callable[[Any, np.ndarray, np.ndarray], str]:
    """:return: a group function of (env, start, goal) for one of the goal alone (``room``, ``lander_goal``)"""
    return lambda env, start, goal: group_of(goal)


# env id -> (the groups in table order, the group of an episode from the env, its start and its goal)
GROUPS: dict[str, tuple[tuple[str, ...], Callable[[Any, np.ndarray, np.ndarray], str]]] = {
    "GoalFourRooms-v0": (ROOMS, goal_only(room)),
    "GoalLunarLander-v0": (LANDER_GOALS, goal_only(lander_goal)),
    "GoalLunarLanderContinuous-v0": (LANDER_GOALS, goal_only(lander_goal)),
    "PointMaze_UMaze-v3": (tuple(name for name, _ in U_MAZE_GROUPS), partial(maze_group, U_MAZE_GROUPS)),
    "PointMaze_Medium-v3": (tuple(name for name, _ in MEDIUM_MAZE_GROUPS), partial(maze_group, MEDIUM_MAZE_GROUPS)),
}


def episodes(model: Any, env_id: str, seed: int, n_episodes: int, deterministic: bool = True) -> list[dict[str, Any]]:
    """
    :param model: anything with SB3's ``predict``
    :param env_id: a key of :data:`GROUPS`
    :param seed: training seed (selects the evaluation goals)
    :param n_episodes: episodes
    :param deterministic: greedy actions (the paper's protocol) instead of samples of the policy
    :return: per episode: the group of its start and goal, the final and the smallest distance to the goal, and whether
        it was within the success radius (``info["is_success"]``) at the last step and at any step
    """
    env = make_eval_env(env_id, seed)
    group_of = GROUPS[env_id][1]
    results = []
    for _ in range(n_episodes):
        obs, _ = env.reset()  # the goals of evaluate_model, which also resets before each episode
        goal, start_position = obs["desired_goal"].copy(), obs["achieved_goal"].copy()
        distances, successes, state, done, start = [], [], None, False, True
        while not done:
            action, state = model.predict(obs, state=state, episode_start=np.array([start]), deterministic=deterministic)
            obs, _, terminated, truncated, info = env.step(action)
            distances.append(float(info["distance"]))
            successes.append(bool(info["is_success"]))
            done, start = terminated or truncated, False
        results.append(
            {"group": group_of(env, start_position, goal), "final": distances[-1], "closest": min(distances),
             "success": successes[-1], "reached": any(successes)}
        )  # fmt: skip
    env.close()
    return results


def table_rows(label: str, groups: tuple[str, ...], results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """:return: one table row per goal group (and one for all goals) of a model's episodes"""
    rows = []
    for name in (*groups, "all"):
        group = [result for result in results if name in ("all", result["group"])]
        if not group:
            continue
        success = np.array([result["success"] for result in group])
        reached = np.array([result["reached"] for result in group])
        rows.append(
            {
                "model": label,
                "goals": name,
                "episodes": len(group),
                "success": f"{success.mean():.2f}",
                "reached at any step": f"{reached.mean():.2f}",
                "reached, then left": f"{np.mean(reached & ~success):.2f}",
                "final distance": f"{np.mean([result['final'] for result in group]):.3f}",
                "closest distance": f"{np.mean([result['closest'] for result in group]):.3f}",
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="+", type=Path, help="saved models (.zip)")
    parser.add_argument("--env", default="GoalFourRooms-v0", choices=list(GROUPS), help="the models' env")
    parser.add_argument("--algo", default="gcsl", help="zoo algorithm name of the models")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="training seed (evaluation goals)")
    parser.add_argument("--episodes", type=positive_int, default=200)
    parser.add_argument("--sampled", action="store_true", help="also evaluate with actions sampled from the policy")
    parser.add_argument("--labels", nargs="+", help="a name for each model in the table (default: the file names)")
    args = parser.parse_args()

    import torch as th
    from rl_zoo3.utils import ALGOS  # with gcsl and wgcsl, added by sb3_gcsl's import hook

    th.set_num_threads(1)
    labels = args.labels or [path.stem for path in args.models]
    if len(labels) != len(args.models):
        parser.error(f"--labels needs one name per model ({len(args.models)}), got {len(labels)}")
    rows = []
    for path, name in zip(args.models, labels, strict=True):
        env = make_eval_env(args.env, args.seed)  # HerReplayBuffer models (TD3-HER) load only with an env
        model = ALGOS[args.algo].load(path, env=env, device="cpu", custom_objects={"buffer_size": 1})
        env.close()
        for deterministic in (True, False) if args.sampled else (True,):
            label = f"{name} ({model.num_timesteps} steps, {'greedy' if deterministic else 'sampled'})"
            rows += table_rows(label, GROUPS[args.env][0], episodes(model, args.env, args.seed, args.episodes, deterministic))
    print_table(rows, list(rows[0]))


if __name__ == "__main__":
    main()
