"""
Why does GCSL trail TD3-HER on GoalFourRooms-v0 at small budgets? Exploration, discretization and horizon
ablations of GCSL at the budget of ``benchmarks/figure3.py``'s committed run (15,000 steps, warm-up scaled the same
way), evaluated like it (50 greedy episodes, evaluation env seeded 1000 + seed).

    python benchmarks/ablation.py --seeds 3 --timesteps 15000 --jobs 2
    python benchmarks/ablation.py --env GoalPusher-v0 --variants "figure3 warm-up (random steps = budget/10)" \
        "time-varying policy (horizon input)"

Prints a table and writes a CSV (default ``benchmarks/results/ablation.csv``; use ``--output`` not to overwrite it).
"""

import argparse
import csv
import os
import time
from concurrent.futures import ProcessPoolExecutor
from itertools import product

import numpy as np

VARIANTS: dict[str, dict] = {
    "figure3 warm-up (random steps = budget/10)": {},
    "random steps = budget/4": {"random_fraction": 0.25},
    "exploration_alpha = 0.5": {"exploration_alpha": 0.5},
    "exploration_epsilon = 0.2": {"exploration_epsilon": 0.2},
    "n_bins = 5": {"policy_kwargs": dict(n_bins=5)},
    "time-varying policy (horizon input)": {"policy_kwargs": dict(horizon_conditioned=True)},
}


def run(variant: str, env_id: str, seed: int, timesteps: int) -> dict:
    """
    Train one GCSL run with the zoo file's settings and one variant, then evaluate it like figure3.py.

    :param variant: key of ``VARIANTS``
    :param env_id: env id
    :param seed: training seed (evaluation env seeded with 1000 + seed)
    :param timesteps: env steps
    :return: one result row
    """
    import torch as th
    from stable_baselines3.common.env_util import make_vec_env

    import sb3_gcsl.envs  # noqa: F401
    from sb3_gcsl import GCSL
    from sb3_gcsl.common.evaluation import evaluate_goal_policy

    th.set_num_threads(1)
    settings = dict(VARIANTS[variant])
    random_steps = int(timesteps * settings.pop("random_fraction", 0.1))
    start = time.perf_counter()
    model = GCSL(
        "MultiInputPolicy",
        env_id,
        seed=seed,
        learning_starts=timesteps // 20,
        random_exploration_steps=random_steps,
        **{**settings, "policy_kwargs": {"net_arch": [400, 300], "n_bins": 3, **settings.get("policy_kwargs", {})}},
    )
    model.learn(timesteps)
    result = evaluate_goal_policy(model, make_vec_env(env_id, n_envs=1, seed=1000 + seed), n_eval_episodes=50)
    return dict(
        variant=variant,
        env=env_id,
        seed=seed,
        timesteps=timesteps,
        success_rate=result["success_rate"],
        final_distance=round(result["final_distance"], 4),
        wall_seconds=round(time.perf_counter() - start, 1),
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRooms-v0")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--timesteps", type=int, default=15_000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS), metavar="VARIANT")
    parser.add_argument("--output", default=os.path.join("benchmarks", "results", "ablation.csv"))
    args = parser.parse_args()

    jobs = list(product(args.variants, range(args.seeds)))
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(run, *zip(*[(v, args.env, s, args.timesteps) for v, s in jobs], strict=True)))
    with open(args.output, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"| variant | success (mean ± std over {args.seeds} seeds) | final distance |")
    print("| --- | --- | --- |")
    for variant in args.variants:
        success = np.array([r["success_rate"] for r in rows if r["variant"] == variant])
        distance = np.array([r["final_distance"] for r in rows if r["variant"] == variant])
        print(f"| {variant} | {success.mean():.2f} ± {success.std():.2f} | {distance.mean():.3f} ± {distance.std():.3f} |")
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
