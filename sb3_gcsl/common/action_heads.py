"""
The action distributions a GCSL policy's network parametrises, over actions as the replay buffer stores them (``Box``
actions scaled to [-1, 1]): the paper's categorical over discretized actions, and a Gaussian over continuous actions
(OGBench's GCBC actor).
"""

import math

import torch as th
from gymnasium import spaces
from torch import nn

from sb3_gcsl.common.discretization import ActionDiscretizer

ACTION_HEADS = ("categorical", "gaussian")


class CategoricalHead(nn.Module):
    """
    The paper's action distribution: a categorical over discretized actions (``ActionDiscretizer``), whose network
    outputs are the logits. It holds no parameter.

    :param discretizer: the action discretizer
    """

    # Logged as train/<name>: the share of samples whose most likely bin is the taken one
    fit_statistic_name = "accuracy"

    def __init__(self, discretizer: ActionDiscretizer):
        super().__init__()
        self.discretizer = discretizer
        self.n_outputs = discretizer.n_logits

    def negative_log_likelihood(self, outputs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :param actions: actions as stored (on the bins), shape (batch, action_dim)
        :return: the cross-entropy of each sample's action, shape (batch,)
        """
        return self.discretizer.negative_log_likelihood(outputs, self.discretizer.actions_to_labels(actions))

    def fit_statistic(self, outputs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :param actions: actions as stored, shape (batch, action_dim)
        :return: the share of samples whose most likely bin is their action
        """
        labels = self.discretizer.actions_to_labels(actions)
        return (self.discretizer.mode(outputs) == labels).all(dim=1).float().mean()

    def entropy(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :return: the entropy of each sample's action distribution, shape (batch,)
        """
        return self.discretizer.entropy(outputs)

    def mode(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :return: the most likely action of each sample, shape ``(batch, *action_shape)``
        """
        return self.discretizer.labels_to_actions(self.discretizer.mode(outputs))

    def mean(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :return: the expected action of each sample (``Box`` actions), shape ``(batch, *action_shape)``
        """
        return self.discretizer.mean(outputs)

    def sample(self, outputs: th.Tensor, alpha: float = 1.0, epsilon: float = 0.0) -> th.Tensor:
        """
        :param outputs: the network's outputs, shape (batch, n_outputs)
        :param alpha: sample from pi_explore proportional to pi^alpha (see ``ActionDiscretizer.sample``)
        :param epsilon: probability of a uniformly random action instead
        :return: actions, shape ``(batch, *action_shape)``
        """
        return self.discretizer.labels_to_actions(self.discretizer.sample(outputs, alpha, epsilon))

    def sample_uniform(self, n: int, device: th.device | str = "cpu") -> th.Tensor:
        """
        :param n: number of actions
        :param device: torch device of the result
        :return: uniformly random bins, shape ``(n, *action_shape)``
        """
        return self.discretizer.labels_to_actions(self.discretizer.sample_uniform(n, device))


class GaussianHead(nn.Module):
    """
    A diagonal Gaussian over ``Box`` actions in the scaled space [-1, 1], as OGBench's GCBC actor: the network outputs
    the mean, the log standard deviation is one learned parameter per dimension (not state-dependent), training
    maximises the log-likelihood of the taken actions, the greedy action is the mean. Samples and greedy actions are
    clipped to [-1, 1], so what the replay buffer stores is what the env executes.

    :param action_space: a ``Box`` action space
    :param log_std_init: initial log standard deviation (0: std 1, half the scaled action range)
    :param learn_std: whether the log standard deviation is learned; False keeps it at ``log_std_init`` (a buffer,
        saved with the model, not a parameter), OGBench's ``const_std=True``
    """

    fit_statistic_name = "action_error"

    def __init__(self, action_space: spaces.Space, log_std_init: float = 0.0, learn_std: bool = True):
        if not isinstance(action_space, spaces.Box):
            raise ValueError(
                f"action_head='gaussian' needs a Box action space, got {action_space}; discrete actions use the default "
                "action_head='categorical'."
            )
        super().__init__()
        self.action_shape = action_space.shape
        self.n_outputs = int(math.prod(action_space.shape))
        if not isinstance(learn_std, bool):
            raise TypeError(f"learn_std must be True or False, got {learn_std!r}.")
        log_std = th.full((self.n_outputs,), float(log_std_init))
        if learn_std:
            self.log_std = nn.Parameter(log_std)
        else:
            self.register_buffer("log_std", log_std)

    def negative_log_likelihood(self, outputs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """
        :param outputs: the means, shape (batch, action_dim)
        :param actions: actions as stored (scaled), shape (batch, action_dim)
        :return: the negative log-density of each sample's action, shape (batch,)
        """
        z = (actions.reshape(outputs.shape).to(outputs.dtype) - outputs) * th.exp(-self.log_std)
        return (0.5 * z.square() + self.log_std).sum(dim=1) + 0.5 * math.log(2 * math.pi) * self.n_outputs

    def fit_statistic(self, outputs: th.Tensor, actions: th.Tensor) -> th.Tensor:
        """
        :param outputs: the means, shape (batch, action_dim)
        :param actions: actions as stored (scaled), shape (batch, action_dim)
        :return: the mean absolute error of the greedy action, in scaled units (the action range is 2)
        """
        return (self.mode(outputs).reshape(outputs.shape) - actions.reshape(outputs.shape)).abs().mean()

    def entropy(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the means, shape (batch, action_dim)
        :return: the entropy of each sample's Gaussian, shape (batch,)
        """
        entropy = (self.log_std + 0.5 * math.log(2 * math.pi * math.e)).sum()
        return entropy.expand(outputs.shape[0])

    def mode(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the means, shape (batch, action_dim)
        :return: the means clipped to [-1, 1], shape ``(batch, *action_shape)``
        """
        return outputs.clamp(-1.0, 1.0).reshape(-1, *self.action_shape)

    def sample(self, outputs: th.Tensor, alpha: float = 1.0, epsilon: float = 0.0) -> th.Tensor:
        """
        :param outputs: the means, shape (batch, action_dim)
        :param alpha: sample from pi_explore proportional to pi^alpha, for a Gaussian the same mean with the standard
            deviation divided by sqrt(alpha) (``inf``: the mean; 0: uniform)
        :param epsilon: probability of a uniformly random action instead
        :return: actions clipped to [-1, 1], shape ``(batch, *action_shape)``
        """
        if alpha == float("inf"):
            actions = outputs
        elif alpha == 0.0:
            actions = 2.0 * th.rand_like(outputs) - 1.0
        else:
            actions = outputs + th.exp(self.log_std) / math.sqrt(alpha) * th.randn_like(outputs)
        if epsilon > 0.0:
            uniform = th.rand(outputs.shape[0], 1, device=outputs.device) < epsilon
            actions = th.where(uniform, 2.0 * th.rand_like(outputs) - 1.0, actions)
        return self.mode(actions)

    def sample_uniform(self, n: int, device: th.device | str = "cpu") -> th.Tensor:
        """
        :param n: number of actions
        :param device: torch device of the result
        :return: uniformly random actions in [-1, 1], shape ``(n, *action_shape)``
        """
        return (2.0 * th.rand(n, self.n_outputs, device=device) - 1.0).reshape(n, *self.action_shape)
