"""
Training throughput of the image policies (the paper's Figure 4 setting, ``docs/images.md``), one thread: gradient
steps per second of GCSL's image policy and of SB3's TD3 with the same encoder, at two batch sizes, and env steps per
second of the four image envs.

- **GCSL**: ``GCSL("MultiInputPolicy", env)``, whose features extractor on image observations is
  ``GoalImageExtractor`` (the paper's 3-layer conv encoder, shared by the observation and goal images; the
  achieved goal, which is the observation image, left out: ``skip_keys``) + the
  [400, 300] ReLU MLP over 3 bins per action dimension (``zoo_hyperparams/gcsl.yml``'s policy), Adam 5e-4; its replay
  buffer stores each image once (``achieved_goal_key``).
- **TD3-HER**: SB3's ``TD3`` with ``policy_kwargs=dict(features_extractor_class=GoalImageExtractor, net_arch=[400,
  300])`` and the same ``skip_keys`` (actor and both critics, each with its own encoder, SB3's default for TD3) and
  the paper's relabeling (``sb3_gcsl.baselines.PaperHerReplayBuffer``, which computes its rewards itself: the image
  envs have no ``compute_reward``), lr 1e-3 and gamma 0.98 as ``zoo_hyperparams/td3.yml``. One ``train`` step is a
  critic update and, every second step (``policy_delay=2``), an actor update with the target networks' Polyak update.

Each model's buffer (``--buffer-size`` transitions: a HER buffer stores six images per transition) is filled with
``--fill-episodes`` episodes of uniformly random actions (``learn`` with ``learning_starts`` beyond them), then only
``model.train(gradient_steps=N, batch_size=B)`` calls are timed: one untimed call per learner and batch size first,
then ``--rounds`` rounds in which each learner and batch size in turn (GCSL 256, TD3 256, GCSL 64, TD3 64, GCSL 256,
...) takes ``--gradient-steps`` steps. The table gives the median gradient steps per second of wall-clock time and per
second of the process's CPU time (with one thread, the rate on an otherwise idle core), and the median over rounds of
GCSL's rate over TD3's at the same batch size. Also timed: one greedy ``predict`` (the action of a training step) and
``--env-steps`` random-action steps of each image env (resets included, 50-step episodes), alternating the envs.
Writes ``benchmarks/results/image_throughput.csv`` (``--output``).

Usage (``MUJOCO_GL=egl`` renders MuJoCo offscreen without a display; this script sets it unless it is set)::

    python -m benchmarks image_throughput [--env GoalFourRoomsImage-v0] [--batch-sizes 256 64] [--gradient-steps 4] \\
        [--rounds 6] [--env-steps 200]
"""

import argparse
import os
import time
from collections.abc import Callable
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import TD3

import sb3_gcsl.envs  # noqa: F401  (registers the image envs)
from benchmarks.common import RESULTS_DIR, describe_machine, machine_info, median, print_table, steps_per_second, write_csv
from benchmarks.speed.throughput import git_commit
from sb3_gcsl import GCSL
from sb3_gcsl.baselines import PaperHerReplayBuffer
from sb3_gcsl.common.torch_layers import GoalImageExtractor
from sb3_gcsl.common.validation import non_negative_int, positive_int

IMAGE_ENVS = ("GoalFourRoomsImage-v0", "GoalPusherImage-v0", "GoalLunarLanderImage-v0", "GoalLunarLanderContinuousImage-v0")
NET_ARCH = [400, 300]
HORIZON = 50
COLUMNS = (
    "measure", "learner", "env", "batch_size", "per_s", "min", "max", "per_cpu_s", "gcsl_ratio", "rounds", "per_round",
    "commit", "torch_threads",
)  # fmt: skip


def make_learners(env_id: str, buffer_size: int, fill_steps: int, seed: int) -> dict[str, Any]:
    """
    :param env_id: image env id with ``Box`` actions (TD3 needs them)
    :param buffer_size: replay capacity of each model, in transitions
    :param fill_steps: env steps of uniformly random actions collected into each buffer (whole episodes)
    :param seed: seed of both models
    :return: ``{"GCSL": model, "TD3-HER": model}``, their buffers filled, no gradient step taken
    """
    gcsl = GCSL(
        "MultiInputPolicy",
        env_id,
        buffer_size=buffer_size,
        learning_starts=fill_steps + 1,
        policy_kwargs=dict(net_arch=NET_ARCH, n_bins=3, horizon_conditioned=False),
        seed=seed,
        device="cpu",
    )
    td3 = TD3(
        "MultiInputPolicy",
        env_id,
        learning_rate=1e-3,
        buffer_size=buffer_size,
        learning_starts=fill_steps + 1,
        gamma=0.98,
        replay_buffer_class=PaperHerReplayBuffer,
        # Like GCSL's policy, the networks leave out achieved_goal, which is the observation image itself
        policy_kwargs=dict(
            net_arch=NET_ARCH,
            features_extractor_class=GoalImageExtractor,
            features_extractor_kwargs=dict(skip_keys=("achieved_goal",)),
        ),
        seed=seed,
        device="cpu",
    )
    learners = {"GCSL": gcsl, "TD3-HER": td3}
    for model in learners.values():
        model.learn(fill_steps)  # random actions only: learning_starts lies beyond
    assert isinstance(gcsl.policy.features_extractor, GoalImageExtractor)
    assert isinstance(td3.actor.features_extractor, GoalImageExtractor)
    assert isinstance(td3.critic.features_extractor, GoalImageExtractor)
    assert gcsl.replay_buffer.achieved_goal_key == "observation"
    return learners


def timed(function: Callable[[], Any]) -> tuple[float, float]:
    """:return: the wall-clock and CPU seconds of one call of ``function``"""
    start, start_cpu = time.perf_counter(), time.process_time()
    function()
    return time.perf_counter() - start, time.process_time() - start_cpu


def rate_row(measure: str, learner: str, env_id: str, batch_size: Any, count: int, times: list[tuple[float, float]]) -> dict:
    """:return: a table row of ``count`` operations per timed call, from the (wall, CPU) seconds of each call"""
    rates = [count / wall for wall, _ in times]
    return {
        "measure": measure,
        "learner": learner,
        "env": env_id,
        "batch_size": batch_size,
        "per_s": median(rates),
        "min": min(rates),
        "max": max(rates),
        "per_cpu_s": median([count / cpu for _, cpu in times]),
        "gcsl_ratio": "",
        "rounds": len(times),
        "per_round": count,
    }


def benchmark_training(args: argparse.Namespace) -> list[dict]:
    """
    Alternate timed ``train`` calls of both learners at every batch size.

    :return: one row per learner and batch size (and one per learner for ``predict``)
    """
    learners = make_learners(args.env, args.buffer_size, args.fill_episodes * HORIZON, args.seed)
    cases = [(name, batch_size) for batch_size in args.batch_sizes for name in learners]

    def train(name: str, batch_size: int) -> Callable[[], None]:
        return lambda: learners[name].train(gradient_steps=args.gradient_steps, batch_size=batch_size)

    for case in cases:  # untimed: first-call costs (Adam's state, allocator warm-up)
        train(*case)()
    times: dict[tuple[str, int], list[tuple[float, float]]] = {case: [] for case in cases}
    for round_index in range(args.rounds):
        for case in cases:
            times[case].append(timed(train(*case)))
        print(f"round {round_index + 1}: " + ", ".join(f"{n} {b}: {times[(n, b)][-1][0]:.1f} s" for n, b in cases), flush=True)

    rows = []
    for name, batch_size in cases:
        row = rate_row("gradient steps", name, args.env, batch_size, args.gradient_steps, times[(name, batch_size)])
        gcsl, td3 = times[("GCSL", batch_size)], times[("TD3-HER", batch_size)]
        # per round: GCSL's rate / TD3's rate = TD3's seconds / GCSL's seconds
        row["gcsl_ratio"] = median([t[0] / g[0] for g, t in zip(gcsl, td3, strict=True)]) if name == "TD3-HER" else 1.0
        rows.append(row)

    # The action of one training step: a greedy predict on one observation (what collection runs per env step)
    env = gym.make(args.env)
    obs, _ = env.reset(seed=args.seed)
    env.close()
    act_times: dict[str, list[tuple[float, float]]] = {name: [] for name in learners}
    for _ in range(args.rounds):
        for name, model in learners.items():
            act_times[name].append(timed(lambda model=model: [model.predict(obs, deterministic=True) for _ in range(20)]))
    rows += [rate_row("predict", name, args.env, 1, 20, values) for name, values in act_times.items()]
    for model in learners.values():
        model.env.close()
    return rows


def benchmark_envs(args: argparse.Namespace) -> list[dict]:
    """:return: one row per image env: random-action env steps per second, resets included, alternating the envs"""
    envs = {env_id: gym.make(env_id) for env_id in IMAGE_ENVS}
    times: dict[str, list[tuple[float, float]]] = {env_id: [] for env_id in envs}
    for round_index in range(args.env_rounds):
        for env_id, env in envs.items():
            seed = args.seed + round_index
            times[env_id].append(timed(lambda env=env, seed=seed: steps_per_second(env, args.env_steps, HORIZON, seed)))
    for env in envs.values():
        env.close()
    return [rate_row("env steps", "", env_id, "", args.env_steps, values) for env_id, values in times.items()]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRoomsImage-v0", help="image env of the training benchmark")
    parser.add_argument("--batch-sizes", nargs="+", type=positive_int, default=[256, 64])
    parser.add_argument("--gradient-steps", type=positive_int, default=4, help="gradient steps per timed call")
    parser.add_argument("--rounds", type=positive_int, default=6, help="timed calls per learner and batch size")
    parser.add_argument(
        "--buffer-size", type=positive_int, default=5_000, help="replay capacity of each model, in transitions"
    )
    parser.add_argument("--fill-episodes", type=positive_int, default=10, help="random episodes in each buffer before timing")
    parser.add_argument("--env-steps", type=positive_int, default=200, help="steps per env and round")
    parser.add_argument("--env-rounds", type=positive_int, default=3, help="alternating rounds of the env benchmark")
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--threads", type=positive_int, default=1, help="torch intra-op threads")
    parser.add_argument("--output", default=str(RESULTS_DIR / "image_throughput.csv"))
    args = parser.parse_args()

    th.set_num_threads(args.threads)
    np.random.seed(args.seed)
    info = machine_info()
    print(f"{describe_machine()}, MUJOCO_GL={os.environ['MUJOCO_GL']}, start: {info}", flush=True)
    commit = git_commit()
    rows = [*benchmark_envs(args), *benchmark_training(args)]
    rows = [{**row, "commit": commit, "torch_threads": info["torch_threads"]} for row in rows]
    print(f"end: load average {os.getloadavg()[0]:.2f} (start {info['loadavg_1min']})")
    print_table(rows, ["measure", "learner", "env", "batch_size", "per_s", "min", "max", "per_cpu_s", "gcsl_ratio"])
    print(f"wrote {write_csv(rows, args.output, COLUMNS)}")


if __name__ == "__main__":
    main()
