"""Small, fast goal envs for the tests (no physics engine), and GCSL settings sized for them."""

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces


class PointGoalEnv(gym.Env):
    """
    A point in [-1, 1]^2 that moves by ``step_size * action`` per step towards a uniformly random goal.
    Registered below with a TimeLimit of ``HORIZON`` steps.

    :param action_type: "box" (Box(-1, 1, (2,))), "discrete" (Discrete(5): stay or one of 4 directions),
        or "multidiscrete" (MultiDiscrete([3, 3]): -1 / 0 / +1 per axis)
    :param step_size: distance moved per unit action
    :param terminate_on_success: end the episode early when the goal is reached
    :param image: add a 36x36x1 uint8 image key to the observation
    """

    metadata: dict[str, Any] = {"render_modes": []}
    threshold = 0.1
    _directions = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1]], dtype=np.float32)

    def __init__(
        self,
        action_type: str = "box",
        step_size: float = 0.15,
        terminate_on_success: bool = False,
        image: bool = False,
    ):
        goal_box = spaces.Box(-1.0, 1.0, (2,), np.float32)
        obs_spaces = {"observation": goal_box, "achieved_goal": goal_box, "desired_goal": goal_box}
        if image:
            obs_spaces["image"] = spaces.Box(0, 255, (36, 36, 1), np.uint8)
        self.observation_space = spaces.Dict(obs_spaces)
        self.action_space = {
            "box": spaces.Box(-1.0, 1.0, (2,), np.float32),
            "discrete": spaces.Discrete(5),
            "multidiscrete": spaces.MultiDiscrete([3, 3]),
        }[action_type]
        self.action_type, self.step_size = action_type, step_size
        self.terminate_on_success, self.image = terminate_on_success, image

    def _obs(self) -> dict[str, np.ndarray]:
        obs = {"observation": self.pos.copy(), "achieved_goal": self.pos.copy(), "desired_goal": self.goal.copy()}
        if self.image:
            img = np.zeros((36, 36, 1), dtype=np.uint8)
            i, j = ((self.pos + 1) * 17.99).astype(int)
            img[i, j] = 255
            obs["image"] = img
        return obs

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any) -> np.ndarray:
        return -(np.linalg.norm(achieved_goal - desired_goal, axis=-1) >= self.threshold).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.pos = np.zeros(2, dtype=np.float32)
        self.goal = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return self._obs(), {}

    def step(self, action):
        if self.action_type == "box":
            move = np.asarray(action, dtype=np.float32)
        elif self.action_type == "discrete":
            move = self._directions[int(action)]
        else:
            move = np.asarray(action, dtype=np.float32) - 1.0
        self.pos = np.clip(self.pos + self.step_size * move, -1, 1).astype(np.float32)
        distance = float(np.linalg.norm(self.pos - self.goal))
        success = distance < self.threshold
        info = {"is_success": success, "distance": distance}
        terminated = bool(self.terminate_on_success and success)
        return self._obs(), float(self.compute_reward(self.pos, self.goal, info)), terminated, False, info


class PointImageGoalEnv(PointGoalEnv):
    """
    ``PointGoalEnv`` seen through images only, like the paper's image tasks: ``observation`` = ``achieved_goal`` =
    a 32x32x1 uint8 image of the point (a 3x3 white square), ``desired_goal`` the image of the goal position;
    ``is_success`` (within 0.2) and ``distance`` from the positions. ``achieved_goal_key`` tells GCSL to store each image once.
    """

    achieved_goal_key = "observation"
    image_size = 32
    threshold = 0.2  # about three pixels

    def __init__(self, step_size: float = 0.15) -> None:
        super().__init__(step_size=step_size)
        image = spaces.Box(0, 255, (self.image_size, self.image_size, 1), np.uint8)
        self.observation_space = spaces.Dict({"observation": image, "achieved_goal": image, "desired_goal": image})

    def _draw(self, position: np.ndarray) -> np.ndarray:
        img = np.zeros((self.image_size, self.image_size, 1), dtype=np.uint8)
        i, j = np.clip(((position + 1) / 2 * (self.image_size - 3)).astype(int), 0, self.image_size - 3)
        img[i : i + 3, j : j + 3] = 255
        return img

    def _obs(self) -> dict[str, np.ndarray]:
        image = self._draw(self.pos)
        return {"observation": image, "achieved_goal": image.copy(), "desired_goal": self._draw(self.goal)}


HORIZON = 20
gym.register("PointImageGoal-v0", entry_point=PointImageGoalEnv, max_episode_steps=HORIZON)
gym.register("PointGoal-v0", entry_point=PointGoalEnv, max_episode_steps=HORIZON)
# A time limit above sb3_gcsl.common.advantage_weights.LONG_HORIZON: GCSL's defaults turn WGCSL's weights on
LONG_HORIZON_ENV = "PointGoalLong-v0"
gym.register(LONG_HORIZON_ENV, entry_point=PointGoalEnv, max_episode_steps=120)
gym.register("PointGoalDiscrete-v0", entry_point=PointGoalEnv, max_episode_steps=HORIZON, kwargs={"action_type": "discrete"})
gym.register(
    "PointGoalMultiDiscrete-v0", entry_point=PointGoalEnv, max_episode_steps=HORIZON, kwargs={"action_type": "multidiscrete"}
)
gym.register("PointGoalImage-v0", entry_point=PointGoalEnv, max_episode_steps=HORIZON, kwargs={"image": True})
gym.register(
    "PointGoalTerminating-v0", entry_point=PointGoalEnv, max_episode_steps=HORIZON, kwargs={"terminate_on_success": True}
)


def small_gcsl_kwargs(**overrides: Any) -> dict[str, Any]:
    """
    Keyword arguments of a fast GCSL on these envs (20-step episodes): learning and policy actions from step 40,
    batch 32, one hidden layer of 32 units.

    :param overrides: keyword arguments that replace these; ``policy_kwargs`` entries are merged into the default ones
    :return: a fresh dict
    """
    policy_kwargs = {"net_arch": [32], **overrides.pop("policy_kwargs", {})}
    defaults = {"learning_starts": 40, "random_exploration_steps": 40, "batch_size": 32}
    return {**defaults, **overrides, "policy_kwargs": policy_kwargs}
