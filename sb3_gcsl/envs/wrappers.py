"""
Wrappers that make third-party goal envs report what SB3 and sb3_gcsl's evaluation read from ``info``, and one that
gives an unbounded ``Box`` action space the finite bounds GCSL needs (:class:`BoundedActions`).
"""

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


class BoundedActions(gym.ActionWrapper):
    """
    Declares finite bounds on a ``Box`` action space and clips every action to them before the env sees it.

    GCSL discretizes each action dimension into bins between the bounds of the action space, so it refuses a ``Box``
    with an infinite bound. ``gymnasium.wrappers.ClipAction`` does not help there (in gymnasium 1.x it declares the
    space unbounded, ``Box(-inf, inf)``), and ``gymnasium.wrappers.RescaleAction`` refuses infinite bounds; this
    wrapper gives the action space the range the policy may use, e.g. ``BoundedActions(env, low=-1.0, high=1.0)``.
    In an rl_zoo3 file: ``env_wrapper: {sb3_gcsl.envs.wrappers.BoundedActions: {low: -1.0, high: 1.0}}``.

    :param env: an env with a floating-point ``Box`` action space (with some or all bounds infinite)
    :param low: the new lower bound, a number or an array of the action space's shape; finite, and not below a
        finite lower bound of the env's own space
    :param high: the new upper bound, likewise; finite, at least ``low``, and not above a finite upper bound of the
        env's own space
    """

    def __init__(self, env: gym.Env, low: float | np.ndarray, high: float | np.ndarray) -> None:
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or not np.issubdtype(space.dtype, np.floating):
            got = type(space).__name__ if not isinstance(space, gym.spaces.Box) else f"a Box of dtype {space.dtype}"
            raise TypeError(f"BoundedActions needs a Box action space, got {got}: it only bounds floating-point Box actions.")
        try:
            new_low = np.broadcast_to(np.asarray(low, dtype=space.dtype), space.shape).copy()
            new_high = np.broadcast_to(np.asarray(high, dtype=space.dtype), space.shape).copy()
        except ValueError as error:
            raise ValueError(
                f"BoundedActions: low and high must be numbers or arrays of the action space's shape {space.shape}, "
                f"got low={low!r}, high={high!r}."
            ) from error
        if not (np.all(np.isfinite(new_low)) and np.all(np.isfinite(new_high))):
            raise ValueError(f"BoundedActions: low and high must be finite, got low={low!r}, high={high!r}.")
        if np.any(new_low > new_high):
            raise ValueError(f"BoundedActions: low must be <= high in every dimension, got low={low!r}, high={high!r}.")
        if np.any(new_low < space.low) or np.any(new_high > space.high):
            raise ValueError(
                f"BoundedActions: the bounds low={low!r}, high={high!r} reach outside the env's own bounds "
                f"(low={space.low}, high={space.high}); keep them within those, so that every action stays valid."
            )
        self.action_space = gym.spaces.Box(new_low, new_high, space.shape, space.dtype)

    def action(self, action: np.ndarray) -> np.ndarray:
        """
        :param action: an action of the declared space (the policy's)
        :return: the action clipped to the declared bounds, in the action space's dtype
        """
        return np.clip(np.asarray(action), self.action_space.low, self.action_space.high).astype(self.action_space.dtype)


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
