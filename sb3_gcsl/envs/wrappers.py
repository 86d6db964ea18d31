"""Wrappers that make third-party goal envs report what SB3 and sb3_gcsl's evaluation read from ``info``."""

import sys
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np


class IsSuccessWrapper(gym.Wrapper):
    """
    Copies ``info["success"]`` into ``info["is_success"]`` and adds ``info["distance"]`` when they are missing.

    gymnasium-robotics' PointMaze and AntMaze report ``"success"``, while SB3 logs ``rollout/success_rate``
    (and ``evaluate_policy`` its success rate) only from ``"is_success"``. The distance is the Euclidean norm
    of ``achieved_goal - desired_goal``, the quantity the paper's final-distance metric averages.

    :param env: a goal env with a Dict observation holding ``achieved_goal`` and ``desired_goal``
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        if not isinstance(env.observation_space, gym.spaces.Dict) or not {"achieved_goal", "desired_goal"} <= set(
            env.observation_space.spaces
        ):
            raise ValueError(
                "IsSuccessWrapper needs a Dict observation space with achieved_goal and desired_goal, "
                f"got {env.observation_space}"
            )

    @staticmethod
    def _complete_info(obs: dict[str, np.ndarray], info: dict[str, Any]) -> dict[str, Any]:
        if "is_success" not in info and "success" in info:
            info["is_success"] = info["success"]
        if "distance" not in info:
            info["distance"] = float(np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]))
        return info

    def reset(self, **kwargs: Any) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return obs, self._complete_info(obs, info)

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return obs, reward, terminated, truncated, self._complete_info(obs, info)


class IndicatorReward(gym.Wrapper):
    """
    Replaces the step reward by the epsilon-ball indicator ``r(s, g) = 1[d(s, g) < eps]`` of the paper's TRPO baseline
    (Appendix A.2), read from ``info["is_success"]``: 1.0 on success, 0.0 elsewhere.

    The paper's envs (and gymnasium-robotics' Fetch envs) reward 0 within the success radius and -1 elsewhere and set
    ``is_success`` by the same test, so this is their reward plus one. Only ``step`` changes: ``compute_reward`` (what
    HER buffers call) stays the env's. rl_zoo3 puts its ``Monitor`` inside ``env_wrapper``, so ``monitor.csv`` keeps
    the env's own rewards. For envs that report ``info["success"]`` (PointMaze), put ``IsSuccessWrapper`` inside it.

    :param env: an env whose step info holds ``is_success``
    """

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, _, terminated, truncated, info = self.env.step(action)
        if "is_success" not in info:
            raise ValueError(
                "IndicatorReward reads info['is_success'], which this env's step info lacks (keys: "
                f"{sorted(info)}); for envs that report info['success'], wrap them in IsSuccessWrapper first"
            )
        return obs, float(bool(info["is_success"])), terminated, truncated, info


def reports_success_without_is_success(env: gym.Env) -> bool:
    """
    Whether ``env`` is one of the goal envs known to report ``info["success"]`` but not ``info["is_success"]``
    (gymnasium-robotics' maze envs: PointMaze, AntMaze).

    :param env: a (possibly wrapped) env
    :return: True when ``IsSuccessWrapper`` is needed
    """
    # An env of gymnasium-robotics exists only once its package is imported: do not import it (and print its
    # warnings) for other envs
    if "gymnasium_robotics" not in sys.modules:
        return False
    from gymnasium_robotics.envs.maze.maze_v4 import MazeEnv

    return isinstance(env.unwrapped, MazeEnv)


def make_goal_env(env_id: str, **kwargs: Any) -> gym.Env:
    """
    ``gym.make`` a goal env, adding ``IsSuccessWrapper`` only to envs that need it.

    :param env_id: a registered env id (register third-party envs first, e.g. ``gym.register_envs(gymnasium_robotics)``)
    :param kwargs: passed to ``gym.make``
    :return: the env
    """
    env = gym.make(env_id, **kwargs)
    return IsSuccessWrapper(env) if reports_success_without_is_success(env) else env
