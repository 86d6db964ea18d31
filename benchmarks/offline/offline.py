"""
Offline GCSL: ``train_offline`` alone on datasets of different quality, against online GCSL given as many env steps as
the offline runs take gradient steps.

For each env (``--envs``; every one with a scripted expert in ``sb3_gcsl.envs.scripted``), seed and dataset, the data
are recorded for that seed (``sb3_gcsl.demonstrations.rollout_episodes``, seeds disjoint from training and
evaluation): ``expert`` (the scripted controller), ``noisy-expert`` (the same with Gaussian action noise of standard
deviation ``--noise`` times half the action range, clipped) and ``random`` (uniformly random actions), each with every
``--episodes`` count. The offline model is GCSL with ``zoo_hyperparams/gcsl.yml``'s settings, built on an
``OfflineEnv`` (spaces only: it could not step an env if it tried), given the episodes with ``add_demonstrations``
and trained with ``train_offline(--gradient-steps)``. The online baseline (``data = online``) is the same GCSL trained
by ``learn`` for ``--gradient-steps`` env steps (one gradient step per env step: the same number of updates; the
warm-up settings scaled to the budget as in ``figure3.py``). Both are evaluated every ``--eval-freq`` steps and at the
end with the paper's protocol (``common.evaluate_model``: 50 greedy episodes, the same goals for every run of a seed).
Rows go to ``--output`` (default ``benchmarks/results/offline.csv``) as each run finishes, and the last evaluation of
each run is printed as a table (mean +- std over seeds). Rerunning the command skips the runs already in the CSV
(same env, data, episodes, seed and ``--gradient-steps``), so a stopped command loses only the runs in progress; use
another ``--output`` to redo runs with other settings (``--noise``, ``--eval-episodes``).

Smoke test (a minute or two) and the issue's table::

    python -m benchmarks offline --envs GoalFourRooms-v0 --episodes 5 --kinds expert random --gradient-steps 300 \\
        --eval-freq 300 --eval-episodes 5 --seeds 0 --output benchmarks/results/offline_smoke.csv
    python -m benchmarks offline --episodes 200 1000 --gradient-steps 20000 --eval-freq 5000 --seeds 0 1 2 --jobs 2
"""

import argparse
import time
from pathlib import Path
from typing import Any

from benchmarks.common import (
    EVAL_EPISODES,
    RESULTS_DIR,
    describe_machine,
    evaluation_row,
    finished_runs,
    mean_std,
    plan_summary,
    print_table,
    register_envs,
    run_as_completed,
    write_csv,
    zoo_model_kwargs,
)
from sb3_gcsl.common.validation import non_negative_int, positive_int

ENVS = ("GoalFourRooms-v0", "GoalPusher-v0", "FetchReach-v4")
KINDS = ("expert", "noisy-expert", "random")
COLUMNS = (
    "env", "data", "episodes", "seed", "budget", "steps", "success_rate", "final_distance", "wall_seconds",
    "variant", "machine",
)  # fmt: skip
# The model's settings (--variant): zoo_hyperparams/gcsl.yml's entry of the env, with these changes
VARIANTS: dict[str, dict[str, Any]] = {
    "zoo": {},
    "5bins": dict(policy_kwargs=dict(n_bins=5)),
    "9bins": dict(policy_kwargs=dict(n_bins=9)),
    "gaussian": dict(policy_kwargs=dict(action_head="gaussian")),
}
# --variant offline-defaults: GCSL.from_demonstrations with no other argument (the library's offline path and
# defaults, not the zoo entry's settings); offline only
OFFLINE_DEFAULTS = "offline-defaults"
DATA_SEED_OFFSET = 4000


def run(env_id: str, data: str, n_episodes: int, seed: int, args: argparse.Namespace) -> list[dict[str, Any]]:
    """
    One offline run (``data`` a dataset kind) or the online baseline (``data = "online"``, ``n_episodes = 0``).

    :param env_id: env id
    :param data: ``expert``, ``noisy-expert``, ``random`` or ``online``
    :param n_episodes: episodes of the dataset
    :param seed: seed of the model and of the data
    :param args: the command line
    :return: one row per evaluation
    """
    import torch as th
    from stable_baselines3.common.callbacks import BaseCallback

    from sb3_gcsl import GCSL
    from sb3_gcsl.common.datasets import OfflineEnv
    from sb3_gcsl.demonstrations import rollout_episodes
    from sb3_gcsl.envs.scripted import FetchReachScriptedPolicy, FourRoomsScriptedPolicy, PusherScriptedPolicy
    from sb3_gcsl.envs.wrappers import make_goal_env

    th.set_num_threads(1)
    start = time.time()
    rows: list[dict[str, Any]] = []

    def evaluate(model: Any, steps: int) -> None:
        row = dict(env=env_id, data=data, episodes=n_episodes, seed=seed, budget=args.gradient_steps, steps=steps)
        row = evaluation_row(row, model, env_id, seed, args.eval_episodes, start)
        rows.append({**row, "variant": args.variant, "machine": describe_machine()})

    class Checkpoints(BaseCallback):
        """Evaluates every ``eval_freq`` calls: gradient steps offline, env steps online."""

        def _on_step(self) -> bool:
            if self.n_calls % args.eval_freq == 0:
                evaluate(self.model, self.n_calls)
            return True

    register_envs(env_id)
    env = make_goal_env(env_id)
    kwargs = zoo_model_kwargs("gcsl", env_id, args.gradient_steps)
    changes = VARIANTS.get(args.variant, {})
    kwargs = {**kwargs, **changes, "policy_kwargs": {**kwargs.get("policy_kwargs", {}), **changes.get("policy_kwargs", {})}}
    callback = Checkpoints()
    if data == "online":
        model = GCSL("MultiInputPolicy", env, seed=seed, device="cpu", **kwargs)
        model.learn(args.gradient_steps, callback=callback)
    else:
        experts = {
            "GoalFourRooms-v0": FourRoomsScriptedPolicy,
            "GoalPusher-v0": PusherScriptedPolicy,
            "FetchReach-v4": FetchReachScriptedPolicy,
        }
        policy = None if data == "random" else experts[env_id]()
        noise = args.noise if data == "noisy-expert" else 0.0
        episodes = rollout_episodes(env, policy, n_episodes, noise=noise, seed=DATA_SEED_OFFSET + seed)
        offline_env = OfflineEnv(env.observation_space, env.action_space, env.spec.max_episode_steps)
        if args.variant == OFFLINE_DEFAULTS:
            model = GCSL.from_demonstrations("MultiInputPolicy", offline_env, episodes, seed=seed, device="cpu")
        else:
            model = GCSL("MultiInputPolicy", offline_env, seed=seed, device="cpu", **kwargs)
            model.add_demonstrations(episodes)
        model.train_offline(args.gradient_steps, callback=callback, log_interval=0)
    if args.gradient_steps % args.eval_freq:
        evaluate(model, args.gradient_steps)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=list(ENVS), choices=ENVS)
    parser.add_argument("--kinds", nargs="+", default=list(KINDS), choices=KINDS)
    parser.add_argument("--episodes", nargs="+", type=positive_int, default=[200, 1000], help="dataset sizes")
    parser.add_argument("--noise", type=float, default=0.3, help="action noise of noisy-expert")
    parser.add_argument("--gradient-steps", type=positive_int, default=20_000, help="offline gradient steps")
    parser.add_argument("--eval-freq", type=positive_int, default=5_000)
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES)
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0, 1, 2])
    parser.add_argument("--no-online", action="store_true", help="skip the online baseline")
    parser.add_argument("--jobs", type=positive_int, default=1, help="runs at a time (one process and thread each)")
    variants = [*VARIANTS, OFFLINE_DEFAULTS]
    parser.add_argument("--variant", default="zoo", choices=variants, help="the model's settings")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "offline.csv")
    args = parser.parse_args()
    if args.variant == OFFLINE_DEFAULTS and not args.no_online:
        parser.error(f"--variant {OFFLINE_DEFAULTS} builds offline models only: add --no-online")

    planned = [
        (env_id, kind, n_episodes, seed)
        for env_id in args.envs
        for seed in args.seeds
        for kind, n_episodes in [
            *((k, n) for k in args.kinds for n in args.episodes),
            *([] if args.no_online else [("online", 0)]),
        ]
    ]
    finished = finished_runs(args.output, ("env", "data", "episodes", "seed", "budget", "variant"))
    runs = [key for key in planned if (*key, args.gradient_steps, args.variant) not in finished]
    print(
        f"Offline GCSL ({args.variant}) on {describe_machine()}: {args.gradient_steps} steps, seeds {args.seeds}, "
        f"{plan_summary(len(runs), len(planned) - len(runs), args.output)}",
        flush=True,
    )
    for run_rows in run_as_completed(run, [(*key, args) for key in runs], args.jobs):
        write_csv(run_rows, args.output, COLUMNS, append=True)
        last = run_rows[-1]
        print(f"{last['env']} {last['data']} {last['episodes']} seed {last['seed']}: {last['success_rate']:.2f}", flush=True)

    import pandas as pd

    results = pd.read_csv(args.output)
    last_steps = (results["budget"] == args.gradient_steps) & (results["steps"] == args.gradient_steps)
    results = results[last_steps & (results["variant"] == args.variant)]
    table = []
    for env_id, kind, n_episodes in dict.fromkeys(key[:3] for key in planned):
        last = results[(results["env"] == env_id) & (results["data"] == kind) & (results["episodes"] == n_episodes)]
        last = last[last["seed"].isin(args.seeds)]
        if last.empty:
            continue
        table.append(
            {"env": env_id, "data": kind, "episodes": n_episodes or "-", "seeds": len(last), "steps": args.gradient_steps,
             "success rate": mean_std(last["success_rate"]), "final distance": mean_std(last["final_distance"], 3)}
        )  # fmt: skip
    print_table(table, ["env", "data", "episodes", "seeds", "steps", "success rate", "final distance"])
    print(f"Wrote {args.output}")


if __name__ == "__main__":
    main()
