import ctypes.util
import os
import sys
from pathlib import Path

# MuJoCo picks its OpenGL backend when first imported: headless EGL for the render tests, where libEGL is installed
# (with it missing, MUJOCO_GL=egl would make ``import mujoco`` fail) and no other backend was asked for
if os.environ.get("PYOPENGL_PLATFORM", "egl").lower() == "egl" and ctypes.util.find_library("EGL") is not None:
    os.environ.setdefault("MUJOCO_GL", "egl")

import torch as th

# Test-only goal envs (tests/goal_envs.py) register themselves on import
sys.path.insert(0, str(Path(__file__).parent))
import goal_envs  # noqa: F401

# Tests run side by side on small machines: one thread per process is faster than contention
th.set_num_threads(1)
