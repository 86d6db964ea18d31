"""WGCSL's policy: GCSL's discretized goal-conditioned policy, with a goal-conditioned value V(s, g) beside it."""

import copy
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_gcsl.common.validation import check_layer_sizes
from sb3_gcsl.gcsl.policies import GCSLPolicy


class WGCSLPolicy(GCSLPolicy):
    """
    GCSL's policy pi(a | s, g [, h]) (``GCSLPolicy``) and a goal-conditioned value V(s, g) with its target network,
    for ``sb3_gcsl.WGCSL``. V has its own features extractor (the policy's class and keyword arguments) over the
    observation dict, the goal in ``desired_goal``, then its own MLP; it is not horizon-conditioned. Acting
    (``predict``, ``act``) is exactly GCSL's: V only weighs the training tuples.

    The policy's ``optimizer`` holds both: the actor's parameters and V's in a second parameter group (same optimizer
    settings and learning rate schedule). The two share no parameter, so one step on the sum of their losses updates
    each by its own loss. The target network is updated by Polyak averaging only.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space (see ``GCSLPolicy``)
    :param lr_schedule: learning rate schedule (only its initial value is used to build the optimizer)
    :param args: ``GCSLPolicy``'s other positional arguments (``net_arch``, ...)
    :param value_net_arch: hidden layer sizes of V's MLP; None: the policy's ``net_arch`` (authors: [400, 300])
    :param kwargs: ``GCSLPolicy``'s keyword arguments (``net_arch``, ``n_bins``, ``horizon_conditioned``, ...)
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        value_net_arch: list[int] | None = None,
        **kwargs: Any,
    ):
        super().__init__(observation_space, action_space, lr_schedule, *args, **kwargs)
        check_layer_sizes("value_net_arch", value_net_arch)
        self.value_net_arch = list(self.net_arch if value_net_arch is None else value_net_arch)
        features_extractor = self.make_features_extractor()
        mlp = create_mlp(features_extractor.features_dim, 1, self.value_net_arch, self.activation_fn)
        self.value_net = nn.ModuleDict({"features_extractor": features_extractor, "mlp": nn.Sequential(*mlp)})
        self.value_net_target = copy.deepcopy(self.value_net).requires_grad_(False)
        self.optimizer.add_param_group({"params": list(self.value_net.parameters())})

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(value_net_arch=self.value_net_arch)
        return data

    def value(self, obs: PyTorchObs, target: bool = False) -> th.Tensor:
        """
        :param obs: observation dict; ``desired_goal`` is the goal g
        :param target: evaluate the target network instead
        :return: V(s, g), shape (batch,)
        """
        net = self.value_net_target if target else self.value_net
        return net["mlp"](self.extract_features(obs, net["features_extractor"])).squeeze(dim=1)


MultiInputPolicy = WGCSLPolicy
