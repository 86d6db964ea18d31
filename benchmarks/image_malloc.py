"""
What :func:`sb3_gcsl.common.memory.keep_freed_memory` changes for the image policies of ``image_throughput.py``
(GCSL's and TD3-HER's with the same encoder, one thread), in one process: ``--rounds`` timed ``model.train`` calls of
``--gradient-steps`` steps per learner and batch size with glibc's default ``malloc`` settings, then the same after
``keep_freed_memory()`` (it cannot be undone in a process, hence this order; the untimed first call of each phase
takes the first-call costs). The table gives the medians per gradient step of CPU time (user and system; with one
thread, the time on an otherwise idle core) and of wall-clock time, and the default's median CPU time over the other
phase's (``speedup``). Also measured: the state-based policies (GoalPusher-v0, batch 256) the same way, where the
tensors are small. Writes ``benchmarks/results/image_malloc.csv`` (``--output``)::

    python benchmarks/image_malloc.py [--env GoalFourRoomsImage-v0] [--batch-sizes 256 64] [--rounds 5]
"""

import argparse
import os
import resource
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import torch as th
from common import RESULTS_DIR, describe_machine, machine_info, median, print_table, write_csv
from image_throughput import NET_ARCH, make_learners
from stable_baselines3 import TD3
from throughput import git_commit

from sb3_gcsl import GCSL
from sb3_gcsl.baselines import PaperHerReplayBuffer
from sb3_gcsl.common.memory import keep_freed_memory

COLUMNS = (
    "learner", "env", "batch_size", "malloc", "cpu_ms", "user_ms", "system_ms", "wall_ms", "speedup", "rounds",
    "per_round", "commit",
)  # fmt: skip
STATE_ENV = "GoalPusher-v0"


def state_learners(seed: int) -> dict[str, Any]:
    """:return: GCSL and TD3-HER on ``STATE_ENV`` with ``gcsl.yml``'s / ``td3.yml``'s networks, buffers filled"""
    kwargs = dict(learning_starts=10**9, seed=seed, device="cpu")
    learners = {
        "GCSL": GCSL("MultiInputPolicy", STATE_ENV, policy_kwargs=dict(net_arch=NET_ARCH, horizon_conditioned=False), **kwargs),
        "TD3-HER": TD3(
            "MultiInputPolicy", STATE_ENV, replay_buffer_class=PaperHerReplayBuffer, policy_kwargs=dict(net_arch=NET_ARCH), **kwargs
        ),
    }  # fmt: skip
    for model in learners.values():
        model.learn(1000)
    return learners


def time_phase(cases: dict[tuple[str, str, int], Any], rounds: int, steps: int) -> dict[tuple, list[tuple]]:
    """
    :param cases: ``(learner, env, batch size) -> model``
    :param rounds: timed calls per case, the cases alternating
    :param steps: gradient steps per call
    :return: per case, the (user, system, wall) seconds of each call
    """
    for (_, _, batch_size), model in cases.items():  # untimed: first-call costs
        model.train(gradient_steps=steps, batch_size=batch_size)
    times: dict[tuple, list[tuple]] = {case: [] for case in cases}
    for _ in range(rounds):
        for case, model in cases.items():
            before, start = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
            model.train(gradient_steps=steps, batch_size=case[2])
            after = resource.getrusage(resource.RUSAGE_SELF)
            times[case].append(
                (after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime, time.perf_counter() - start)
            )
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRoomsImage-v0", help="image env")
    parser.add_argument("--batch-sizes", nargs="+", type=int, default=[256, 64])
    parser.add_argument("--gradient-steps", type=int, default=4, help="gradient steps per timed call (images)")
    parser.add_argument("--state-gradient-steps", type=int, default=200, help="gradient steps per timed call (state)")
    parser.add_argument("--rounds", type=int, default=5, help="timed calls per learner, batch size and phase")
    parser.add_argument("--buffer-size", type=int, default=2_000, help="replay capacity of each image model")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--output", default=str(RESULTS_DIR / "image_malloc.csv"))
    args = parser.parse_args()
    th.set_num_threads(1)
    print(f"keep_freed_memory on {describe_machine()}", flush=True)

    images = make_learners(args.env, args.buffer_size, 500, args.seed)
    state = state_learners(args.seed)
    image_cases = {(name, args.env, batch): model for batch in args.batch_sizes for name, model in images.items()}
    state_cases = {(name, STATE_ENV, 256): model for name, model in state.items()}
    phases = {}
    for phase in ("default", "keep_freed_memory"):
        if phase == "keep_freed_memory" and not keep_freed_memory():
            raise SystemExit("keep_freed_memory() applies to glibc only: nothing to compare here")
        phases[phase] = {
            **time_phase(image_cases, args.rounds, args.gradient_steps),
            **time_phase(state_cases, args.rounds, args.state_gradient_steps),
        }
        print(f"{phase}: done", flush=True)

    rows = []
    commit = git_commit()
    for case in [*image_cases, *state_cases]:
        steps = args.gradient_steps if case in image_cases else args.state_gradient_steps
        cpu = {phase: median([(user + system) / steps for user, system, _ in times[case]]) for phase, times in phases.items()}
        for phase, times in phases.items():
            rows.append(
                {
                    "learner": case[0],
                    "env": case[1],
                    "batch_size": case[2],
                    "malloc": phase,
                    "cpu_ms": 1000 * cpu[phase],
                    "user_ms": 1000 * median([user / steps for user, _, _ in times[case]]),
                    "system_ms": 1000 * median([system / steps for _, system, _ in times[case]]),
                    "wall_ms": 1000 * median([wall / steps for _, _, wall in times[case]]),
                    "speedup": cpu["default"] / cpu[phase],
                    "rounds": args.rounds,
                    "per_round": steps,
                    "commit": commit,
                }
            )
    write_csv(rows, args.output, COLUMNS)
    print_table(rows, COLUMNS[:-3])
    print(f"Wrote {args.output} ({machine_info()})")


if __name__ == "__main__":
    main()
