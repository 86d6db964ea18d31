"""Discretized action distributions: the mapping between an env's actions and GCSL's class labels."""

from collections.abc import Sequence

import numpy as np
import torch as th
from gymnasium import spaces
from torch.nn import functional as F

from sb3_gcsl.common.spaces import check_action_space
from sb3_gcsl.common.validation import is_int

DISCRETIZATION_MODES = ("auto", "joint", "factorized")


class ActionDiscretizer:
    """
    Turns an action space into one or several categorical distributions, as in the authors' GCSL code.

    Every action dimension has a number of categories: ``n_bins`` evenly spaced values from ``-1`` to ``1`` in the
    policy's scaled action space for a ``Box`` (SB3 stores Box actions scaled to [-1, 1]), the ``n`` values of a
    ``Discrete`` space, or ``nvec`` for a ``MultiDiscrete`` one. A label is the vector of per-dimension category indices.
    The policy outputs either one *joint* categorical over all combinations (the default when there are at most
    ``max_joint_actions`` of them) or independent *factorized* categoricals, one per dimension.

    :param action_space: the env's action space (``Box`` with finite bounds, ``Discrete`` or ``MultiDiscrete``)
    :param n_bins: bins per ``Box`` dimension: an int, or one int per dimension (ignored for discrete spaces)
    :param discretization: ``"joint"``, ``"factorized"``, or ``"auto"`` (joint when it has at most ``max_joint_actions``)
    :param max_joint_actions: largest number of action combinations for which ``"auto"`` picks the joint categorical
    """

    def __init__(
        self,
        action_space: spaces.Space,
        n_bins: int | Sequence[int] = 3,
        discretization: str = "auto",
        max_joint_actions: int = 100,
    ):
        if discretization not in DISCRETIZATION_MODES:
            raise ValueError(f"discretization must be one of {DISCRETIZATION_MODES}, got {discretization!r}.")
        check_action_space(action_space)
        if isinstance(action_space, spaces.Box):
            sizes = _bins_per_dimension(n_bins, int(np.prod(action_space.shape)))
            offsets = np.zeros(len(sizes), dtype=np.int64)
        elif isinstance(action_space, spaces.Discrete):
            sizes, offsets = np.array([action_space.n]), np.array([action_space.start])
        else:
            sizes, offsets = action_space.nvec.reshape(-1), np.asarray(action_space.start).reshape(-1)
        if not isinstance(max_joint_actions, int) or max_joint_actions < 1:
            raise ValueError(f"max_joint_actions must be a positive int, got {max_joint_actions!r}.")

        self.action_space = action_space
        self.is_box = isinstance(action_space, spaces.Box)
        self.sizes = [int(size) for size in sizes]
        self.n_combinations = int(np.prod(self.sizes))
        if discretization == "auto":
            discretization = "joint" if self.n_combinations <= max_joint_actions else "factorized"
        self.joint = discretization == "joint" or len(self.sizes) == 1
        self.n_logits = self.n_combinations if self.joint else sum(self.sizes)
        self._offsets = th.as_tensor(offsets, dtype=th.long)
        self._sizes = th.as_tensor(self.sizes, dtype=th.long)
        self._max_label = self._sizes - 1
        # Row-major strides: label vector <-> index of the joint categorical
        self._strides = th.as_tensor(np.cumprod([1, *self.sizes[:0:-1]])[::-1].copy(), dtype=th.long)

    @property
    def n_dims(self) -> int:
        """Number of action dimensions (one categorical each when factorized)."""
        return len(self.sizes)

    def actions_to_labels(self, actions: th.Tensor) -> th.Tensor:
        """
        Map actions as stored in the replay buffer to label vectors (nearest bin for ``Box`` actions).

        :param actions: tensor of shape (batch, n_dims)
        :return: long tensor of shape (batch, n_dims)
        """
        actions = actions.reshape(-1, self.n_dims)
        max_label = self._max_label.to(actions.device)
        if self.is_box:
            labels = th.round((actions.float() + 1.0) * 0.5 * max_label).long()
        else:
            labels = actions.long() - self._offsets.to(actions.device)
        return th.minimum(labels.clamp(min=0), max_label)

    def labels_to_actions(self, labels: th.Tensor) -> th.Tensor:
        """
        Map label vectors to actions in the policy's action space (scaled to [-1, 1] for ``Box``).

        :param labels: long tensor of shape (batch, n_dims)
        :return: tensor of shape ``(batch, *action_space.shape)``
        """
        if self.is_box:
            actions = labels.float() * 2.0 / self._max_label.to(labels.device) - 1.0
        else:
            actions = labels + self._offsets.to(labels.device)
        return actions.reshape(-1, *self.action_space.shape)

    def _split(self, logits: th.Tensor) -> tuple[th.Tensor, ...]:
        return th.split(logits, self.sizes, dim=1)

    def negative_log_likelihood(self, logits: th.Tensor, labels: th.Tensor) -> th.Tensor:
        """
        Cross-entropy of each sample's label under the policy's logits.

        :param logits: tensor of shape (batch, n_logits)
        :param labels: long tensor of shape (batch, n_dims)
        :return: tensor of shape (batch,)
        """
        if self.joint:
            return F.cross_entropy(logits, self._to_joint(labels), reduction="none")
        return sum(
            F.cross_entropy(dim_logits, labels[:, dim], reduction="none") for dim, dim_logits in enumerate(self._split(logits))
        )

    def entropy(self, logits: th.Tensor) -> th.Tensor:
        """
        :param logits: tensor of shape (batch, n_logits)
        :return: entropy of each sample's action distribution, shape (batch,)
        """
        chunks = (logits,) if self.joint else self._split(logits)
        # Directly rather than through th.distributions.Categorical, whose construction costs more than the formula
        log_probs = [F.log_softmax(chunk, dim=1) for chunk in chunks]
        return -sum((chunk_log_probs.exp() * chunk_log_probs).sum(dim=1) for chunk_log_probs in log_probs)

    def mode(self, logits: th.Tensor) -> th.Tensor:
        """
        :param logits: tensor of shape (batch, n_logits)
        :return: the most likely label vector of each sample, shape (batch, n_dims)
        """
        if self.joint:
            return self._from_joint(logits.argmax(dim=1))
        return th.stack([chunk.argmax(dim=1) for chunk in self._split(logits)], dim=1)

    def mean(self, logits: th.Tensor) -> th.Tensor:
        """
        The expected action under the categorical, a smooth function of the logits (``Box`` actions only): per
        dimension the bins' values weighed by their probabilities, or (joint) every combination's action weighed so.

        :param logits: tensor of shape (batch, n_logits)
        :return: tensor of shape ``(batch, *action_space.shape)``, in [-1, 1]
        """
        if self.joint:
            labels = self._from_joint(th.arange(self.n_combinations, device=logits.device))
            table = self.labels_to_actions(labels).reshape(self.n_combinations, -1)
            return (th.softmax(logits, dim=1) @ table).reshape(-1, *self.action_space.shape)
        values = [th.linspace(-1.0, 1.0, size, device=logits.device) for size in self.sizes]
        means = [th.softmax(chunk, dim=1) @ value for chunk, value in zip(self._split(logits), values, strict=True)]
        return th.stack(means, dim=1).reshape(-1, *self.action_space.shape)

    def sample(self, logits: th.Tensor, alpha: float = 1.0, epsilon: float = 0.0) -> th.Tensor:
        """
        Sample from the exploratory policy pi_explore(a) proportional to pi(a)^alpha (paper, Appendix A.1); with
        probability ``epsilon`` a sample is replaced by a uniformly random action.

        :param logits: tensor of shape (batch, n_logits)
        :param alpha: exponent applied to the policy's probabilities (alpha < 1 flattens them: more exploration;
            ``inf`` is the limit, the most likely label, as the authors' code collects data)
        :param epsilon: probability of a uniformly random action
        :return: label vectors, shape (batch, n_dims)
        """
        if alpha == float("inf"):
            labels = self.mode(logits)
        elif self.joint:
            labels = self._from_joint(_sample_categorical(logits * alpha))
        else:
            labels = th.stack([_sample_categorical(chunk * alpha) for chunk in self._split(logits)], dim=1)
        if epsilon > 0.0:
            uniform = th.rand(labels.shape[0], device=labels.device) < epsilon
            labels = th.where(uniform.unsqueeze(1), self.sample_uniform(labels.shape[0], labels.device), labels)
        return labels

    def sample_uniform(self, n: int, device: th.device | str = "cpu") -> th.Tensor:
        """
        :param n: number of label vectors
        :param device: torch device of the result
        :return: uniformly random label vectors, shape (n, n_dims)
        """
        return self._from_joint(th.randint(self.n_combinations, (n,), device=device))

    def _to_joint(self, labels: th.Tensor) -> th.Tensor:
        return (labels * self._strides.to(labels.device)).sum(dim=1)

    def _from_joint(self, index: th.Tensor) -> th.Tensor:
        return (index.unsqueeze(1) // self._strides.to(index.device)) % self._sizes.to(index.device)


def _sample_categorical(logits: th.Tensor) -> th.Tensor:
    """One sample per row of ``logits``; ``Categorical(logits=logits).sample()`` without its argument validation."""
    return th.distributions.Categorical(logits=logits, validate_args=False).sample()


def _bins_per_dimension(n_bins: int | Sequence[int], n_dims: int) -> np.ndarray:
    """Validate ``n_bins`` (an int or one int per dimension, each at least 2) and expand it to one count per dimension."""
    values = [n_bins] if isinstance(n_bins, (int, np.integer)) else n_bins
    if not isinstance(values, Sequence | np.ndarray) or not all(is_int(value) for value in values):
        raise TypeError(f"n_bins must be an int or a sequence of ints (one per action dimension), got {n_bins!r}.")
    if len(values) not in (1, n_dims):
        raise ValueError(
            f"n_bins has {len(values)} entries but the action space has {n_dims} dimensions; give one or {n_dims}."
        )
    if min(values) < 2:
        raise ValueError(f"Each action dimension needs at least 2 bins, got n_bins={n_bins!r}.")
    return np.broadcast_to(np.asarray(values, dtype=np.int64), (n_dims,)).copy()
