"""
What the time-varying policy's horizon input costs, with the data held fixed.

``throughput.py --learners "GCSL, time-invariant"`` compares the default (time-varying) GCSL with the paper's
time-invariant one end to end, but each learner collects its own rollouts, so the comparison also measures their
different data (other episodes, other MuJoCo contacts). Here both policies (same nets, [400, 300], 3 bins) work on the
same data: the time-invariant model trains on the time-varying model's replay buffer, and both act on the same
observations. Per round, alternating (time-varying first on even rounds, second on odd ones), three windows each:

- ``train``: ``--gradient-steps`` gradient steps (batch 256) on the shared buffer;
- ``act``: ``--act-calls`` calls of ``_sample_action`` (the rollouts' action choice: observations to tensors, the
  remaining horizons for the time-varying policy, a sample of pi) on the same last observation;
- ``env step``: the env stepped with the same actions, for scale (it does not depend on the policy).

The table gives the median time per call of each and the median per-round ratio (time-varying / time-invariant), and
the cost of one env step of training (one action, one env step, one gradient step) from the medians. The CSV goes to
``benchmarks/results/`` (``--output``, default ``horizon_cost_fixed_data.csv``). Process CPU time is measured, not wall
time, but on a loaded machine the matrix products still vary by several percent from window to window.

Usage::

    python -m benchmarks horizon_cost [--env PointMaze_UMaze-v3] [--rounds 30] [--gradient-steps 25] [--act-calls 50]
"""

import argparse
import time

import gymnasium as gym
import numpy as np
import torch as th

import sb3_gcsl.envs  # noqa: F401  (registers the goal envs)
from benchmarks.common import RESULTS_DIR, machine_info, median, print_table, write_csv
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import non_negative_int, positive_int


def make_models(env_id: str, warmup: int, seed: int) -> dict[str, GCSL]:
    """
    :param env_id: the goal env
    :param warmup: env steps the time-varying model collects (and trains on) first
    :param seed: seed of both models
    :return: the time-varying and the time-invariant model, sharing the first one's replay buffer
    """
    models = {
        name: GCSL(
            "MultiInputPolicy",
            env_id,
            learning_starts=warmup // 2,
            random_exploration_steps=warmup // 2,
            policy_kwargs=dict(horizon_conditioned=horizon_conditioned),
            seed=seed,
            device="cpu",
        )
        for name, horizon_conditioned in (("time-varying", True), ("time-invariant", False))
    }
    varying, invariant = models["time-varying"], models["time-invariant"]
    varying.learn(warmup)
    invariant.learn(1)  # sets up its logger and env state
    invariant.replay_buffer = varying.replay_buffer
    invariant._last_obs = varying._last_obs
    invariant.num_timesteps = varying.num_timesteps  # past the random phase: _sample_action uses the policy
    return models


def time_rounds(models: dict[str, GCSL], rounds: int, gradient_steps: int, act_calls: int) -> list[dict]:
    """
    :param models: the two models of ``make_models``
    :param rounds: timed rounds
    :param gradient_steps: gradient steps per ``train`` window
    :param act_calls: ``_sample_action`` calls per ``act`` window (also env steps per ``env step`` window)
    :return: one row per (component, policy): median microseconds per call, and the median per-round ratio
    """
    varying = models["time-varying"]
    env = varying.env
    actions, _ = varying._sample_action(0, None, env.num_envs)

    def train(model: GCSL) -> None:
        model.train(gradient_steps, model.batch_size)

    def act(model: GCSL) -> None:
        for _ in range(act_calls):
            model._sample_action(0, None, env.num_envs)

    def step(model: GCSL) -> None:
        for _ in range(act_calls):
            env.step(actions)

    components = {"train": (train, gradient_steps), "act": (act, act_calls), "env step": (step, act_calls)}
    times: dict[tuple[str, str], list[float]] = {(c, name): [] for c in components for name in models}
    for round_index in range(rounds):
        order = list(models) if round_index % 2 == 0 else list(models)[::-1]
        for component, (function, calls) in components.items():
            for name in order:
                start = time.process_time()
                function(models[name])
                times[component, name].append((time.process_time() - start) / calls * 1e6)
    rows = []
    for component in components:
        ratios = np.asarray(times[component, "time-varying"]) / np.asarray(times[component, "time-invariant"])
        for name in models:
            row = {"component": component, "policy": name, "us_per_call": median(times[component, name])}
            rows.append({**row, "ratio": median(ratios)})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--env", default="PointMaze_UMaze-v3", help="goal env id")
    parser.add_argument("--rounds", type=positive_int, default=30, help="timed rounds")
    parser.add_argument("--gradient-steps", type=positive_int, default=25, help="gradient steps per train window")
    parser.add_argument("--act-calls", type=positive_int, default=50, help="calls per act and env-step window")
    parser.add_argument("--warmup", type=positive_int, default=1500, help="env steps collected first")
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--output", default="horizon_cost_fixed_data.csv", help="CSV file name in benchmarks/results/")
    args = parser.parse_args()

    th.set_num_threads(1)
    if args.env not in gym.registry:
        import gymnasium_robotics  # PointMaze, Fetch

        gym.register_envs(gymnasium_robotics)
    rows = time_rounds(make_models(args.env, args.warmup, args.seed), args.rounds, args.gradient_steps, args.act_calls)
    per_step = {
        name: sum(row["us_per_call"] for row in rows if row["policy"] == name) for name in ("time-varying", "time-invariant")
    }
    rows.append(
        {
            "component": "one env step of training",
            "policy": "time-varying / time-invariant",
            "us_per_call": per_step["time-varying"],
            "ratio": per_step["time-varying"] / per_step["time-invariant"],
        }
    )
    for row in rows:
        row.update(env=args.env, rounds=args.rounds)
    print(machine_info())
    print_table(rows, ["env", "component", "policy", "us_per_call", "ratio"])
    print(f"wrote {write_csv(rows, RESULTS_DIR / args.output)}")


if __name__ == "__main__":
    main()
