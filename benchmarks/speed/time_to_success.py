"""
Wall-clock time to a success rate: GCSL against SB3's TD3 + HerReplayBuffer, trained one after the other in one
process (same machine, one thread each), alternating which learner goes first from seed to seed.

Learners, each with its shipped hyperparameter file entry for the env:

- ``gcsl``: ``zoo_hyperparams/gcsl.yml``, with the time-varying policy (``horizon_conditioned=True``, the library's
  default) where the file keeps the paper's time-invariant policy (the paper's tasks);
- ``td3``: ``zoo_hyperparams/td3_sb3her.yml`` ("TD3 + SB3 HER", what SB3 users run).

Every ``--eval-freq`` env steps the model is evaluated with the paper's protocol (``common.evaluate_model``: 50 greedy
episodes, the same goals for both learners of a seed), with the clocks stopped: ``train_seconds`` is the wall-clock
time spent in ``learn`` outside the evaluations (collection and gradient steps), ``train_cpu_seconds`` the process's
CPU time over the same spans (with one thread, the wall-clock time the run would take on an otherwise idle core: it
does not grow when other jobs share the machine). A run stops at the first evaluation at or above ``--target`` or at
its budget: ``--max-steps`` or, if smaller, the ``n_timesteps`` of the learner's file entry. Rows (one per
evaluation) go to ``--output`` (default ``benchmarks/results/time_to_success.csv``); finished runs are not redone.
The printed table gives, per env, the median over seeds of each learner's steps, seconds and CPU seconds to the
target, and the median over seeds of the per-seed ratios GCSL time / TD3 time (a seed where a learner misses the
target counts its whole budget, marked ``>``).

    python -m benchmarks time_to_success --envs GoalFourRooms-v0 FetchReach-v4 --seeds 3 --eval-freq 1000
"""

import argparse
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import gymnasium_robotics
import numpy as np
import pandas as pd
import torch as th
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from benchmarks.common import (
    RESULTS_DIR,
    describe_machine,
    evaluate_model,
    load_hyperparams,
    median,
    print_table,
    write_csv,
    zoo_model_kwargs,
    zoo_normalize_kwargs,
)
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.envs.wrappers import make_goal_env

gym.register_envs(gymnasium_robotics)

FIELDS = ("env", "learner", "seed", "timesteps", "success_rate", "final_distance", "train_seconds", "train_cpu_seconds")
LEARNERS = ("gcsl", "td3")
FILES = {"gcsl": "gcsl", "td3": "td3_sb3her"}  # each learner's file in zoo_hyperparams/


class TimedEvaluation(BaseCallback):
    """
    Evaluate every ``eval_freq`` env steps with the clock stopped, and stop training once the success rate reaches
    ``target``.

    :param env_id: env id of the evaluation env (``common.make_eval_env``)
    :param seed: training seed (selects the evaluation goals)
    :param eval_freq: env steps between evaluations
    :param target: success rate that ends the run
    :param n_eval_episodes: greedy episodes per evaluation
    :param labels: the rows' identifying columns
    """

    def __init__(
        self, env_id: str, seed: int, eval_freq: int, target: float, n_eval_episodes: int, labels: dict[str, Any]
    ) -> None:
        super().__init__()
        self.env_id, self.seed, self.eval_freq, self.target = env_id, seed, eval_freq, target
        self.n_eval_episodes, self.labels = n_eval_episodes, labels
        self.rows: list[dict[str, Any]] = []
        self.train_seconds = self.train_cpu_seconds = 0.0
        self._resumed = self._resumed_cpu = 0.0

    def _on_training_start(self) -> None:
        self._resumed, self._resumed_cpu = time.perf_counter(), time.process_time()

    def _on_step(self) -> bool:
        if self.num_timesteps % self.eval_freq:
            return True
        self.train_seconds += time.perf_counter() - self._resumed
        self.train_cpu_seconds += time.process_time() - self._resumed_cpu
        result = evaluate_model(self.model, self.env_id, self.seed, self.n_eval_episodes)
        self.rows.append(
            {
                **self.labels,
                "timesteps": self.num_timesteps,
                "success_rate": result["success_rate"],
                "final_distance": round(result["final_distance"], 4),
                "train_seconds": round(self.train_seconds, 1),
                "train_cpu_seconds": round(self.train_cpu_seconds, 1),
            }
        )
        print(*self.labels.values(), self.num_timesteps, f"success {result['success_rate']:.2f}", flush=True)
        self._resumed, self._resumed_cpu = time.perf_counter(), time.process_time()
        return result["success_rate"] < self.target


def train(env_id: str, learner: str, seed: int, args: argparse.Namespace) -> list[dict[str, Any]]:
    """
    Train one learner until it reaches the target success rate or the step budget.

    :param env_id: env id
    :param learner: ``gcsl`` or ``td3``
    :param seed: training and evaluation seed
    :param args: the command line (target, eval_freq, max_steps, eval_episodes)
    :return: one row per evaluation
    """
    env = make_goal_env(env_id)
    budget = min(args.max_steps, int(load_hyperparams(FILES[learner])[env_id]["n_timesteps"]))
    if learner == "gcsl":
        kwargs = zoo_model_kwargs(FILES[learner], env_id)
        kwargs["policy_kwargs"] = {**kwargs.get("policy_kwargs", {}), "horizon_conditioned": True}
        model = GCSL("MultiInputPolicy", env, seed=seed, **kwargs)
    else:
        kwargs = zoo_model_kwargs(FILES[learner], env_id, action_dim=env.action_space.shape[0])
        normalize = zoo_normalize_kwargs(FILES[learner], env_id)
        if normalize is not None:  # as rl_zoo3 does for an entry with normalize
            env = VecNormalize(DummyVecEnv([lambda: make_goal_env(env_id)]), **normalize)
        model = TD3("MultiInputPolicy", env, seed=seed, **kwargs)
    callback = TimedEvaluation(
        env_id, seed, args.eval_freq, args.target, args.eval_episodes, dict(env=env_id, learner=learner, seed=seed)
    )
    model.learn(budget, callback=callback)
    return callback.rows


def time_to_target(runs: pd.DataFrame, target: float) -> dict[str, Any]:
    """
    :param runs: one run's rows, in order
    :param target: success rate
    :return: steps and train seconds at the first evaluation at or above ``target`` (the last evaluation's, with
        ``reached`` False, if none)
    """
    hits = runs[runs["success_rate"] >= target]
    row = hits.iloc[0] if len(hits) else runs.iloc[-1]
    return {
        "steps": int(row["timesteps"]),
        "seconds": float(row["train_seconds"]),
        "cpu_seconds": float(row["train_cpu_seconds"]),
        "reached": bool(len(hits)),
    }


def summarize(results: pd.DataFrame, target: float) -> list[dict[str, Any]]:
    """
    :param results: every run's rows
    :param target: success rate
    :return: one table row per env: each learner's median steps and seconds to ``target`` and the median ratio
    """
    table = []
    for env_id, env_rows in results.groupby("env", sort=False):
        per_seed = {}
        for (learner, seed), runs in env_rows.groupby(["learner", "seed"]):
            per_seed.setdefault(seed, {})[learner] = time_to_target(runs.sort_values("timesteps"), target)
        paired = [times for times in per_seed.values() if set(LEARNERS) <= set(times)]
        row = {"env": env_id, "seeds": len(paired)}
        for learner in LEARNERS:
            hits = [times[learner] for times in paired]
            missed = "" if all(hit["reached"] for hit in hits) else ">"
            for name in ("steps", "seconds", "cpu_seconds"):
                row[f"{learner} {name}"] = f"{missed}{median([hit[name] for hit in hits]):.0f}" if hits else "-"
        for name in ("seconds", "cpu_seconds"):
            ratios = [times["gcsl"][name] / times["td3"][name] for times in paired]
            row[f"gcsl / td3 {name} (median; per seed)"] = (
                f"{median(ratios):.2f} ({', '.join(f'{ratio:.2f}' for ratio in ratios)})" if ratios else "-"
            )
        table.append(row)
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=["GoalFourRooms-v0", "FetchReach-v4"])
    parser.add_argument("--seeds", type=non_negative_int, default=3)
    parser.add_argument("--target", type=float, default=0.8)
    parser.add_argument("--eval-freq", type=positive_int, default=1000)
    parser.add_argument("--eval-episodes", type=positive_int, default=50)
    parser.add_argument("--max-steps", type=positive_int, default=50_000)
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "time_to_success.csv")
    args = parser.parse_args()
    th.set_num_threads(1)

    done = pd.read_csv(args.output) if args.output.is_file() else pd.DataFrame(columns=FIELDS)
    finished = set(zip(done["env"], done["learner"], done["seed"], strict=True))
    for seed in range(args.seeds):
        for env_id in args.envs:
            order = LEARNERS if seed % 2 == 0 else LEARNERS[::-1]
            for learner in order:
                if (env_id, learner, seed) not in finished:
                    write_csv(train(env_id, learner, seed, args), args.output, FIELDS, append=True)

    results = pd.read_csv(args.output)
    results = results[np.isin(results["env"], args.envs) & (results["seed"] < args.seeds)]
    print(f"Time to {args.target:.0%} success ({describe_machine()}, one thread):")
    table = summarize(results, args.target)
    print_table(table, list(table[0]))


if __name__ == "__main__":
    main()
