"""Shared base of the MuJoCo goal environments (``GoalFourRooms-v0``, ``GoalPusher-v0``).

Both tasks follow the same goal-env contract (the one SB3's ``HerReplayBuffer`` and GCSL rely on):

- ``Dict`` observation ``{"observation", "achieved_goal", "desired_goal"}`` of float32 boxes; the goal space
  is the state space (paper, Appendix A.3), so ``observation`` and ``achieved_goal`` hold the same state;
- a sparse epsilon-ball reward computed by one vectorised ``compute_reward`` from ``compute_distance``,
  which is also what ``info["distance"]`` and ``info["is_success"]`` are made of, so the three never disagree;
- episodes never terminate: the paper scores the distance at the *last* step of a fixed horizon
  (``TimeLimit`` from the registration truncates at 50 steps).

Rendering (``render_mode="rgb_array"``) uses MuJoCo's offscreen renderer, which needs an OpenGL backend.
On Linux this module defaults ``MUJOCO_GL`` to ``egl`` (headless; Mesa's software rasteriser or a GPU driver)
when the user has not set it, ``mujoco`` is not imported yet and libEGL is installed; mujoco reads the
variable when it is first imported, so to use another backend (``osmesa``, ``glfw``) set ``MUJOCO_GL``
before importing this package. On Debian/Ubuntu, EGL with Mesa's software renderer comes from
``apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0``. Without a working backend everything but
``render()`` still works. Call ``env.close()`` when done rendering: it frees the GL context.
"""

import ctypes.util
import os
import sys
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

if (
    sys.platform.startswith("linux")
    and "MUJOCO_GL" not in os.environ
    and "mujoco" not in sys.modules
    # mujoco's EGL backend requires PYOPENGL_PLATFORM unset or "egl", and libEGL: with either missing,
    # MUJOCO_GL=egl would make ``import mujoco`` itself fail, so the GLFW default is kept then.
    and os.environ.get("PYOPENGL_PLATFORM", "egl").lower() == "egl"
    and ctypes.util.find_library("EGL") is not None
):
    # Offscreen rendering only: EGL works without a display server (the GLFW default needs one).
    os.environ["MUJOCO_GL"] = "egl"

import mujoco  # after MUJOCO_GL is set: mujoco reads it at import


class MujocoGoalEnv(gym.Env[dict[str, np.ndarray], np.ndarray]):
    """
    Base class of a MuJoCo goal-reaching task with a sparse epsilon-ball reward.

    Subclasses define the model, how an action drives it, the start state and the goal distribution
    (``_apply_action``, ``_reset_state``, ``_sample_goal``, ``_get_state``); the state doubles as achieved goal.

    :param model_xml: MJCF model; it must contain a camera named ``"top"`` and a site named ``"goal"``
        (moved to the desired goal so that renders show it)
    :param frame_skip: simulator steps per action
    :param state_low: lower bound of the state (= goal) space
    :param state_high: upper bound of the state (= goal) space
    :param goal_dims: indices of the goal coordinates the distance is measured on
    :param distance_threshold: success radius (epsilon of the epsilon-ball reward)
    :param render_mode: ``None`` or ``"rgb_array"``
    :param width: width in pixels of rendered frames
    :param height: height in pixels of rendered frames
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        model_xml: str,
        frame_skip: int,
        state_low: np.ndarray,
        state_high: np.ndarray,
        goal_dims: slice,
        distance_threshold: float,
        render_mode: str | None = None,
        width: int = 84,
        height: int = 84,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if not distance_threshold > 0:
            raise ValueError(f"distance_threshold must be positive, got {distance_threshold}")
        if width < 1 or height < 1:
            raise ValueError(f"width and height must be positive, got {width}x{height}")
        self.render_mode = render_mode
        self.width = width
        self.height = height
        self.distance_threshold = distance_threshold
        self.goal_dims = goal_dims
        self.frame_skip = frame_skip

        self.model = mujoco.MjModel.from_xml_string(model_xml)
        self.data = mujoco.MjData(self.model)
        # The offscreen framebuffer must be at least as large as the requested frames.
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        self._goal_site_id = self.model.site("goal").id
        self._renderer: mujoco.Renderer | None = None

        state_space = spaces.Box(np.float32(state_low), np.float32(state_high), dtype=np.float32)
        self.observation_space = spaces.Dict(
            {"observation": state_space, "achieved_goal": state_space, "desired_goal": state_space}
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.model.nu,), dtype=np.float32)
        self.goal = np.zeros(state_space.shape, dtype=np.float32)

    @property
    def dt(self) -> float:
        """Simulated seconds per environment step."""
        return self.model.opt.timestep * self.frame_skip

    def _apply_action(self, action: np.ndarray) -> None:
        """Write the (clipped) action into ``self.data.ctrl``."""
        raise NotImplementedError

    def _reset_state(self) -> None:
        """Set ``self.data.qpos`` / ``qvel`` / ``ctrl`` to a start state drawn from ``self.np_random``."""
        raise NotImplementedError

    def _sample_goal(self) -> np.ndarray:
        """Draw a desired goal from ``self.np_random`` (shape of the state, float32)."""
        raise NotImplementedError

    def _get_state(self) -> np.ndarray:
        """Current state (= achieved goal) as a new float32 array."""
        raise NotImplementedError

    def compute_distance(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """
        Euclidean distance on the goal coordinates ``goal_dims``; vectorised over leading dimensions.

        :param achieved_goal: achieved goal(s), shape (..., goal size)
        :param desired_goal: desired goal(s), same shape
        :return: distance(s), shape (...)
        """
        delta = np.asarray(achieved_goal)[..., self.goal_dims] - np.asarray(desired_goal)[..., self.goal_dims]
        return np.linalg.norm(delta, axis=-1)

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any) -> np.ndarray:
        """
        Sparse epsilon-ball reward: 0 within ``distance_threshold`` of the goal, -1 elsewhere.

        Vectorised like ``gymnasium_robotics`` goal envs: works on single goals and on (N, goal size) batches.

        :param achieved_goal: achieved goal(s)
        :param desired_goal: desired goal(s)
        :param info: unused (kept for the goal-env signature)
        :return: reward(s), float32, shape of the leading dimensions
        """
        return self._is_within_threshold(self.compute_distance(achieved_goal, desired_goal)).astype(np.float32) - 1.0

    def _is_within_threshold(self, distance: np.ndarray) -> np.ndarray:
        # The one success test: both the reward and info["is_success"] come from it.
        return distance < self.distance_threshold

    def _get_obs_and_info(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        state = self._get_state()
        obs = {"observation": state, "achieved_goal": state.copy(), "desired_goal": self.goal.copy()}
        distance = self.compute_distance(state, self.goal)
        return obs, {"is_success": bool(self._is_within_threshold(distance)), "distance": float(distance)}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self._reset_state()
        self.goal = self._sample_goal()
        # The goal coordinates are (x, y) positions in both tasks: draw the marker there.
        self.model.site_pos[self._goal_site_id, :2] = self.goal[self.goal_dims]
        mujoco.mj_forward(self.model, self.data)
        return self._get_obs_and_info()

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        self._apply_action(np.clip(action, -1.0, 1.0))
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        obs, info = self._get_obs_and_info()
        reward = float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], info))
        return obs, reward, False, False, info

    def render(self) -> np.ndarray | None:
        """Top-down RGB frame (``height`` x ``width`` x 3, uint8) with the goal marker, or None without a render mode."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to the constructor.")
            return None
        if self._renderer is None:
            self._renderer = mujoco.Renderer(self.model, height=self.height, width=self.width)
        self._renderer.update_scene(self.data, camera="top")
        return self._renderer.render()

    def close(self) -> None:
        # Free the GL context explicitly: leaving it to interpreter shutdown makes EGL raise in __del__.
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
