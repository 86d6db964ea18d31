"""
Regenerating OGBench's datasets without internet with OGBench's published procedure (its
``data_gen_scripts/generate_locomaze.py`` and ``generate_manipspace.py``, with the settings of ``commands.sh``).
"""

import argparse
import os
import pathlib
import time
from collections import defaultdict
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from sb3_gcsl.common.validation import non_negative_float, non_negative_int, positive_int
from sb3_gcsl.envs.ogbench.ids import DATASET_KINDS, import_ogbench, ogbench_env_id, seeded_global_numpy

# Episodes of OGBench's published manipulation datasets (data_gen_scripts/commands.sh), for the play and noisy kinds
_MANIPSPACE_EPISODES = {
    "cube-single-v0": 1000,
    "cube-double-v0": 1000,
    "cube-triple-v0": 3000,
    "cube-quadruple-v0": 5000,
    "scene-v0": 1000,
    "puzzle-3x3-v0": 1000,
    "puzzle-4x4-v0": 1000,
    "puzzle-4x5-v0": 3000,
    "puzzle-4x6-v0": 5000,
}


@dataclass(frozen=True)
class DatasetRecipe:
    """
    How OGBench collected one of its datasets (``data_gen_scripts/commands.sh``).

    :param env_id: the env
    :param kind: ``"navigate"`` or ``"stitch"`` (point mazes), ``"play"`` or ``"noisy"`` (manipulation)
    :param num_episodes: number of episodes
    :param max_episode_steps: rows per episode (an episode of T rows has T - 1 transitions)
    :param noise: point mazes: standard deviation of the Gaussian action noise; ``play``: the plan oracles' noise;
        ``noisy``: the largest per-episode noise level of the Markov oracles
    :param p_random_action: probability of a uniformly random action at each step
    """

    env_id: str
    kind: str
    num_episodes: int
    max_episode_steps: int
    noise: float
    p_random_action: float = 0.0


def dataset_recipe(name: str) -> DatasetRecipe:
    """
    :param name: an OGBench dataset name, e.g. ``pointmaze-medium-navigate-v0`` or ``cube-single-play-v0``
    :return: how OGBench collected it
    """
    parts = name.split("-")
    kind = parts[-2] if len(parts) >= 3 else ""
    env_id = ogbench_env_id(name)
    if kind not in DATASET_KINDS:
        raise ValueError(
            f"{name!r} is not a dataset name: add the kind, e.g. {env_id[:-3]}-navigate-v0 or {env_id[:-3]}-play-v0."
        )
    if env_id.startswith("pointmaze-") and kind in ("navigate", "stitch"):
        if kind == "stitch":
            return DatasetRecipe(env_id, kind, 5000, 201, 0.5)
        giant = env_id == "pointmaze-giant-v0"
        return DatasetRecipe(env_id, kind, 500 if giant else 1000, 2001 if giant else 1001, 0.5)
    if env_id in _MANIPSPACE_EPISODES and kind in ("play", "noisy"):
        p_random_action = 0.0 if kind == "play" else 0.2 if env_id.startswith("puzzle") else 0.1
        return DatasetRecipe(env_id, kind, _MANIPSPACE_EPISODES[env_id], 1001, 0.1, p_random_action)
    if env_id.split("-")[0] in ("antmaze", "humanoidmaze", "antsoccer"):
        raise ValueError(
            f"{name!r}: OGBench collected it with its trained SAC locomotion experts, which the ogbench package does not "
            "ship, so it cannot be regenerated here. Point-maze (navigate, stitch) and manipulation (play, noisy) "
            "datasets can."
        )
    raise ValueError(
        f"{name!r} is not one of OGBench's published datasets that can be regenerated: pointmaze-*-navigate-v0, "
        f"pointmaze-*-stitch-v0, or play / noisy of {', '.join(_MANIPSPACE_EPISODES)}."
    )


def _maze_cells(maze_map: np.ndarray) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """
    :param maze_map: OGBench's maze map (1: wall)
    :return: all free cells, and the free cells that are not corridor cells (OGBench's goal cells)
    """
    all_cells, vertex_cells = [], []
    for i in range(maze_map.shape[0]):
        for j in range(maze_map.shape[1]):
            if maze_map[i, j] != 0:
                continue
            all_cells.append((i, j))
            vertical = (
                maze_map[i - 1, j] == 0 and maze_map[i + 1, j] == 0 and maze_map[i, j - 1] == 1 and maze_map[i, j + 1] == 1
            )
            horizontal = (
                maze_map[i, j - 1] == 0 and maze_map[i, j + 1] == 0 and maze_map[i - 1, j] == 1 and maze_map[i + 1, j] == 1
            )
            if not (vertical or horizontal):
                vertex_cells.append((i, j))
    return all_cells, vertex_cells


def _cells_at_distance(maze_map: np.ndarray, start: tuple[int, int], steps: int) -> list[tuple[int, int]]:
    """
    :param maze_map: OGBench's maze map (1: wall)
    :param start: a free cell
    :param steps: the distance in moves between neighbouring free cells
    :return: the free cells exactly ``steps`` moves from ``start`` (breadth-first order)
    """
    distance = np.full(maze_map.shape, -1)
    distance[start] = 0
    queue, found = [start], []
    while queue:
        i, j = queue.pop(0)
        for di, dj in ((-1, 0), (0, -1), (1, 0), (0, 1)):
            ni, nj = i + di, j + dj
            if (
                0 <= ni < maze_map.shape[0]
                and 0 <= nj < maze_map.shape[1]
                and maze_map[ni, nj] == 0
                and distance[ni, nj] == -1
            ):
                distance[ni, nj] = distance[i, j] + 1
                queue.append((ni, nj))
                if distance[ni, nj] == steps:
                    found.append((ni, nj))
    return found


def _collect_maze(
    recipe: DatasetRecipe, num_episodes: int, max_episode_steps: int, noise: float, seed: int, verbose: int
) -> list[dict[str, list]]:
    """
    OGBench's point-maze collection (``generate_locomaze.py``): the agent starts in a uniformly random free cell, its
    goal is a random non-corridor cell (``stitch``: a cell 4 moves away); the action is the unit vector toward the BFS
    oracle's subgoal plus N(0, noise) noise, clipped to [-1, 1]; ``navigate`` sets a new random goal at each success.

    :return: the episodes' rows
    """
    env = gym.make(recipe.env_id, terminate_at_goal=False, max_episode_steps=max_episode_steps)
    unwrapped = env.unwrapped
    all_cells, vertex_cells = _maze_cells(unwrapped.maze_map)
    episodes = []
    for index in range(num_episodes):
        init_ij = all_cells[np.random.randint(len(all_cells))]
        if recipe.kind == "navigate":
            goal_ij = vertex_cells[np.random.randint(len(vertex_cells))]
        else:
            near = _cells_at_distance(unwrapped.maze_map, init_ij, 4)
            goal_ij = near[np.random.randint(len(near))] if near else init_ij
        ob, _ = env.reset(seed=seed if index == 0 else None, options=dict(task_info=dict(init_ij=init_ij, goal_ij=goal_ij)))
        rows, done = defaultdict(list), False
        while not done:
            xy = unwrapped.get_xy()
            subgoal_xy, _ = unwrapped.get_oracle_subgoal(xy, unwrapped.cur_goal_xy)
            direction = subgoal_xy - xy
            direction = direction / (np.linalg.norm(direction) + 1e-6)
            action = np.clip(direction + np.random.normal(0, noise, direction.shape), -1, 1)
            next_ob, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            if info["success"] and recipe.kind == "navigate":
                unwrapped.set_goal(vertex_cells[np.random.randint(len(vertex_cells))])
            _append_row(rows, ob, action, done, info)
            ob = next_ob
        episodes.append(rows)
        _report_progress(index, num_episodes, verbose)
    env.close()
    return episodes


def _manipspace_oracles(env: gym.Env, recipe: DatasetRecipe, noise: float) -> dict[str, Any]:
    """
    :param env: the manipulation env in its data-collection mode
    :param recipe: the dataset
    :param noise: the oracles' noise level
    :return: OGBench's oracle for each target task of the env (``generate_manipspace.py``)
    """
    from ogbench.manipspace.oracles.markov.button_markov import ButtonMarkovOracle
    from ogbench.manipspace.oracles.markov.cube_markov import CubeMarkovOracle
    from ogbench.manipspace.oracles.markov.drawer_markov import DrawerMarkovOracle
    from ogbench.manipspace.oracles.markov.window_markov import WindowMarkovOracle
    from ogbench.manipspace.oracles.plan.button_plan import ButtonPlanOracle
    from ogbench.manipspace.oracles.plan.cube_plan import CubePlanOracle
    from ogbench.manipspace.oracles.plan.drawer_plan import DrawerPlanOracle
    from ogbench.manipspace.oracles.plan.window_plan import WindowPlanOracle

    min_norm = 0.4  # OGBench's minimum action norm of the Markov oracles
    plan = dict(noise=noise, noise_smoothing=0.5)
    if recipe.env_id.startswith("cube"):
        if recipe.kind == "noisy":
            return {"cube": CubeMarkovOracle(env=env, min_norm=min_norm)}
        return {"cube": CubePlanOracle(env=env, **plan)}
    if recipe.env_id.startswith("scene"):
        if recipe.kind == "noisy":
            return {
                "cube": CubeMarkovOracle(env=env, min_norm=min_norm, max_step=100),
                "button": ButtonMarkovOracle(env=env, min_norm=min_norm),
                "drawer": DrawerMarkovOracle(env=env, min_norm=min_norm),
                "window": WindowMarkovOracle(env=env, min_norm=min_norm),
            }
        return {
            "cube": CubePlanOracle(env=env, **plan),
            "button": ButtonPlanOracle(env=env, **plan),
            "drawer": DrawerPlanOracle(env=env, **plan),
            "window": WindowPlanOracle(env=env, **plan),
        }
    if recipe.kind == "noisy":
        return {"button": ButtonMarkovOracle(env=env, min_norm=min_norm, gripper_always_closed=True)}
    return {"button": ButtonPlanOracle(env=env, gripper_always_closed=True, **plan)}


def _stacking_probability(env_id: str) -> float:
    """
    :param env_id: a manipulation env
    :return: OGBench's per-episode probability of a stacking target (drawn from np.random for several cubes)
    """
    ranges = {"cube-double-v0": (0.0, 0.25), "cube-triple-v0": (0.05, 0.35), "cube-quadruple-v0": (0.1, 0.5)}
    if env_id == "cube-single-v0":
        return 0.0
    if env_id in ranges:
        return np.random.uniform(*ranges[env_id])
    return 0.5


def _healthy_scene_episode(qpos: list[np.ndarray]) -> bool:
    """
    OGBench's health check of a scene episode: the cube stays visible unless it is in the drawer.

    :param qpos: the episode's ``qpos`` rows
    :return: whether to keep the episode
    """
    block = np.array(qpos)[:, 14:17]
    too_far_right = (block[:, 1] >= 0.29).any()
    too_far_left = ((block[:, 1] <= -0.3) & ((block[:, 2] < 0.06) | (block[:, 2] > 0.08))).any()
    return not (too_far_right or too_far_left)


def _collect_manipspace(
    recipe: DatasetRecipe, num_episodes: int, max_episode_steps: int, noise: float, seed: int, verbose: int
) -> list[dict[str, list]]:
    """
    OGBench's manipulation collection (``generate_manipspace.py``): the env in its data-collection mode sets random
    targets; an oracle (``play``: plan oracles with temporally correlated noise; ``noisy``: Markov oracles with
    Gaussian noise of a per-episode level) acts toward the current one and a new target follows each finished one.

    :return: the episodes' rows
    """
    env = gym.make(recipe.env_id, terminate_at_goal=False, mode="data_collection", max_episode_steps=max_episode_steps)
    env.action_space.seed(seed)
    agents = _manipspace_oracles(env, recipe, noise)
    episodes, first_reset = [], True
    for index in range(num_episodes):
        while True:  # OGBench retries the rare unhealthy scene episodes
            ob, info = env.reset(seed=seed if first_reset else None)
            first_reset = False
            p_stack = _stacking_probability(recipe.env_id)
            xi = np.random.uniform(0, noise) if recipe.kind == "noisy" else 0.0
            agent = agents[info["privileged/target_task"]]
            agent.reset(ob, info)
            rows, done = defaultdict(list), False
            while not done:
                if np.random.rand() < recipe.p_random_action:
                    action = env.action_space.sample()
                else:
                    action = np.array(agent.select_action(ob, info))
                    if recipe.kind == "noisy":
                        action = action + np.random.normal(0, [xi, xi, xi, xi * 3, xi * 10], action.shape)
                action = np.clip(action, -1, 1)
                next_ob, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
                if agent.done:
                    agent_ob, agent_info = env.unwrapped.set_new_target(p_stack=p_stack)
                    agent = agents[agent_info["privileged/target_task"]]
                    agent.reset(agent_ob, agent_info)
                _append_row(rows, ob, action, done, info)
                ob = next_ob
            if not recipe.env_id.startswith("scene") or _healthy_scene_episode(rows["qpos"]):
                break
        episodes.append(rows)
        _report_progress(index, num_episodes, verbose)
    env.close()
    return episodes


def _append_row(rows: dict[str, list], ob: np.ndarray, action: np.ndarray, done: bool, info: dict[str, Any]) -> None:
    """Append one row in OGBench's layout: the observation before the step, its action, and the physics state."""
    rows["observations"].append(ob)
    rows["actions"].append(action)
    rows["terminals"].append(done)
    rows["qpos"].append(info["prev_qpos"])
    rows["qvel"].append(info["prev_qvel"])
    if "prev_button_states" in info:
        rows["button_states"].append(info["prev_button_states"])


def _report_progress(index: int, num_episodes: int, verbose: int) -> None:
    """Print the number of episodes collected, every tenth of them, when ``verbose >= 1``."""
    if verbose >= 1 and ((index + 1) % max(1, num_episodes // 10) == 0 or index + 1 == num_episodes):
        print(f"{index + 1}/{num_episodes} episodes", flush=True)


def _save_episodes(path: pathlib.Path, episodes: list[dict[str, list]]) -> None:
    """Write episodes in OGBench's non-compact layout (its dtypes), compressed like OGBench's files."""
    dtypes = {"terminals": bool, "button_states": np.int64}
    arrays = {
        key: np.array([row for episode in episodes for row in episode[key]], dtype=dtypes.get(key, np.float32))
        for key in episodes[0]
    }
    np.savez_compressed(path, **arrays)


def generate_dataset(
    name: str,
    out_path: str | os.PathLike,
    num_episodes: int | None = None,
    max_episode_steps: int | None = None,
    seed: int = 0,
    noise: float | None = None,
    validation: bool = False,
    verbose: int = 0,
) -> pathlib.Path:
    """
    Regenerate an OGBench dataset without internet, with OGBench's published procedure (``data_gen_scripts/``
    ``generate_locomaze.py`` and ``generate_manipspace.py`` with the settings of ``commands.sh``, see
    ``dataset_recipe``): point-maze ``navigate`` and ``stitch``, and the manipulation ``play`` and ``noisy`` datasets.
    The file has OGBench's non-compact layout: ``observations``, ``actions`` (float32), ``terminals`` (bool, True on
    each episode's last row), ``qpos`` and ``qvel`` (and ``button_states`` where the env has buttons) before each step.

    OGBench's scripts draw from NumPy's global RNG: it is seeded with ``seed`` for the collection (then restored), as are
    the env's first reset and action space. The episodes follow OGBench's procedure, not its files' random draws.

    :param name: the dataset name, e.g. ``pointmaze-medium-navigate-v0``, ``pointmaze-large-stitch-v0``,
        ``cube-single-play-v0``
    :param out_path: the ``.npz`` file to write (its folder is created)
    :param num_episodes: number of episodes (None: OGBench's, e.g. 1,000)
    :param max_episode_steps: rows per episode (None: OGBench's, e.g. 1,001)
    :param seed: random seed
    :param noise: the action noise level (None: OGBench's, 0.5 for point mazes, 0.1 for manipulation)
    :param validation: also write OGBench's validation file ``<out>-val.npz`` with ``num_episodes // 10`` more episodes
    :param verbose: 1 prints the progress
    :return: the path of the dataset written
    """
    recipe = dataset_recipe(name)
    num_episodes = recipe.num_episodes if num_episodes is None else num_episodes
    max_episode_steps = recipe.max_episode_steps if max_episode_steps is None else max_episode_steps
    noise = recipe.noise if noise is None else noise
    for label, value, low in (("num_episodes", num_episodes, 1), ("max_episode_steps", max_episode_steps, 2)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ValueError(f"{label} must be an int >= {low}, got {value!r}.")
    if not np.isfinite(noise) or noise < 0:
        raise ValueError(f"noise must be a finite number >= 0, got {noise!r}.")
    path = pathlib.Path(out_path).expanduser()
    if path.suffix != ".npz":
        raise ValueError(f"out_path must name an .npz file, got {os.fspath(out_path)!r}.")
    import_ogbench()
    total = num_episodes + (num_episodes // 10 if validation else 0)
    collect = _collect_maze if recipe.env_id.startswith("pointmaze") else _collect_manipspace
    with seeded_global_numpy(seed):
        episodes = collect(recipe, total, max_episode_steps, float(noise), seed, verbose)
    path.parent.mkdir(parents=True, exist_ok=True)
    _save_episodes(path, episodes[:num_episodes])
    if validation and total > num_episodes:
        _save_episodes(path.with_name(path.stem + "-val.npz"), episodes[num_episodes:])
    return path


def main(argv: Sequence[str] | None = None) -> None:
    """
    Command line: ``python -m sb3_gcsl.envs.ogbench generate <dataset-name> --out <path> [--episodes N] [--steps T]
    [--seed S] [--noise X] [--val] [--overwrite]`` regenerates an OGBench dataset offline (``generate_dataset``); an
    existing file is replaced only with ``--overwrite``.

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(
        prog="python -m sb3_gcsl.envs.ogbench",
        description="OGBench datasets for sb3_gcsl: regenerate them offline with OGBench's own procedure.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    generate = commands.add_parser(
        "generate",
        help="write an OGBench dataset (.npz) with OGBench's collection procedure",
        description="Regenerate an OGBench dataset offline with OGBench's published collection procedure "
        "(its data_gen_scripts and their settings); see sb3_gcsl.envs.ogbench.generate_dataset.",
    )
    generate.add_argument("dataset", help="dataset name, e.g. pointmaze-medium-navigate-v0 or cube-single-play-v0")
    generate.add_argument("--out", required=True, help="the .npz file to write (required)")
    generate.add_argument("--episodes", type=positive_int, help="number of episodes (default: OGBench's, e.g. 1000)")
    generate.add_argument("--steps", type=positive_int, help="rows per episode (default: OGBench's, e.g. 1001)")
    generate.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: %(default)s)")
    generate.add_argument("--noise", type=non_negative_float, help="action noise level (default: OGBench's, 0.5 or 0.1)")
    generate.add_argument("--val", action="store_true", help="also write <out>-val.npz with episodes // 10 episodes")
    generate.add_argument("--overwrite", action="store_true", help="replace the files if they exist (default: refuse)")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out).expanduser()
    existing = [path for path in (out, out.with_name(out.stem + "-val.npz"))[: 1 + args.val] if path.exists()]
    if existing and not args.overwrite:
        generate.error(f"{existing[0]} exists; pass --overwrite to replace it, or choose another --out.")
    start = time.perf_counter()
    try:
        path = generate_dataset(args.dataset, out, args.episodes, args.steps, args.seed, args.noise, args.val, verbose=1)
    except ValueError as error:
        generate.error(str(error))
    print(f"Wrote {path} in {time.perf_counter() - start:.1f} s")
