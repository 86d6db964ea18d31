"""The goal-env contract shared by the paper's tasks: one distance makes the reward, ``is_success`` and ``distance``."""

from typing import Any

import numpy as np
from gymnasium import spaces


class GoalEnvMixin:
    """
    Sparse epsilon-ball reward and success info of a goal env, all computed from one ``compute_distance``
    (the contract SB3's ``HerReplayBuffer`` and GCSL rely on), so that the three never disagree.

    A ``gymnasium.Env`` subclass mixes it in and calls :meth:`_init_goal_task` in its constructor; the goal size that
    ``compute_distance`` checks is that of ``observation_space["desired_goal"]``.
    """

    metadata: dict[str, Any]
    observation_space: spaces.Dict
    distance_threshold: float
    goal_dims: slice

    def _init_goal_task(self, distance_threshold: float, goal_dims: slice, render_mode: str | None) -> None:
        """
        Check and store the task's settings.

        :param distance_threshold: success radius (epsilon of the epsilon-ball reward), positive
        :param goal_dims: the goal coordinates that the distance is measured on
        :param render_mode: ``None`` or one of ``metadata["render_modes"]``
        """
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or one of {self.metadata['render_modes']}, got {render_mode!r}")
        if not distance_threshold > 0:
            raise ValueError(f"distance_threshold must be positive, got {distance_threshold}")
        self.render_mode = render_mode
        self.distance_threshold = distance_threshold
        self.goal_dims = goal_dims

    def compute_distance(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """
        Euclidean distance on the goal coordinates ``goal_dims``; vectorised over leading dimensions.

        :param achieved_goal: achieved goal(s), shape (..., goal size)
        :param desired_goal: desired goal(s), same shape
        :return: distance(s), shape (...)
        """
        achieved_goal, desired_goal = np.asarray(achieved_goal), np.asarray(desired_goal)
        goal_size = self.observation_space["desired_goal"].shape[-1]
        if achieved_goal.shape[-1] != goal_size or desired_goal.shape[-1] != goal_size:
            raise ValueError(
                f"{type(self).__name__} goals have {goal_size} components, got shapes {achieved_goal.shape} "
                f"and {desired_goal.shape}"
            )
        return np.linalg.norm(achieved_goal[..., self.goal_dims] - desired_goal[..., self.goal_dims], axis=-1)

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

    def _goal_info(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> dict[str, Any]:
        """:return: ``is_success`` (bool) and ``distance`` (float) of one achieved goal"""
        distance = self.compute_distance(achieved_goal, desired_goal)
        return {"is_success": bool(self._is_within_threshold(distance)), "distance": float(distance)}

    def _reward(self, obs: dict[str, np.ndarray]) -> float:
        """:return: the step reward of an observation"""
        return float(self.compute_reward(obs["achieved_goal"], obs["desired_goal"], None))
