"""Hierarchical GCSL's policy: a high level that proposes subgoals among landmarks, GCSL's policy to reach them."""

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_gcsl.common.validation import check_int, check_layer_sizes
from sb3_gcsl.gcsl.policies import GCSLPolicy


def farthest_points(points: np.ndarray, n_points: int, rng: np.random.Generator) -> np.ndarray:
    """
    Farthest-point sampling: start from a random point, then repeatedly add the point farthest from those chosen.

    :param points: candidate points, shape (n, dim)
    :param n_points: how many to choose (all of them where there are fewer)
    :param rng: the generator of the first point
    :return: the chosen points, shape (min(n_points, n), dim), in the order chosen
    """
    points = np.asarray(points, dtype=np.float64).reshape(len(points), -1)
    chosen = [int(rng.integers(len(points)))]
    distances = np.linalg.norm(points - points[chosen[0]], axis=1)
    for _ in range(min(n_points, len(points)) - 1):
        chosen.append(int(distances.argmax()))
        distances = np.minimum(distances, np.linalg.norm(points - points[chosen[-1]], axis=1))
    return points[chosen]


class HGCSLPolicy(GCSLPolicy):
    """
    A two-level goal-conditioned policy for ``sb3_gcsl.HGCSL``. The high level pi_h(w | s, g) is a categorical over
    ``n_landmarks`` landmarks, goals spread over those the data reached (``set_landmarks``: farthest-point sampling),
    so that it can put its mass on several distinct subgoals (two routes around a wall) where a Gaussian would average
    them into the wall. The low level is ``GCSLPolicy``'s network, pi(a | s, w [, k]), commanded the chosen landmark
    as its goal (with ``horizon_conditioned``, k = ``subgoal_steps``). Acting re-plans the subgoal at every step.

    The high level has its own features extractor (the policy's class and keyword arguments) over the observation
    dict, the final goal in ``desired_goal``, then its own MLP; its parameters are a second parameter group of the
    policy's ``optimizer``. The landmarks are a buffer of the module: saved with the model.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space (see ``GCSLPolicy``)
    :param lr_schedule: learning rate schedule (only its initial value is used to build the optimizer)
    :param args: ``GCSLPolicy``'s other positional arguments
    :param subgoal_steps: steps from a state to its subgoal (k; HIQL on point mazes: 25)
    :param n_landmarks: number of candidate subgoals
    :param subgoal_net_arch: hidden layer sizes of the high level's MLP; None: the policy's ``net_arch``
    :param kwargs: ``GCSLPolicy``'s keyword arguments (``net_arch``, ``n_bins``, ``action_head``, ...)
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        subgoal_steps: int = 25,
        n_landmarks: int = 512,
        subgoal_net_arch: list[int] | None = None,
        **kwargs: Any,
    ):
        check_int("subgoal_steps", subgoal_steps, low=1)
        check_int("n_landmarks", n_landmarks, low=2)
        check_layer_sizes("subgoal_net_arch", subgoal_net_arch)
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)
        self.subgoal_steps = subgoal_steps
        self.n_landmarks = n_landmarks
        self.subgoal_net_arch = list(self.net_arch if subgoal_net_arch is None else subgoal_net_arch)
        features_extractor = self.make_features_extractor()
        mlp = create_mlp(features_extractor.features_dim, n_landmarks, self.subgoal_net_arch, self.activation_fn)
        self.subgoal_net = nn.ModuleDict({"features_extractor": features_extractor, "mlp": nn.Sequential(*mlp)})
        goal_shape = observation_space["desired_goal"].shape
        self.register_buffer("landmarks", th.zeros((n_landmarks, *goal_shape)))
        self.register_buffer("has_landmarks", th.zeros((), dtype=th.bool))
        self.optimizer.add_param_group({"params": list(self.subgoal_net.parameters())})

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(subgoal_steps=self.subgoal_steps, n_landmarks=self.n_landmarks, subgoal_net_arch=self.subgoal_net_arch)
        return data

    def set_landmarks(self, goals: np.ndarray, rng: np.random.Generator) -> None:
        """
        :param goals: goals the data reached (at least ``n_landmarks``), unnormalized
        :param rng: the generator of farthest-point sampling's first point
        """
        if len(goals) < self.n_landmarks:
            raise ValueError(
                f"HGCSL needs at least n_landmarks={self.n_landmarks} reached goals to place its landmarks, got "
                f"{len(goals)}: train on more data, or use policy_kwargs=dict(n_landmarks=...) with fewer."
            )
        chosen = farthest_points(goals, self.n_landmarks, rng).reshape(self.landmarks.shape)
        self.landmarks.copy_(th.as_tensor(chosen, dtype=self.landmarks.dtype))
        self.has_landmarks.fill_(True)

    def subgoal_logits(self, obs: PyTorchObs) -> th.Tensor:
        """
        :param obs: observation dict; ``desired_goal`` is the final goal g
        :return: the high level's logits over the landmarks, shape (batch, n_landmarks)
        """
        net = self.subgoal_net
        return net["mlp"](self.extract_features(obs, net["features_extractor"]))

    def nearest_landmarks(self, goals: th.Tensor) -> th.Tensor:
        """
        :param goals: goals, shape ``(batch, *goal_shape)``, unnormalized
        :return: the index of each goal's nearest landmark (Euclidean), the high level's class labels
        """
        flat = goals.reshape(len(goals), -1).to(self.landmarks.dtype)
        return th.cdist(flat, self.landmarks.reshape(self.n_landmarks, -1)).argmin(dim=1)

    def towards_subgoals(self, obs: PyTorchObs, deterministic: bool) -> tuple[PyTorchObs, th.Tensor | None]:
        """
        Choose a subgoal per observation and make the low level's input.

        :param obs: observation dict; ``desired_goal`` is the final goal g
        :param deterministic: the most likely landmark instead of a sample of pi_h
        :return: the observation dict with the subgoal in ``desired_goal``, and the low level's horizons
            (``subgoal_steps``; None unless horizon-conditioned)
        """
        logits = self.subgoal_logits(obs)
        indices = logits.argmax(dim=1) if deterministic else th.distributions.Categorical(logits=logits).sample()
        goals = obs["desired_goal"]  # type: ignore[index]
        low_obs = {**obs, "desired_goal": self.landmarks[indices].to(goals.dtype)}  # type: ignore[dict-item]
        horizons = th.full_like(indices, self.subgoal_steps, dtype=th.float32) if self.horizon_conditioned else None
        return low_obs, horizons

    def act(
        self,
        obs: PyTorchObs,
        horizons: th.Tensor | None,
        deterministic: bool,
        exploration_alpha: float = 1.0,
        exploration_epsilon: float = 0.0,
    ) -> th.Tensor:
        """
        ``GCSLPolicy.act`` towards a subgoal chosen now (``towards_subgoals``; ``horizons``, the episode's remaining
        steps, is unused). Arguments and result as in ``GCSLPolicy.act``; ``deterministic`` applies to both levels.
        """
        if not self.has_landmarks:
            raise RuntimeError("HGCSL's subgoals are landmarks of the data it trained on: train before acting.")
        low_obs, low_horizons = self.towards_subgoals(obs, deterministic)
        return super().act(low_obs, low_horizons, deterministic, exploration_alpha, exploration_epsilon)


MultiInputPolicy = HGCSLPolicy
