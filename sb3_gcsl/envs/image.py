"""
Image versions of the paper's tasks (Section 5.2, Figure 4): ``GoalFourRoomsImage-v0``, ``GoalPusherImage-v0``,
``GoalLunarLanderImage-v0`` and ``GoalLunarLanderContinuousImage-v0``.

Observation, achieved goal and desired goal are uint8 RGB renders of ``image_size`` x ``image_size`` pixels (84 as
the paper), channels last (SB3's ``VecTransposeImage`` makes them channels first). The goal space is the state
space (Appendix A.3), so ``achieved_goal`` is the observation image itself; the goal image is rendered with the sim
set to the goal state, as the authors' ``ImageEnv`` does, at every reset. The goal marker of the state envs' renders
is hidden (an achieved image must not show the commanded goal, or relabeled goals would carry it). Lunar Lander adds
the 8-D proprioceptive state as a ``state`` key of the observation, as the authors concatenate image and state; its
600 x 400 frames are area-averaged down to the image size.

Reward, ``info["is_success"]`` and ``info["distance"]`` come from the underlying state and goal, with the state
tasks' thresholds (0.08 for four rooms and Lunar Lander on (x, y), 0.05 for the puck). There is no image
``compute_reward``: GCSL needs none. The envs carry ``achieved_goal_key = "observation"``, which ``GCSL`` passes
to its replay buffer when ``replay_buffer_kwargs`` does not set it, so that each image is stored once.

MuJoCo renders offscreen: set ``MUJOCO_GL=egl`` (or ``osmesa``) without a display (see
:mod:`sb3_gcsl.envs.mujoco_base`).
"""

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_gcsl.envs.four_rooms import GoalFourRoomsEnv
from sb3_gcsl.envs.lunar_lander import GoalLunarLanderEnv
from sb3_gcsl.envs.mujoco_base import MujocoGoalEnv
from sb3_gcsl.envs.pusher import GoalPusherEnv


def resize_image(frame: np.ndarray, height: int, width: int) -> np.ndarray:
    """
    Area-average an image down to ``height`` x ``width`` (each output pixel is the mean of its block of input pixels).

    :param frame: uint8 image, shape (H, W, C) with H >= height and W >= width
    :param height: output height
    :param width: output width
    :return: uint8 image, shape (height, width, C)
    """
    if frame.shape[:2] == (height, width):
        return frame
    if frame.shape[0] < height or frame.shape[1] < width:
        raise ValueError(f"resize_image only shrinks images: {frame.shape[:2]} to {(height, width)}")
    row_starts = (np.arange(height) * frame.shape[0]) // height
    column_starts = (np.arange(width) * frame.shape[1]) // width
    sums = np.add.reduceat(np.add.reduceat(frame.astype(np.uint32), row_starts, axis=0), column_starts, axis=1)
    counts = np.diff(np.append(row_starts, frame.shape[0]))[:, None] * np.diff(np.append(column_starts, frame.shape[1]))
    return ((sums + counts[..., None] // 2) // counts[..., None]).astype(np.uint8)


def _four_rooms(image_size: int) -> gym.Env:
    return GoalFourRoomsEnv(render_mode="rgb_array", width=image_size, height=image_size)


def _pusher(image_size: int) -> gym.Env:
    return GoalPusherEnv(render_mode="rgb_array", width=image_size, height=image_size)


def _lunar_lander(image_size: int) -> gym.Env:
    return GoalLunarLanderEnv(continuous=False, render_mode="rgb_array")


def _lunar_lander_continuous(image_size: int) -> gym.Env:
    return GoalLunarLanderEnv(continuous=True, render_mode="rgb_array")


# The state env of each image task, built for a given image size
TASKS: dict[str, Callable[[int], gym.Env]] = {
    "four_rooms": _four_rooms,
    "pusher": _pusher,
    "lunar_lander": _lunar_lander,
    "lunar_lander_continuous": _lunar_lander_continuous,
}


class GoalImageEnv(gym.Env[dict[str, np.ndarray], Any]):
    """
    A state goal env of this package observed through images: ``observation`` = ``achieved_goal`` = render of the
    current state, ``desired_goal`` = render of the goal state (see the module docstring).

    :param task: one of ``TASKS``: ``"four_rooms"``, ``"pusher"``, ``"lunar_lander"``, ``"lunar_lander_continuous"``
    :param image_size: height and width of the images in pixels (paper: 84)
    :param render_mode: ``None`` or ``"rgb_array"`` (``render()`` returns the current observation image)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}
    # Read by GCSL: the replay buffer takes achieved goals from this observation key (each image stored once)
    achieved_goal_key = "observation"

    def __init__(self, task: str, image_size: int = 84, render_mode: str | None = None) -> None:
        if task not in TASKS:
            raise ValueError(f"task must be one of {list(TASKS)}, got {task!r}")
        if not isinstance(image_size, (int, np.integer)) or image_size < 1:
            raise ValueError(f"image_size must be a positive int, got {image_size!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        self.task, self.image_size, self.render_mode = task, int(image_size), render_mode
        self.state_env: Any = TASKS[task](self.image_size)
        if isinstance(self.state_env, MujocoGoalEnv):
            # Hide the goal marker: images show the state only
            self.state_env.model.site_rgba[self.state_env._goal_site_id, 3] = 0.0
        self.action_space = self.state_env.action_space
        image = spaces.Box(0, 255, (self.image_size, self.image_size, 3), np.uint8)
        obs_spaces: dict[str, spaces.Space] = {"observation": image, "achieved_goal": image, "desired_goal": image}
        self._proprioceptive = isinstance(self.state_env, GoalLunarLanderEnv)
        if self._proprioceptive:
            obs_spaces["state"] = self.state_env.observation_space["observation"]
        self.observation_space = spaces.Dict(obs_spaces)
        self._image = np.zeros(image.shape, np.uint8)
        self._goal_image = np.zeros(image.shape, np.uint8)

    @property
    def distance_threshold(self) -> float:
        """Success radius of the underlying state task."""
        return float(self.state_env.distance_threshold)

    def _render(self, goal: np.ndarray | None = None) -> np.ndarray:
        """The current state's image, or with ``goal`` the goal state's, at ``image_size``."""
        if goal is None:
            frame = self.state_env.lander_env.render() if self._proprioceptive else self.state_env.render()
        else:
            frame = self.state_env.render_state(goal)
        return resize_image(frame, self.image_size, self.image_size)

    def _obs(self, state_obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        self._image = self._render()
        obs = {"observation": self._image, "achieved_goal": self._image.copy(), "desired_goal": self._goal_image.copy()}
        if self._proprioceptive:
            obs["state"] = state_obs["observation"]
        return obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, np.ndarray], dict]:
        super().reset(seed=seed)
        state_obs, info = self.state_env.reset(seed=seed, options=options)
        self._goal_image = self._render(state_obs["desired_goal"])
        return self._obs(state_obs), info

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        state_obs, reward, terminated, truncated, info = self.state_env.step(action)
        return self._obs(state_obs), float(reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """:return: the current observation image (``render_mode="rgb_array"``), else None"""
        return None if self.render_mode is None else self._image.copy()

    def close(self) -> None:
        self.state_env.close()
