"""
Memory per stored transition and minibatch sampling time of ``GCSLReplayBuffer`` and SB3's ``HerReplayBuffer``.

Bytes per transition: the ``nbytes`` of every array a buffer allocates (for object arrays, also the objects they
hold: ``HerReplayBuffer`` keeps one info dict per slot) divided by its capacity, next to the raw size of one
observation dict plus its action. The spaces are built directly: those of ``FetchPush-v4``, ``GoalFourRooms-v0``
and ``GoalPusher-v0``, an image case (an 84x84x3 uint8 ``image`` key beside a 4-D state and goals), and image goals
as in the image envs (``observation``, ``achieved_goal`` and ``desired_goal`` all 84x84x3 uint8 images, in the CHW
layout SB3's ``VecTransposeImage`` gives), where ``GCSLReplayBuffer`` runs with ``achieved_goal_key="observation"``;
that case is filled with 50-step episodes first, since it stores one more image per finished episode. Its raw size
is one image plus the action, the data of a transition when the image is stored once.
``tracemalloc`` over building and filling one buffer of each kind cross-checks the estimate.

Sampling: both buffers are filled through their ``add`` with episodes of 50 steps (``FetchPush-v4`` spaces), then
sample batches of 256, alternating; the table gives the median time per batch. ``HerReplayBuffer`` computes the
rewards of relabeled goals with the env's vectorised ``compute_reward``, so it gets a stub env that has one.

Usage::

    python -m benchmarks memory [--sizes 10000 1000000] [--repeats 200] [--check-size 100000]
"""

import argparse
import sys
import time
import tracemalloc
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.buffers import BaseBuffer
from stable_baselines3.common.vec_env import DummyVecEnv

from benchmarks.common import RESULTS_DIR, machine_info, median, print_table, write_csv
from sb3_gcsl.buffers import GCSLReplayBuffer
from sb3_gcsl.common.validation import positive_int

EPISODE_LENGTH = 50
BATCH_SIZE = 256


def goal_spaces(state_dim: int, goal_dim: int, action_dim: int, dtype: type = np.float32) -> tuple[spaces.Dict, spaces.Box]:
    """:return: a goal-conditioned observation space and a [-1, 1] action space of the given sizes"""
    observation_space = spaces.Dict(
        {
            "observation": spaces.Box(-np.inf, np.inf, (state_dim,), dtype),
            "achieved_goal": spaces.Box(-np.inf, np.inf, (goal_dim,), dtype),
            "desired_goal": spaces.Box(-np.inf, np.inf, (goal_dim,), dtype),
        }
    )
    return observation_space, spaces.Box(-1.0, 1.0, (action_dim,), np.float32)


def image_spaces() -> tuple[spaces.Dict, spaces.Box]:
    """:return: the ``GoalPusher-v0`` spaces with an 84x84x3 uint8 camera image added to the observation"""
    observation_space, action_space = goal_spaces(4, 4, 2)
    observation_space.spaces["image"] = spaces.Box(0, 255, (84, 84, 3), np.uint8)
    return observation_space, action_space


def image_goal_spaces() -> tuple[spaces.Dict, spaces.Box]:
    """:return: the spaces of ``GoalPusherImage-v0`` after ``VecTransposeImage``: three 3x84x84 uint8 images"""
    image = spaces.Box(0, 255, (3, 84, 84), np.uint8)
    return spaces.Dict({"observation": image, "achieved_goal": image, "desired_goal": image}), spaces.Box(-1, 1, (2,))


CASES: dict[str, tuple[spaces.Dict, spaces.Box]] = {
    # FetchPush-v4: 25-D float64 observation, 3-D goals, 4-D actions
    "FetchPush-v4": goal_spaces(25, 3, 4, np.float64),
    "GoalFourRooms-v0": goal_spaces(2, 2, 2),
    "GoalPusher-v0": goal_spaces(4, 4, 2),
    "image 84x84x3 + state": image_spaces(),
    "image goals 3x84x84": image_goal_spaces(),
}
# GCSLReplayBuffer keyword arguments per case, and the cases whose buffers are filled before they are measured
GCSL_KWARGS: dict[str, dict[str, Any]] = {"image goals 3x84x84": {"achieved_goal_key": "observation"}}
FILLED_CASES = {"image goals 3x84x84": 2_000}


class StubGoalEnv(gym.Env):
    """
    Spaces and a vectorised sparse ``compute_reward`` (0 within 0.05 of the goal, else -1), all that
    ``HerReplayBuffer`` asks of its env; it is never stepped.

    :param observation_space: goal-conditioned observation space
    :param action_space: action space
    """

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Box):
        self.observation_space = observation_space
        self.action_space = action_space

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, _info: Any) -> np.ndarray:
        return -(np.linalg.norm(achieved_goal - desired_goal, axis=-1) > 0.05).astype(np.float32)


def make_buffer(
    kind: str, buffer_size: int, observation_space: spaces.Dict, action_space: spaces.Box, **gcsl_kwargs: Any
) -> BaseBuffer:
    """
    :param kind: ``"GCSL"`` or ``"HER"``
    :param gcsl_kwargs: keyword arguments of ``GCSLReplayBuffer`` (e.g. ``achieved_goal_key``)
    :return: an empty buffer on the CPU with one env
    """
    if kind == "GCSL":
        return GCSLReplayBuffer(buffer_size, observation_space, action_space, device="cpu", **gcsl_kwargs)
    env = DummyVecEnv([lambda: StubGoalEnv(observation_space, action_space)])
    return HerReplayBuffer(buffer_size, observation_space, action_space, env, device="cpu")


def buffer_bytes(buffer: BaseBuffer) -> int:
    """
    :return: the bytes of all arrays the buffer holds, with the objects of object arrays (``sys.getsizeof``)
    """
    total = 0
    for value in vars(buffer).values():
        arrays = value.values() if isinstance(value, dict) else [value]
        for array in arrays:
            if isinstance(array, np.ndarray):
                total += array.nbytes
                if array.dtype == object:
                    total += sum(sys.getsizeof(item) for item in array.flat)
    return total


def raw_bytes(observation_space: spaces.Dict, action_space: spaces.Box, keys: list[str] | None = None) -> int:
    """:return: the bytes of one observation dict (or of its entries ``keys``) and one action"""
    chosen = [space for key, space in observation_space.items() if keys is None or key in keys]
    return sum(int(np.prod(space.shape)) * space.dtype.itemsize for space in [*chosen, action_space])


def fill(buffer: BaseBuffer, n_transitions: int, seed: int = 0) -> None:
    """
    Add ``n_transitions`` steps (whole episodes of ``EPISODE_LENGTH``) of random observations through ``add``;
    one random episode is generated and stored repeatedly, which does not change the cost of sampling.
    """
    rng = np.random.default_rng(seed)
    observation_space: spaces.Dict = buffer.observation_space  # type: ignore[assignment]
    episode = {
        key: rng.uniform(0, 255 if space.dtype == np.uint8 else 1, (EPISODE_LENGTH + 1, 1, *space.shape)).astype(space.dtype)
        for key, space in observation_space.items()
    }
    actions = rng.uniform(-1, 1, (EPISODE_LENGTH, 1, *buffer.action_space.shape)).astype(np.float32)
    rewards = np.zeros(1, dtype=np.float32)
    for step in range(n_transitions):
        t = step % EPISODE_LENGTH
        done = np.array([t == EPISODE_LENGTH - 1])
        obs = {key: values[t] for key, values in episode.items()}
        next_obs = {key: values[t + 1] for key, values in episode.items()}
        buffer.add(obs, next_obs, actions[t], rewards, done, [{"TimeLimit.truncated": bool(done[0])}])


def memory_rows(check_size: int) -> list[dict]:
    """Bytes per transition of each case and buffer, and the ``tracemalloc`` cross-check on ``GoalPusher-v0``."""
    rows = []
    capacity = 10_000
    for case, (observation_space, action_space) in CASES.items():
        one_copy = "achieved_goal_key" in GCSL_KWARGS.get(case, {})
        raw = raw_bytes(observation_space, action_space, ["observation"] if one_copy else None)
        size = FILLED_CASES.get(case, capacity)
        for kind in ("GCSL", "HER"):
            kwargs = GCSL_KWARGS.get(case, {}) if kind == "GCSL" else {}
            buffer = make_buffer(kind, size, observation_space, action_space, **kwargs)
            if case in FILLED_CASES and kind == "GCSL":
                fill(buffer, size)
            per_transition = buffer_bytes(buffer) / size
            del buffer
            rows.append(
                {
                    "case": case,
                    "buffer": kind,
                    "method": f"nbytes, {size} filled" if case in FILLED_CASES and kind == "GCSL" else "nbytes",
                    "bytes_per_transition": per_transition,
                    "raw_bytes": raw,
                    "ratio_to_raw": per_transition / raw,
                }
            )
    observation_space, action_space = CASES["GoalPusher-v0"]
    for kind in ("GCSL", "HER"):
        tracemalloc.start()
        buffer = make_buffer(kind, check_size, observation_space, action_space)
        fill(buffer, check_size)
        traced = tracemalloc.get_traced_memory()[0]
        tracemalloc.stop()
        del buffer
        raw = raw_bytes(observation_space, action_space)
        rows.append(
            {
                "case": "GoalPusher-v0",
                "buffer": kind,
                "method": f"tracemalloc, {check_size} filled",
                "bytes_per_transition": traced / check_size,
                "raw_bytes": raw,
                "ratio_to_raw": traced / check_size / raw,
            }
        )
    for row in rows:
        gcsl = next(
            r
            for r in rows
            if r["case"] == row["case"] and r["method"].split(",")[0] == row["method"].split(",")[0] and r["buffer"] == "GCSL"
        )
        row["her_to_gcsl"] = row["bytes_per_transition"] / gcsl["bytes_per_transition"]
    return rows


def sampling_rows(sizes: list[int], repeats: int, case: str = "FetchPush-v4") -> list[dict]:
    """Median time to sample a batch from filled buffers of each size, alternating GCSL and HER."""
    observation_space, action_space = CASES[case]
    rows = []
    for size in sizes:
        buffers = {kind: make_buffer(kind, size, observation_space, action_space) for kind in ("GCSL", "HER")}
        for buffer in buffers.values():
            fill(buffer, size)
            buffer.sample(BATCH_SIZE)  # warm-up
        times: dict[str, list[float]] = {kind: [] for kind in buffers}
        for _ in range(repeats):
            for kind, buffer in buffers.items():
                start = time.perf_counter()
                buffer.sample(BATCH_SIZE)
                times[kind].append(time.perf_counter() - start)
        for kind, values in times.items():
            rows.append(
                {
                    "case": case,
                    "buffer": kind,
                    "stored": size,
                    "batch": BATCH_SIZE,
                    "median_ms": 1e3 * median(values),
                    "her_to_gcsl": median(times["HER"]) / median(times["GCSL"]),
                    "repeats": repeats,
                }
            )
        del buffers
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--sizes", type=positive_int, nargs="+", default=[10_000, 1_000_000], help="stored transitions")
    parser.add_argument("--repeats", type=positive_int, default=200, help="timed batches per buffer and size")
    parser.add_argument(
        "--check-size", type=positive_int, default=100_000, help="transitions filled for the tracemalloc check"
    )
    args = parser.parse_args()

    print(machine_info())
    memory = memory_rows(args.check_size)
    print_table(memory, ["case", "buffer", "method", "bytes_per_transition", "raw_bytes", "ratio_to_raw", "her_to_gcsl"])
    print(f"wrote {write_csv(memory, RESULTS_DIR / 'memory.csv')}")
    sampling = sampling_rows(args.sizes, args.repeats)
    print_table(sampling, ["case", "buffer", "stored", "median_ms", "her_to_gcsl"])
    print(f"wrote {write_csv(sampling, RESULTS_DIR / 'sampling.csv')}")
    print(machine_info())


if __name__ == "__main__":
    main()
