"""The batches that ``GCSLReplayBuffer`` samples (as SB3's ``common/type_aliases.py`` holds its buffers' samples)."""

from typing import NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.type_aliases import TensorDict


class GCSLReplayBufferSamples(NamedTuple):
    """
    A batch of relabeled tuples (s_t, a_t, g = s_{t+h}, h).

    :param observations: observation dict at time t; ``desired_goal`` holds the relabeled goal
        (the ``achieved_goal`` of the state h steps later)
    :param actions: the actions taken at time t, as stored (scaled to [-1, 1] for Box spaces)
    :param horizons: h, the number of steps from s_t to the goal state (long tensor, shape (batch,))
    :param weights: per-sample weights of the supervised loss (float tensor, shape (batch,))
    """

    observations: TensorDict
    actions: th.Tensor
    horizons: th.Tensor
    weights: th.Tensor


class GCSLNextSamples(NamedTuple):
    """
    The next state s_{t+1} of each tuple (s_t, a_t, g, h) of a batch, under the same relabeled goal g
    (``GCSLReplayBuffer.sample_with_next``).

    :param observations: observation dict at time t+1 with g in ``desired_goal`` (normalized as the batch is); at an
        episode's last step, which has no stored s_{t+1}, it holds another row's entries: mask it with ``has_next``
    :param has_next: whether s_{t+1} is stored, i.e. t is not its episode's last step (bool tensor, shape (batch,))
    :param achieved_goals: the achieved goal of s_{t+1} (stored for every step), unnormalized (numpy array)
    :param goals: the relabeled goals g, unnormalized (numpy array)
    """

    observations: TensorDict
    has_next: th.Tensor
    achieved_goals: np.ndarray
    goals: np.ndarray
