"""
How much of a PointMaze the data collector covers over training, from a run's checkpoints. For each checkpoint, the
behaviour that collected the training data is rolled out for ``--episodes`` episodes on ``common.make_eval_env``'s
starts and goals (the env's own random ones; the same for every checkpoint of a seed):

- GCSL (and WGCSL): ``model.predict(obs, deterministic=False)``, actions sampled from the policy (training's
  collection with the library's ``exploration_alpha=1, exploration_epsilon=0``, which the PointMaze entries of
  ``zoo_hyperparams/gcsl.yml`` keep; before ``random_exploration_steps``, 10,000, training acts uniformly instead);
- TD3 (and other off-policy SB3 models): the deterministic action plus Gaussian noise of std ``--noise-std`` (0.2, the
  ``noise_std`` of ``zoo_hyperparams/td3_sb3her.yml``) in the [-1, 1] scaled action space, clipped to it, as SB3's
  ``_sample_action`` does.

Per checkpoint it reports, from the achieved goal (the ball's position) at every step, the reset included: the
fraction of the maze's free cells visited in all episodes together (``cells``; the starts alone are spread over all
cells, so this saturates fast) and per episode (``cells per episode``), the fraction of the free area's squares of
1/``--squares`` cell side visited in all episodes (``area``), the mean over episodes of the farthest cell reached from
the start cell, counted along the maze's shortest paths (``farthest``), and the fractions of episodes within the
success radius (``info["is_success"]``) at any step (``reached``) and at the last step (``success``). The rows go to
``--output`` (rewritten) and are printed as a Markdown table.

    GCSL=logs/robotics/gcsl_PointMaze_UMaze-v3_seed0_n100000/run_state/checkpoints
    TD3=logs/robotics/td3_sb3her_PointMaze_UMaze-v3_seed0_n100000/run_state/checkpoints
    python -m benchmarks coverage --env PointMaze_UMaze-v3 --seed 0 --episodes 20 \\
        --run gcsl $GCSL/rl_model_{10000,30000,50000,100000}_steps.zip --run td3 $TD3/rl_model_*_steps.zip
"""

import argparse
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import RESULTS_DIR, load_checkpoint, make_eval_env, print_table, write_csv
from benchmarks.paper.success_by_goal import cell_distances, free_cells, maze_cell
from sb3_gcsl.common.validation import non_negative_int, positive_int

GCSL_ALGOS = ("gcsl", "wgcsl")
TD3_NOISE_STD = 0.2  # noise_std of zoo_hyperparams/td3_sb3her.yml
COLUMNS = ("algo", "run", "steps", "episodes", "cells", "cells per episode", "area", "farthest", "reached", "success")

# (observation, steps taken in the episode before this one) -> action
Behaviour = Callable[[dict[str, np.ndarray], int], np.ndarray]


def noisy_action(model: Any, obs: dict[str, np.ndarray], noise_std: float, rng: np.random.Generator) -> np.ndarray:
    """
    :param model: an SB3 off-policy model with a Box action space (TD3)
    :param obs: an observation
    :param noise_std: standard deviation of the Gaussian noise, in the [-1, 1] scaled action space
    :param rng: random generator of the noise
    :return: the model's deterministic action plus the noise, clipped to the action space
    """
    action, _ = model.predict(obs, deterministic=True)
    scaled = model.policy.scale_action(action)
    noisy = np.clip(scaled + rng.normal(0.0, noise_std, size=scaled.shape), -1.0, 1.0)
    return model.policy.unscale_action(noisy).astype(model.action_space.dtype)


def exploratory_behaviour(algo: str, model: Any, noise_std: float = TD3_NOISE_STD, seed: int = 0) -> Behaviour:
    """
    :param algo: zoo algorithm name of the model
    :param model: the loaded model
    :param noise_std: Gaussian action noise for the algorithms other than GCSL / WGCSL
    :param seed: seed of the noise (GCSL samples with torch's generator)
    :return: the behaviour that collects the algorithm's training data (see the module docstring)
    """
    if algo in GCSL_ALGOS:

        def sample(obs: dict[str, np.ndarray], step: int) -> np.ndarray:
            # state: the steps taken, for the remaining horizon of a horizon-conditioned policy
            return model.predict(obs, state=np.array([step]), episode_start=np.array([step == 0]), deterministic=False)[0]

        return sample
    rng = np.random.default_rng(seed)
    return lambda obs, step: noisy_action(model, obs, noise_std, rng)


def rollout(env: Any, behaviour: Behaviour) -> tuple[np.ndarray, bool, bool]:
    """
    One episode of ``behaviour`` from ``env.reset()``.

    :return: the achieved goals of every step (the reset's first), shape (steps + 1, 2), and whether the env reported
        ``is_success`` at any step and at the last step
    """
    obs, _ = env.reset()
    positions, successes, done, step = [obs["achieved_goal"].copy()], [], False, 0
    while not done:
        obs, _, terminated, truncated, info = env.step(behaviour(obs, step))
        positions.append(obs["achieved_goal"].copy())
        successes.append(bool(info["is_success"]))
        done, step = terminated or truncated, step + 1
    return np.array(positions), any(successes), successes[-1]


def square(maze: Any, position: np.ndarray, squares: int) -> tuple[int, int]:
    """:return: (row, column) of the square of 1/``squares`` cell side that holds ``position``, on the maze's grid"""
    scale = maze.maze_size_scaling / squares
    return (
        int(np.floor((maze.y_map_center - position[1]) / scale)),
        int(np.floor((position[0] + maze.x_map_center) / scale)),
    )


def coverage(maze: Any, trajectories: Sequence[np.ndarray], squares: int = 4) -> dict[str, float]:
    """
    :param maze: a gymnasium-robotics ``Maze`` (``env.unwrapped.maze``)
    :param trajectories: the achieved goals of each episode, the start first, shape (steps + 1, 2) each
    :param squares: squares per cell side for ``area``
    :return: ``cells``, ``cells per episode``, ``area`` and ``farthest`` (see the module docstring)
    """
    free, offsets = free_cells(maze), [(i, j) for i in range(squares) for j in range(squares)]
    free_squares = {(row * squares + i, column * squares + j) for row, column in free for i, j in offsets}
    visited, visited_squares, per_episode, farthest = set(), set(), [], []
    for positions in trajectories:
        cells = {maze_cell(maze, position) for position in positions} & set(free)
        distances = cell_distances(maze, maze_cell(maze, positions[0]))
        visited |= cells
        visited_squares |= {square(maze, position, squares) for position in positions} & free_squares
        per_episode.append(len(cells) / len(free))
        farthest.append(max(distances[cell] for cell in cells))
    return {
        "cells": len(visited) / len(free),
        "cells per episode": float(np.mean(per_episode)),
        "area": len(visited_squares) / len(free_squares),
        "farthest": float(np.mean(farthest)),
    }


def run_name(path: Path) -> str:
    """:return: the run folder of a zoo checkpoint (``<run>/run_state/checkpoints/rl_model_N_steps.zip``), else its folder"""
    return path.parents[2].name if path.parent.name == "checkpoints" and len(path.parents) > 2 else path.parent.name


def checkpoint_row(
    algo: str, path: Path, env_id: str, seed: int, n_episodes: int, noise_std: float = TD3_NOISE_STD, squares: int = 4
) -> dict[str, Any]:
    """
    Load a checkpoint and measure the coverage of its exploratory behaviour.

    :param algo: zoo algorithm name
    :param path: the checkpoint (.zip)
    :param env_id: a PointMaze env id
    :param seed: training seed (the starts and goals of ``make_eval_env``)
    :param n_episodes: episodes
    :param noise_std: Gaussian action noise for the algorithms other than GCSL / WGCSL
    :param squares: squares per cell side for ``area``
    :return: a row with :data:`COLUMNS`
    """
    model, _ = load_checkpoint(algo, path, env_id, seed)
    behaviour = exploratory_behaviour(algo, model, noise_std, seed)
    env = make_eval_env(env_id, seed)
    episodes = [rollout(env, behaviour) for _ in range(n_episodes)]
    covered = coverage(env.unwrapped.maze, [positions for positions, _, _ in episodes], squares)
    env.close()
    return {
        "algo": algo,
        "run": run_name(path),
        "steps": model.num_timesteps,
        "episodes": n_episodes,
        **{name: round(value, 3) for name, value in covered.items()},
        "reached": float(np.mean([reached for _, reached, _ in episodes])),
        "success": float(np.mean([success for _, _, success in episodes])),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument(
        "--run", nargs="+", action="append", required=True, metavar=("ALGO", "MODEL"),
        help="a zoo algorithm name and its checkpoints (.zip); repeat for more algorithms",
    )  # fmt: skip
    parser.add_argument("--env", default="PointMaze_UMaze-v3", help="the models' env (a PointMaze id)")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="training seed (starts and goals)")
    parser.add_argument("--episodes", type=positive_int, default=20)
    parser.add_argument("--noise-std", type=float, default=TD3_NOISE_STD, help="TD3's action noise")
    parser.add_argument("--squares", type=positive_int, default=4, help="squares per cell side for the area column")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "pointmaze_coverage.csv")
    args = parser.parse_args()
    if any(len(run) < 2 for run in args.run):
        parser.error("--run needs an algorithm name and at least one checkpoint")

    import torch as th

    th.set_num_threads(1)
    th.manual_seed(args.seed)  # GCSL's samples
    rows = []
    for algo, *paths in args.run:
        for path in map(Path, paths):
            rows.append(checkpoint_row(algo, path, args.env, args.seed, args.episodes, args.noise_std, args.squares))
            print(f"{algo} {rows[-1]['steps']} steps: cells per episode {rows[-1]['cells per episode']:.2f}", flush=True)
    rows.sort(key=lambda row: (row["algo"], row["run"], row["steps"]))
    write_csv(rows, args.output, COLUMNS)
    print_table(rows, COLUMNS)


if __name__ == "__main__":
    main()
