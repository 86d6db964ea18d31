"""OGBench's env ids, dataset names and time limits, and the lazy import of the optional ``ogbench`` package."""

import contextlib
from collections.abc import Iterator
from typing import Any

import numpy as np

INSTALL_HINT = 'pip install "sb3-gcsl[ogbench]"'
REGISTERED_PREFIX = "OGBench-"
# The dataset kinds of OGBench's dataset names, e.g. pointmaze-medium-navigate-v0 for the env pointmaze-medium-v0
DATASET_KINDS = ("navigate", "stitch", "explore", "play", "noisy")

# OGBench 1.2's state-based goal-conditioned envs and their registered time limits (max_episode_steps)
OGBENCH_ENV_STEPS: dict[str, int] = {
    "pointmaze-medium-v0": 1000,
    "pointmaze-large-v0": 1000,
    "pointmaze-giant-v0": 1000,
    "pointmaze-teleport-v0": 1000,
    "antmaze-medium-v0": 1000,
    "antmaze-large-v0": 1000,
    "antmaze-giant-v0": 1000,
    "antmaze-teleport-v0": 1000,
    "humanoidmaze-medium-v0": 2000,
    "humanoidmaze-large-v0": 2000,
    "humanoidmaze-giant-v0": 4000,
    "humanoidmaze-teleport-v0": 2000,
    "antsoccer-arena-v0": 1000,
    "antsoccer-medium-v0": 1000,
    "cube-single-v0": 200,
    "cube-double-v0": 500,
    "cube-triple-v0": 1000,
    "cube-quadruple-v0": 1000,
    "cube-octuple-v0": 1500,
    "scene-v0": 750,
    "puzzle-3x3-v0": 500,
    "puzzle-4x4-v0": 500,
    "puzzle-4x5-v0": 1000,
    "puzzle-4x6-v0": 1000,
}


def import_ogbench() -> Any:
    """
    :return: the ``ogbench`` module (importing it registers OGBench's gym ids)
    """
    try:
        import ogbench
    except ImportError as error:
        raise ImportError(f"OGBench envs and datasets need the ogbench package: {INSTALL_HINT}") from error
    return ogbench


@contextlib.contextmanager
def seeded_global_numpy(seed: int | None) -> Iterator[None]:
    """
    Seed NumPy's global RNG for the block, then give the caller's state back. OGBench draws evaluation tasks, start and
    goal noise and its oracles' noise from ``np.random``, not from the env's seeded RNG.

    :param seed: the seed; None leaves the global RNG alone
    """
    if seed is None:
        yield
        return
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


# ----------------------------------------------------------------------------------------------------------------------
# Goal envs


def ogbench_env_id(name: str) -> str:
    """
    The OGBench env id of an env id, an ``OGBench-`` id or a dataset name (``pointmaze-medium-navigate-v0`` ->
    ``pointmaze-medium-v0``, as ``ogbench.make_env_and_datasets`` strips the dataset kind).

    :param name: an OGBench env id, dataset name, or an id registered here (``OGBench-<env id>``)
    :return: the env id, checked against ``OGBENCH_ENV_STEPS``
    """
    if not isinstance(name, str):
        raise TypeError(f"An OGBench env or dataset name must be a str, got {name!r}.")
    env_id = name.removeprefix(REGISTERED_PREFIX)
    parts = env_id.split("-")
    if "singletask" in parts or "oraclerep" in parts:
        raise ValueError(
            f"{name!r} is one of OGBench's single-task or oracle-representation variants; sb3_gcsl supports its "
            "goal-conditioned tasks only: use e.g. 'pointmaze-medium-v0' or 'pointmaze-medium-navigate-v0'."
        )
    if len(parts) >= 3 and parts[-2] in DATASET_KINDS:
        env_id = "-".join(parts[:-2] + parts[-1:])
    if env_id not in OGBENCH_ENV_STEPS:
        reason = (
            "pixel observations are not supported (state-based envs only)"
            if env_id.startswith("visual-") or env_id.startswith("powderworld")
            else "not a known state-based OGBench goal-conditioned env"
        )
        raise ValueError(f"{name!r}: {reason}. Known env ids: {', '.join(OGBENCH_ENV_STEPS)}.")
    return env_id
