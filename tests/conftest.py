import ctypes.util
import os

# MuJoCo picks its OpenGL backend when first imported: headless EGL for the render tests, where libEGL is installed
# (with it missing, MUJOCO_GL=egl would make ``import mujoco`` fail) and no other backend was asked for
if os.environ.get("PYOPENGL_PLATFORM", "egl").lower() == "egl" and ctypes.util.find_library("EGL") is not None:
    os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium as gym
import pytest
import torch as th

from tests import goal_envs  # noqa: F401  (the test-only goal envs register themselves on import)

# Tests run side by side on small machines: one thread per process is faster than contention
th.set_num_threads(1)


@pytest.fixture(scope="session")
def robotics_envs() -> None:
    """
    Register gymnasium-robotics' envs (Fetch, PointMaze). The package is optional for users, so tests that need it skip
    where it is missing; it is in the tests extra, so they run in CI.
    """
    gymnasium_robotics = pytest.importorskip("gymnasium_robotics")
    gym.register_envs(gymnasium_robotics)
