"""
Render cost of the image envs: milliseconds per ``step`` (random actions) of each image env next to its state env,
alternating the two in blocks on the same machine; the difference is the cost of rendering one observation image.
A reset also renders the goal image (once per 50-step episode), which the ``reset`` column shows.

Usage::

    MUJOCO_GL=egl python -m benchmarks image_envs [--steps 500] [--rounds 5]
"""

import argparse
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym

import sb3_gcsl.envs  # noqa: F401
from benchmarks.common import RESULTS_DIR, machine_info, median, print_table, write_csv
from sb3_gcsl.common.validation import positive_int

PAIRS = {
    "GoalFourRoomsImage-v0": "GoalFourRooms-v0",
    "GoalPusherImage-v0": "GoalPusher-v0",
    "GoalLunarLanderImage-v0": "GoalLunarLander-v0",
    "GoalLunarLanderContinuousImage-v0": "GoalLunarLanderContinuous-v0",
}


def time_steps(env: gym.Env, n_steps: int) -> tuple[float, float]:
    """:return: the median seconds per step and per reset over ``n_steps`` random steps (50-step episodes)"""
    step_times, reset_times = [], []
    start = time.perf_counter()
    env.reset(seed=0)
    reset_times.append(time.perf_counter() - start)
    for _ in range(n_steps):
        action = env.action_space.sample()
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        step_times.append(time.perf_counter() - start)
        if terminated or truncated:
            start = time.perf_counter()
            env.reset()
            reset_times.append(time.perf_counter() - start)
    return median(step_times), median(reset_times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--steps", type=positive_int, default=500, help="steps per env and round")
    parser.add_argument("--rounds", type=positive_int, default=5, help="alternating rounds")
    args = parser.parse_args()
    print(machine_info())
    rows = []
    for image_id, state_id in PAIRS.items():
        envs = {image_id: gym.make(image_id), state_id: gym.make(state_id)}
        results: dict[str, list[tuple[float, float]]] = {name: [] for name in envs}
        for _ in range(args.rounds):
            for name, env in envs.items():
                results[name].append(time_steps(env, args.steps))
        step_ms = {name: 1e3 * median([r[0] for r in values]) for name, values in results.items()}
        reset_ms = {name: 1e3 * median([r[1] for r in values]) for name, values in results.items()}
        rows.append(
            {
                "image env": image_id,
                "step ms": step_ms[image_id],
                "state env step ms": step_ms[state_id],
                "render ms per step": step_ms[image_id] - step_ms[state_id],
                "reset ms": reset_ms[image_id],
                "state env reset ms": reset_ms[state_id],
            }
        )
        for env in envs.values():
            env.close()
    print_table(rows, list(rows[0]))
    print(f"wrote {write_csv(rows, RESULTS_DIR / 'image_envs.csv')}")
    print(machine_info())


if __name__ == "__main__":
    main()
