"""
What :func:`sb3_gcsl.common.memory.keep_freed_memory` changes for training on images: ``model.train`` of the image
policies of ``image_throughput.py`` (GCSL's and TD3-HER's with the same encoder, on ``--env``, at each of
``--batch-sizes``) and, for comparison, of the state-based policies on GoalPusher-v0 (``gcsl.yml``'s and
``td3.yml``'s [400, 300] networks, batch 256), one thread.

Each measurement runs in a fresh process (``--worker``), so that neither setting inherits the other's heap and the
image and state policies do not share one: for ``--repeats`` times, the image workers with glibc's default ``malloc``
settings and with ``keep_freed_memory()`` in turn, then the state workers the same way. A worker fills each model's
buffer with random-action episodes, takes one untimed call of ``model.train`` per case (first-call costs), then
``--rounds`` timed calls of ``--gradient-steps`` (images) or ``--state-gradient-steps`` (state) steps per case, the
cases alternating. The table gives, over all rounds of all repeats, the medians per gradient step of CPU time (user
plus system; with one thread, the time on an otherwise idle core), user, system and wall-clock time, and the
default's median CPU time over the setting's (``speedup``). Writes ``benchmarks/results/image_malloc.csv``
(``--output``)::

    python -m benchmarks image_malloc [--env GoalFourRoomsImage-v0] [--batch-sizes 256 64] [--rounds 5] [--repeats 2]
"""

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")

import torch as th
from stable_baselines3 import TD3

from benchmarks.common import REPO, RESULTS_DIR, describe_machine, machine_info, median, print_table, write_csv
from benchmarks.speed.image_throughput import NET_ARCH, make_learners
from benchmarks.speed.throughput import git_commit
from sb3_gcsl import GCSL
from sb3_gcsl.baselines import PaperHerReplayBuffer
from sb3_gcsl.common.memory import keep_freed_memory
from sb3_gcsl.common.validation import non_negative_int, positive_int

COLUMNS = (
    "learner", "env", "batch_size", "malloc", "cpu_ms", "user_ms", "system_ms", "wall_ms", "speedup", "rounds",
    "per_round", "commit",
)  # fmt: skip
STATE_ENV = "GoalPusher-v0"
SETTINGS = ("default", "keep_freed_memory")


def state_learners(seed: int) -> dict[str, Any]:
    """:return: GCSL and TD3-HER on ``STATE_ENV`` with ``gcsl.yml``'s / ``td3.yml``'s networks, buffers filled"""
    kwargs: dict[str, Any] = dict(learning_starts=10**9, seed=seed, device="cpu")
    gcsl_policy = dict(net_arch=NET_ARCH, horizon_conditioned=False)
    td3_kwargs = dict(replay_buffer_class=PaperHerReplayBuffer, policy_kwargs=dict(net_arch=NET_ARCH))
    learners = {
        "GCSL": GCSL("MultiInputPolicy", STATE_ENV, policy_kwargs=gcsl_policy, **kwargs),
        "TD3-HER": TD3("MultiInputPolicy", STATE_ENV, **td3_kwargs, **kwargs),
    }
    for model in learners.values():
        model.learn(1000)
    return learners


def worker(args: argparse.Namespace) -> None:
    """
    One measurement (``--worker KIND SETTING``): print, as JSON, the (user, system, wall) seconds per gradient step of
    each timed call, per case.
    """
    kind, setting = args.worker
    if setting == "keep_freed_memory" and not keep_freed_memory():
        raise SystemExit("keep_freed_memory() applies to glibc only: nothing to compare here")
    th.set_num_threads(1)
    if kind == "image":
        learners, batch_sizes, steps = (
            make_learners(args.env, args.buffer_size, 500, args.seed),
            args.batch_sizes,
            args.gradient_steps,
        )
    else:
        learners, batch_sizes, steps = state_learners(args.seed), [256], args.state_gradient_steps
    cases = [(name, batch_size) for batch_size in batch_sizes for name in learners]
    for name, batch_size in cases:  # untimed: first-call costs
        learners[name].train(gradient_steps=steps, batch_size=batch_size)
    times: dict[str, list[list[float]]] = {f"{name} {batch_size}": [] for name, batch_size in cases}
    for _ in range(args.rounds):
        for name, batch_size in cases:
            before, start = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter()
            learners[name].train(gradient_steps=steps, batch_size=batch_size)
            after, wall = resource.getrusage(resource.RUSAGE_SELF), time.perf_counter() - start
            user, system = after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime
            times[f"{name} {batch_size}"].append([user / steps, system / steps, wall / steps])
    print(json.dumps(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRoomsImage-v0", help="image env")
    parser.add_argument("--batch-sizes", nargs="+", type=positive_int, default=[256, 64])
    parser.add_argument("--gradient-steps", type=positive_int, default=4, help="gradient steps per timed call (images)")
    parser.add_argument("--state-gradient-steps", type=positive_int, default=200, help="gradient steps per timed call (state)")
    parser.add_argument("--rounds", type=positive_int, default=5, help="timed calls per case and worker")
    parser.add_argument("--repeats", type=positive_int, default=2, help="workers per kind and setting")
    parser.add_argument("--buffer-size", type=positive_int, default=2_000, help="replay capacity of each image model")
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--output", default=str(RESULTS_DIR / "image_malloc.csv"))
    parser.add_argument("--worker", nargs=2, metavar=("KIND", "SETTING"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return worker(args)
    th.set_num_threads(1)  # as the workers (machine_info reports it)
    print(f"keep_freed_memory on {describe_machine()}", flush=True)

    times: dict[tuple[str, str, str], list[list[float]]] = {}
    for kind in ("image", "state"):
        for repeat in range(args.repeats):
            for setting in SETTINGS:
                command = [sys.executable, "-m", "benchmarks.speed.image_malloc", *sys.argv[1:], "--worker", kind, setting]
                result = subprocess.run(command, capture_output=True, text=True, check=True, cwd=REPO)
                for case, values in json.loads(result.stdout.strip().splitlines()[-1]).items():
                    times.setdefault((kind, case, setting), []).extend(values)
                print(f"{kind} {setting} {repeat + 1}/{args.repeats}: done", flush=True)

    rows = []
    commit = git_commit()
    for kind, case, setting in times:
        name, batch_size = case.split()
        values = times[(kind, case, setting)]
        cpu = {other: median([user + system for user, system, _ in times[(kind, case, other)]]) for other in SETTINGS}
        rows.append(
            {
                "learner": name,
                "env": args.env if kind == "image" else STATE_ENV,
                "batch_size": int(batch_size),
                "malloc": setting,
                "cpu_ms": 1000 * cpu[setting],
                "user_ms": 1000 * median([user for user, _, _ in values]),
                "system_ms": 1000 * median([system for _, system, _ in values]),
                "wall_ms": 1000 * median([wall for _, _, wall in values]),
                "speedup": cpu["default"] / cpu[setting],
                "rounds": len(values),
                "per_round": args.gradient_steps if kind == "image" else args.state_gradient_steps,
                "commit": commit,
            }
        )
    write_csv(rows, args.output, COLUMNS)
    print_table(rows, COLUMNS[:-3])
    print(f"Wrote {args.output} ({machine_info()})")


if __name__ == "__main__":
    main()
