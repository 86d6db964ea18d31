"""
HGCSL's distributions over subgoals: a categorical over landmarks of the data (``"landmarks"``), a categorical over a
grid of offsets from the current achieved goal (``"grid"``, GCSL's discretized actions one level up), or a mixture of
Gaussians around the current achieved goal (``"mixture"``). Each can put its mass on several distinct subgoals (two
routes around a wall), where one Gaussian would average them into the wall. A head that is not ``placed`` yet
is placed once, at HGCSL's first gradient step (``place``), from the relabeled data.
"""

from typing import TYPE_CHECKING

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn
from torch.nn import functional as F

from sb3_gcsl.common.action_heads import CategoricalHead
from sb3_gcsl.common.discretization import ActionDiscretizer

if TYPE_CHECKING:
    from sb3_gcsl.buffers import GCSLReplayBuffer

LOG_STD_MIN, LOG_STD_MAX = -5.0, 2.0
# Relabeled samples a head is placed from (the landmarks among their reached goals, the grid over their offsets)
PLACEMENT_SAMPLES = 20_000
# The grid spans this quantile of the offsets' magnitude per dimension (the rarest, farthest ones are clipped to it)
GRID_QUANTILE = 0.99
# The largest grid that GridHead's categorical models jointly (one categorical per dimension beyond)
MAX_GRID_CLASSES = 4096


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


class LandmarkHead(nn.Module):
    """
    A categorical over ``n_landmarks`` landmarks, goals spread over those the data reached (``set_landmarks``:
    farthest-point sampling); its label for a subgoal is the nearest landmark. The landmarks are a buffer: saved with
    the model.

    :param goal_dim: size of a (flattened) goal
    :param n_landmarks: number of landmarks
    """

    fit_statistic_name = "subgoal_accuracy"

    def __init__(self, goal_dim: int, n_landmarks: int):
        super().__init__()
        self.n_outputs = n_landmarks
        self.register_buffer("landmarks", th.zeros((n_landmarks, goal_dim)))
        self.register_buffer("has_landmarks", th.zeros((), dtype=th.bool))

    @property
    def placed(self) -> bool:
        """:return: whether the landmarks are placed"""
        return bool(self.has_landmarks)

    def place(self, buffer: "GCSLReplayBuffer", subgoal_steps: int, rng: np.random.Generator) -> None:
        """
        :param buffer: the relabeled data: the landmarks go among ``PLACEMENT_SAMPLES`` goals its states reached
        :param subgoal_steps: (unused) steps from a state to its subgoal
        :param rng: the generator of farthest-point sampling's first point
        """
        self.set_landmarks(buffer.sample_achieved_goals(PLACEMENT_SAMPLES), rng)

    def set_landmarks(self, goals: np.ndarray, rng: np.random.Generator) -> None:
        """
        :param goals: goals the data reached (at least ``n_landmarks``), unnormalized
        :param rng: the generator of farthest-point sampling's first point
        """
        if len(goals) < self.n_outputs:
            raise ValueError(
                f"HGCSL needs at least n_landmarks={self.n_outputs} reached goals to place its landmarks, got "
                f"{len(goals)}: train on more data, or use policy_kwargs=dict(n_landmarks=...) with fewer."
            )
        self.landmarks.copy_(th.as_tensor(farthest_points(goals, self.n_outputs, rng), dtype=self.landmarks.dtype))
        self.has_landmarks.fill_(True)

    def labels(self, subgoals: th.Tensor) -> th.Tensor:
        """:return: the index of each subgoal's nearest landmark (Euclidean), shape (batch,)"""
        return th.cdist(subgoals.to(self.landmarks.dtype), self.landmarks).argmin(dim=1)

    def negative_log_likelihood(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: the cross-entropy of each subgoal's nearest landmark, shape (batch,)"""
        return F.cross_entropy(outputs, self.labels(subgoals), reduction="none")

    def fit_statistic(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: how often the most likely landmark is the subgoal's nearest"""
        return (outputs.argmax(dim=1) == self.labels(subgoals)).float().mean()

    def choose(self, outputs: th.Tensor, achieved: th.Tensor, deterministic: bool) -> th.Tensor:
        """:return: the most likely landmark, or a sampled one, shape (batch, goal_dim)"""
        indices = outputs.argmax(dim=1) if deterministic else th.distributions.Categorical(logits=outputs).sample()
        return self.landmarks[indices]


class GridHead(nn.Module):
    """
    A categorical over a grid of offsets from the current achieved goal, as GCSL's policy discretizes actions
    (``CategoricalHead``): ``n_bins`` evenly spaced values per goal dimension, jointly up to ``MAX_GRID_CLASSES``
    combinations, else one categorical per dimension. The grid spans the ``GRID_QUANTILE`` quantile of the offsets'
    magnitude in each dimension (``place``: the subgoals' offsets in the data); its label for a subgoal is the
    nearest grid point. Greedy: the most likely grid point. The grid's widths are a buffer: saved with the model.

    :param goal_dim: size of a (flattened) goal
    :param n_bins: grid values per goal dimension
    """

    fit_statistic_name = "subgoal_accuracy"

    def __init__(self, goal_dim: int, n_bins: int):
        super().__init__()
        unit_box = spaces.Box(-1.0, 1.0, (goal_dim,), np.float32)
        self.categorical = CategoricalHead(ActionDiscretizer(unit_box, n_bins, max_joint_actions=MAX_GRID_CLASSES))
        self.n_outputs = self.categorical.n_outputs
        self.register_buffer("half_widths", th.zeros(goal_dim))

    @property
    def placed(self) -> bool:
        """:return: whether the grid is placed"""
        return bool((self.half_widths > 0).all())

    def place(self, buffer: "GCSLReplayBuffer", subgoal_steps: int, rng: np.random.Generator) -> None:
        """
        :param buffer: the relabeled data: the grid spans the offsets of ``PLACEMENT_SAMPLES`` of its subgoals
        :param subgoal_steps: steps from a state to its subgoal
        :param rng: (unused) a generator
        """
        _, high, subgoals = buffer.sample_subgoals(PLACEMENT_SAMPLES, subgoal_steps)
        self.set_grid(subgoals.flatten(start_dim=1) - high.observations["achieved_goal"].flatten(start_dim=1))

    def set_grid(self, offsets: th.Tensor) -> None:
        """:param offsets: subgoals minus their achieved goals, shape (n, goal_dim), unnormalized"""
        half_widths = th.quantile(offsets.abs().float(), GRID_QUANTILE, dim=0)
        # A dimension the subgoals never move along keeps a grid of any width: its label is always the middle
        self.half_widths.copy_(th.where(half_widths > 0, half_widths, th.ones_like(half_widths)))

    def _scaled(self, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: the subgoals' offsets from the achieved goals in grid units, clipped to [-1, 1]"""
        return ((subgoals - achieved) / self.half_widths).clamp(-1.0, 1.0)

    def negative_log_likelihood(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: the cross-entropy of each subgoal's nearest grid point, shape (batch,)"""
        return self.categorical.negative_log_likelihood(outputs, self._scaled(subgoals, achieved))

    def fit_statistic(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: how often the most likely grid point is the subgoal's nearest"""
        return self.categorical.fit_statistic(outputs, self._scaled(subgoals, achieved))

    def choose(self, outputs: th.Tensor, achieved: th.Tensor, deterministic: bool) -> th.Tensor:
        """:return: the most likely grid point, or a sampled one, shape (batch, goal_dim)"""
        offsets = self.categorical.mode(outputs) if deterministic else self.categorical.sample(outputs)
        return achieved + offsets * self.half_widths


class MixtureHead(nn.Module):
    """
    A mixture of ``n_components`` diagonal Gaussians over the subgoal's offset from the current achieved goal (a
    mixture density network): a subgoal ``subgoal_steps`` ahead is near, whatever the goal space's scale. Greedy:
    the mean of the most likely component.

    :param goal_dim: size of a (flattened) goal
    :param n_components: number of Gaussians
    """

    fit_statistic_name = "subgoal_error"
    placed = True

    def __init__(self, goal_dim: int, n_components: int):
        super().__init__()
        self.goal_dim = goal_dim
        self.n_components = n_components
        self.n_outputs = n_components * (1 + 2 * goal_dim)

    def _split(self, outputs: th.Tensor, achieved: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        """:return: the components' logits (batch, K), means and log standard deviations (batch, K, goal_dim)"""
        logits, rest = outputs[:, : self.n_components], outputs[:, self.n_components :]
        means, log_stds = rest.reshape(-1, self.n_components, 2 * self.goal_dim).chunk(2, dim=2)
        return logits, achieved.unsqueeze(1) + means, log_stds.clamp(LOG_STD_MIN, LOG_STD_MAX)

    def negative_log_likelihood(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: minus the mixture's log-density of each subgoal, shape (batch,)"""
        logits, means, log_stds = self._split(outputs, achieved)
        log_probs = th.distributions.Normal(means, log_stds.exp()).log_prob(subgoals.unsqueeze(1)).sum(dim=2)
        return -th.logsumexp(F.log_softmax(logits, dim=1) + log_probs, dim=1)

    def fit_statistic(self, outputs: th.Tensor, subgoals: th.Tensor, achieved: th.Tensor) -> th.Tensor:
        """:return: the mean distance from the greedy subgoal to the subgoal"""
        return th.linalg.vector_norm(self.choose(outputs, achieved, True) - subgoals, dim=1).mean()

    def choose(self, outputs: th.Tensor, achieved: th.Tensor, deterministic: bool) -> th.Tensor:
        """:return: the most likely component's mean, or a sample of the mixture, shape (batch, goal_dim)"""
        logits, means, log_stds = self._split(outputs, achieved)
        if deterministic:
            return _pick(means, logits.argmax(dim=1))
        component = th.distributions.Categorical(logits=logits).sample()
        return _pick(means, component) + _pick(log_stds, component).exp() * th.randn_like(means[:, 0])


def _pick(values: th.Tensor, components: th.Tensor) -> th.Tensor:
    """:return: ``values[i, components[i]]`` for each row i, shape (batch, dim) (a gather: exported with any batch size)"""
    return values.gather(1, components.reshape(-1, 1, 1).expand(-1, 1, values.shape[2])).squeeze(1)


SUBGOAL_HEADS = {"landmarks": LandmarkHead, "grid": GridHead, "mixture": MixtureHead}
