"""WGCSL's policy: GCSL's discretized goal-conditioned policy, always with its goal-conditioned value V(s, g)."""

from typing import Any

from gymnasium import spaces
from stable_baselines3.common.type_aliases import Schedule

from sb3_gcsl.gcsl.policies import GCSLPolicy


class WGCSLPolicy(GCSLPolicy):
    """
    ``GCSLPolicy`` with ``value_function=True``: the policy pi(a | s, g [, h]) and a goal-conditioned value V(s, g)
    with its target network, for ``sb3_gcsl.WGCSL``. Acting (``predict``, ``act``) is exactly GCSL's: V only weighs the
    training tuples.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space (see ``GCSLPolicy``)
    :param lr_schedule: learning rate schedule (only its initial value is used to build the optimizer)
    :param args: ``GCSLPolicy``'s other positional arguments (``net_arch``, ...)
    :param value_function: must be True (the value is what WGCSL weighs by)
    :param kwargs: ``GCSLPolicy``'s keyword arguments (``net_arch``, ``n_bins``, ``value_net_arch``, ...)
    """

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        *args: Any,
        value_function: bool = True,
        **kwargs: Any,
    ):
        if not value_function:
            raise ValueError("WGCSLPolicy always has a value function (value_function=True); use GCSLPolicy without one.")
        super().__init__(observation_space, action_space, lr_schedule, *args, value_function=True, **kwargs)


MultiInputPolicy = WGCSLPolicy
