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

# Modules that run the benchmark scripts, execute the documentation's snippets or train to a success threshold: all
# their tests are marked slow (as are single slow tests elsewhere), so that `-m "not slow"` is a quick tier
SLOW_MODULES = {
    "test_ablations",
    "test_action_saturation",
    "test_benchmark_reruns",
    "test_docs",
    "test_figure3_ray",
    "test_figure3_resume",
    "test_figure4",
    "test_figure6",
    "test_final_success",
    "test_learning",
    "test_plot_figure3",
    "test_reference_policies",
    "test_success_by_goal",
    "test_time_to_success",
    "test_zoo",
}


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    for item in items:
        if item.path.stem in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def robotics_envs() -> None:
    """
    Register gymnasium-robotics' envs (Fetch, PointMaze). The package is optional for users, so tests that need it skip
    where it is missing; it is in the tests extra, so they run in CI.
    """
    gymnasium_robotics = pytest.importorskip("gymnasium_robotics")
    gym.register_envs(gymnasium_robotics)


@pytest.fixture
def interrupt_training(monkeypatch: pytest.MonkeyPatch):
    """
    ``interrupt_training(step)``: from then on, a run of ``benchmarks.resumable_train`` raises ``KeyboardInterrupt``
    (as a kill would) at its first env step after ``step``; ``interrupt_training(None)`` lets runs go on again.
    """
    from benchmarks import resumable_train

    on_step = resumable_train.EvalCheckpoints._on_step

    def interrupt_after(step: int | None) -> None:
        def interrupted(self: resumable_train.EvalCheckpoints) -> bool:
            if self.num_timesteps > step:
                raise KeyboardInterrupt
            return on_step(self)

        monkeypatch.setattr(resumable_train.EvalCheckpoints, "_on_step", on_step if step is None else interrupted)

    return interrupt_after
