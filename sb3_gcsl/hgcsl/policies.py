"""Hierarchical GCSL's policy: a high level that proposes subgoals, GCSL's policy to reach them."""

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_gcsl.common.validation import check_int, check_layer_sizes
from sb3_gcsl.gcsl.policies import GCSLPolicy
from sb3_gcsl.hgcsl.subgoal_heads import SUBGOAL_HEADS, GridHead, LandmarkHead, MixtureHead


class HGCSLPolicy(GCSLPolicy):
    """
    A two-level goal-conditioned policy for ``sb3_gcsl.HGCSL``. The high level pi_h(w | s, g) is a distribution over
    subgoals (``sb3_gcsl.hgcsl.subgoal_heads``) that can put its mass on several distinct subgoals: a mixture of
    ``n_components`` Gaussians around the current achieved goal (``"mixture"``, the default), a categorical over a
    grid of ``subgoal_bins`` offsets per goal dimension from the achieved goal (``"grid"``), or a categorical over
    ``n_landmarks`` landmarks, goals spread over those the data reached (``"landmarks"``). The low level is ``GCSLPolicy``'s
    network, pi(a | s, w), commanded the chosen subgoal as its goal; it is time-invariant (its subgoal is always
    ``subgoal_steps`` ahead, or the episode's end). Acting re-plans the subgoal at every step.

    The high level has its own features extractor (the policy's class and keyword arguments) over the observation
    dict, the final goal in ``desired_goal``, with the remaining horizon h when ``horizon_conditioned`` (GCSL's
    time-varying input: pi_h(w | s, g, h), h <= ``max_horizon``, counted as ``GCSLPolicy`` counts it), then its own
    MLP; its parameters are a second parameter group of the policy's ``optimizer``. Landmarks and the grid are
    buffers of the module: saved with the model.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space (see ``GCSLPolicy``)
    :param lr_schedule: learning rate schedule (only its initial value is used to build the optimizer)
    :param args: ``GCSLPolicy``'s other positional arguments
    :param subgoal_steps: steps from a state to its subgoal (k; HIQL on point mazes: 25)
    :param subgoal_head: the high level's distribution, ``"mixture"``, ``"grid"`` or ``"landmarks"``
    :param n_landmarks: number of landmarks (``"landmarks"``)
    :param subgoal_bins: grid values per goal dimension (``"grid"``; an odd number has the achieved goal as a point)
    :param n_components: number of Gaussians (``"mixture"``)
    :param subgoal_net_arch: hidden layer sizes of the high level's MLP; None: the policy's ``net_arch``
    :param kwargs: ``GCSLPolicy``'s keyword arguments (``net_arch``, ``n_bins``, ``action_head``,
        ``horizon_conditioned``, ...)
    """

    horizon_into_logits = False  # the high level takes the horizon

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        subgoal_steps: int = 25,
        subgoal_head: str = "mixture",
        n_landmarks: int = 512,
        subgoal_bins: int = 9,
        n_components: int = 8,
        subgoal_net_arch: list[int] | None = None,
        **kwargs: Any,
    ):
        check_int("subgoal_steps", subgoal_steps, low=1)
        check_int("n_landmarks", n_landmarks, low=2)
        check_int("subgoal_bins", subgoal_bins, low=3)
        check_int("n_components", n_components, low=1)
        check_layer_sizes("subgoal_net_arch", subgoal_net_arch)
        if subgoal_head not in SUBGOAL_HEADS:
            raise ValueError(f"subgoal_head must be one of {tuple(SUBGOAL_HEADS)}, got {subgoal_head!r}.")
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)
        self.subgoal_steps = subgoal_steps
        self.subgoal_head_name = subgoal_head
        self.n_landmarks = n_landmarks
        self.subgoal_bins = subgoal_bins
        self.n_components = n_components
        self.subgoal_net_arch = list(self.net_arch if subgoal_net_arch is None else subgoal_net_arch)
        self.goal_shape = observation_space["desired_goal"].shape
        goal_dim = int(np.prod(self.goal_shape))
        size = {"landmarks": n_landmarks, "grid": subgoal_bins, "mixture": n_components}[subgoal_head]
        self.subgoal_head: LandmarkHead | GridHead | MixtureHead = SUBGOAL_HEADS[subgoal_head](goal_dim, size)
        features_extractor = self.make_features_extractor()
        n_outputs = self.subgoal_head.n_outputs
        input_dim = features_extractor.features_dim + self.horizon_dim
        mlp = create_mlp(input_dim, n_outputs, self.subgoal_net_arch, self.activation_fn)
        self.subgoal_net = nn.ModuleDict({"features_extractor": features_extractor, "mlp": nn.Sequential(*mlp)})
        self.optimizer.add_param_group({"params": list(self.subgoal_net.parameters())})

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            subgoal_steps=self.subgoal_steps,
            subgoal_head=self.subgoal_head_name,
            n_landmarks=self.n_landmarks,
            subgoal_bins=self.subgoal_bins,
            n_components=self.n_components,
            subgoal_net_arch=self.subgoal_net_arch,
        )
        return data

    @property
    def ready(self) -> bool:
        """:return: whether the high level can choose subgoals (its landmarks or grid, if it has any, are placed)"""
        return self.subgoal_head.placed

    def subgoal_logits(self, obs: PyTorchObs, horizons: th.Tensor | None = None) -> th.Tensor:
        """
        :param obs: observation dict; ``desired_goal`` is the final goal g
        :param horizons: the remaining horizons h (used only when ``horizon_conditioned``)
        :return: the high level's outputs (``subgoal_head.n_outputs`` per observation)
        """
        net = self.subgoal_net
        return net["mlp"](self.with_horizons(self.extract_features(obs, net["features_extractor"]), horizons))

    def towards_subgoals(self, obs: PyTorchObs, horizons: th.Tensor | None, deterministic: bool) -> PyTorchObs:
        """
        Choose a subgoal per observation and make the low level's input.

        :param obs: observation dict; ``desired_goal`` is the final goal g
        :param horizons: the remaining horizons h (used only when ``horizon_conditioned``)
        :param deterministic: the high level's greedy subgoal instead of a sample of pi_h
        :return: the observation dict with the subgoal in ``desired_goal``
        """
        achieved = obs["achieved_goal"].flatten(start_dim=1).float()  # type: ignore[index]
        subgoals = self.subgoal_head.choose(self.subgoal_logits(obs, horizons), achieved, deterministic)
        dtype = obs["desired_goal"].dtype  # type: ignore[index]
        return {**obs, "desired_goal": subgoals.reshape(-1, *self.goal_shape).to(dtype)}  # type: ignore[dict-item]

    def act(
        self,
        obs: PyTorchObs,
        horizons: th.Tensor | None,
        deterministic: bool,
        exploration_alpha: float = 1.0,
        exploration_epsilon: float = 0.0,
    ) -> th.Tensor:
        """
        ``GCSLPolicy.act`` towards a subgoal chosen now (``towards_subgoals``, with the episode's remaining
        ``horizons``). Arguments and result as in ``GCSLPolicy.act``; ``deterministic`` applies to both levels.
        """
        if not self.ready:
            raise RuntimeError("HGCSL's subgoals are landmarks of the data it trained on: train before acting.")
        low_obs = self.towards_subgoals(obs, horizons, deterministic)
        return super().act(low_obs, None, deterministic, exploration_alpha, exploration_epsilon)


MultiInputPolicy = HGCSLPolicy
