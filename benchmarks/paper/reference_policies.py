"""
Policies that learn nothing, evaluated with the paper's protocol: what a success rate has to beat on each env.

For every env (``--envs``) and training seed (``--seeds``), ``evaluate_goal_policy`` runs ``--eval-episodes``
greedy episodes on ``make_eval_env``'s goals for that seed (the goals every trained model of the seed is evaluated
on) with two policies: ``random`` (uniformly random actions; the action space seeded with the seed) and ``zero``
(the all-zero action of a Box action space, action 0 of a Discrete one: on Lunar Lander "do nothing", a lander that
falls). Rows go to ``--output`` (default ``benchmarks/results/reference_policies.csv``, rewritten) and the mean ±
std over seeds is printed as a table.

    python -m benchmarks reference_policies
    python -m benchmarks reference_policies --envs PointMaze_UMaze-v3 FetchPush-v4 --seeds 0
"""

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from gymnasium import spaces

from benchmarks.common import EVAL_EPISODES, RESULTS_DIR, make_eval_env, mean_std, print_table, write_csv
from sb3_gcsl.common.validation import non_negative_int, positive_int

ENVS = (
    "GoalFourRooms-v0",
    "GoalPusher-v0",
    "GoalLunarLanderContinuous-v0",
    "GoalLunarLander-v0",
    "FetchReach-v4",
    "FetchPush-v4",
    "PointMaze_UMaze-v3",
    "PointMaze_Medium-v3",
)
COLUMNS = ("env", "policy", "seed", "success_rate", "final_distance")


class ReferencePolicy:
    """
    A policy with SB3's ``predict`` that ignores the observation.

    :param action_space: the env's action space
    :param kind: ``random`` (uniformly random actions) or ``zero`` (the all-zero action)
    :param seed: seed of the action space's sampler
    """

    def __init__(self, action_space: spaces.Space, kind: str, seed: int) -> None:
        if kind not in ("random", "zero"):
            raise ValueError(f"kind must be 'random' or 'zero', got {kind!r}")
        self.action_space = action_space
        self.kind = kind
        self.action_space.seed(seed)

    def predict(self, observation: dict[str, np.ndarray], state: Any = None, episode_start: Any = None, **_: Any):
        """:return: one action per env of the (vectorized) observation, and ``state`` unchanged"""
        n_envs = len(next(iter(observation.values())))
        if self.kind == "random":
            actions = np.stack([self.action_space.sample() for _ in range(n_envs)])
        else:
            zero = np.zeros(self.action_space.shape, dtype=self.action_space.dtype)
            actions = np.stack([zero] * n_envs)
        return actions, state


def evaluate(env_id: str, kind: str, seed: int, n_eval_episodes: int) -> dict[str, Any]:
    """
    :param env_id: env id
    :param kind: ``random`` or ``zero``
    :param seed: training seed (the evaluation goals are that seed's)
    :param n_eval_episodes: episodes
    :return: the CSV row
    """
    from sb3_gcsl.common.evaluation import evaluate_goal_policy

    # common.evaluate_model's protocol (these policies have no observation normalization), on one env
    env = make_eval_env(env_id, seed)
    try:
        result = evaluate_goal_policy(ReferencePolicy(env.action_space, kind, seed), env, n_eval_episodes)
    finally:
        env.close()
    return {
        "env": env_id,
        "policy": kind,
        "seed": seed,
        "success_rate": result["success_rate"],
        "final_distance": round(result["final_distance"], 4),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=list(ENVS))
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0, 1, 2])
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES)
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "reference_policies.csv")
    args = parser.parse_args()

    rows = [
        evaluate(env_id, kind, seed, args.eval_episodes)
        for env_id in args.envs
        for kind in ("random", "zero")
        for seed in args.seeds
    ]
    write_csv(rows, args.output, COLUMNS)
    table = []
    for env_id in args.envs:
        line: dict[str, Any] = {"env": env_id}
        for kind in ("random", "zero"):
            runs = [row for row in rows if row["env"] == env_id and row["policy"] == kind]
            line[f"{kind}: success"] = mean_std([row["success_rate"] for row in runs])
            line[f"{kind}: final distance"] = mean_std([row["final_distance"] for row in runs], 3)
        table.append(line)
    print_table(table, list(table[0]))


if __name__ == "__main__":
    main()
