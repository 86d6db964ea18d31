"""
WGCSL's weights of the relabeled tuples (Yang et al., ICLR 2022), as a mixin of ``GCSL``: a goal-conditioned value
V(s, g) learned by TD(0) beside the policy, and per tuple the discounted relabeling weight, the exponential advantage
weight and the best-advantage filter. ``GCSL`` uses them where ``advantage_weights`` resolves to True (by default on
envs whose time limit exceeds ``LONG_HORIZON``); ``sb3_gcsl.WGCSL`` always does, and exposes their settings.
"""

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np
import torch as th
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

from sb3_gcsl.common.horizon import DEFAULT_HORIZON
from sb3_gcsl.common.type_aliases import GCSLNextSamples

if TYPE_CHECKING:
    from sb3_gcsl.gcsl.gcsl import GCSL

# Time limits above this get WGCSL's weights by default (GCSL's advantage_weights=None). Measured at 50 steps (the
# paper's tasks and Fetch: the weights help nowhere, and hurt on GoalPusher-v0) and at 300 and 600 (PointMaze: they
# reach far more goals); docs/recipe.md has the table.
LONG_HORIZON = 100
ADVANTAGE_STAT_NAMES = ("value_loss", "mean_weight", "advantage_threshold")


class AdvantageWeighting:
    """
    The value function, the weights and their gradient step (see ``sb3_gcsl.WGCSL`` for the formula and for where it
    differs from the authors' code). The settings are attributes of the model, set by ``_set_advantage_settings``.
    """

    @property
    def advantage_weights(self: "GCSL") -> bool:
        """:return: whether training weighs the tuples by WGCSL's weights (its policy then has a value function)"""
        return bool(self.policy_kwargs.get("value_function", False))

    def _resolve_advantage_weights(self: "GCSL", advantage_weights: bool | None) -> None:
        """
        Decide at construction whether training uses WGCSL's weights, and save it in ``policy_kwargs`` (the policy's
        ``value_function``), so that a loaded model keeps it whatever env it is loaded with. GCSL sets the weights'
        settings (WGCSL's defaults); WGCSL sets its own. Said at ``verbose >= 1``.

        :param advantage_weights: the caller's choice (None: by the time limit)
        """
        if advantage_weights is not None and not isinstance(advantage_weights, bool):
            raise TypeError(f"advantage_weights must be True, False or None (by the time limit), got {advantage_weights!r}.")
        fixed = self._fixed_advantage_weights
        if fixed is not None and advantage_weights not in (None, fixed):
            other = "GCSL" if fixed else "WGCSL"
            raise ValueError(f"{type(self).__name__} always has advantage_weights={fixed}; use {other} for the other.")
        if fixed is None and advantage_weights is None:
            advantage_weights = self.horizon is not None and self.horizon > LONG_HORIZON
        resolved = fixed if fixed is not None else advantage_weights
        if self.policy_kwargs.get("value_function", resolved) != resolved:
            raise ValueError(
                "policy_kwargs sets value_function, which follows the model's advantage_weights: leave it out and set "
                "advantage_weights instead."
            )
        if resolved:
            self.policy_kwargs["value_function"] = True
            if fixed is None:
                self._set_advantage_settings()
        if self.verbose >= 1:
            print(f"WGCSL's advantage weights: {'on' if resolved else 'off'} (time limit {self.horizon})")

    def _set_advantage_settings(
        self: "GCSL",
        tau: float = 0.025,
        gamma: float | None = None,
        advantage_beta: float = 1.0,
        advantage_clip: float = 10.0,
        best_advantage_percentile: float = 80.0,
        best_advantage_percentile_step: float = 0.15,
        filtered_weight: float = 0.05,
        advantage_queue_size: int = 50_000,
        distance_threshold: float | None = None,
    ) -> None:
        """
        Check and set WGCSL's settings (their defaults are the authors', as ``sb3_gcsl.WGCSL``'s), and default the
        buffer's ``relabel_discount`` to gamma. The parameters are ``sb3_gcsl.WGCSL``'s.
        """
        if gamma is None:
            gamma = 1.0 - 1.0 / (self.horizon or DEFAULT_HORIZON)
        _check_advantage_settings(
            tau, gamma, advantage_beta, advantage_clip, best_advantage_percentile, best_advantage_percentile_step,
            filtered_weight, advantage_queue_size, distance_threshold,
        )  # fmt: skip
        self.tau = tau
        self.gamma = gamma
        self.advantage_beta = advantage_beta
        self.advantage_clip = advantage_clip
        self.best_advantage_percentile = best_advantage_percentile
        self.best_advantage_percentile_step = best_advantage_percentile_step
        self.filtered_weight = filtered_weight
        self.advantage_queue_size = advantage_queue_size
        self.distance_threshold = distance_threshold
        self.replay_buffer_kwargs.setdefault("relabel_discount", gamma)
        # The filter's current percentile (saved, so that training goes on where it was)
        self.advantage_percentile = 0.0
        self._warned_exact_goals = False

    def _weighted_gradient_step(self: "GCSL", batch_size: int) -> th.Tensor:
        """
        One gradient step with WGCSL's weights: a TD(0) step of V on the reached-goal reward, the tuples' weights from
        the advantage, one Adam step on (weighted cross-entropy + V's squared TD error), and a Polyak step of V_target.

        :param batch_size: minibatch size
        :return: the step's statistics: GCSL's, then those of ``ADVANTAGE_STAT_NAMES``
        """
        batch, following = self.replay_buffer.sample_with_next(batch_size, env=self._vec_normalize_env)
        td_targets = self._td_targets(following)
        values = self.policy.value(batch.observations)
        value_loss = F.mse_loss(values, td_targets)
        weights, threshold = self._sample_weights(batch.weights, td_targets - values.detach())
        loss, policy_stats = self._policy_loss(batch, weights)

        # The actor and V share no parameter: one step on the sum updates each by its own loss
        self.policy.optimizer.zero_grad()
        (loss + value_loss).backward()
        self.policy.optimizer.step()
        self._update_ema()
        polyak_update(self.policy.value_net.parameters(), self.policy.value_net_target.parameters(), self.tau)
        return th.cat((policy_stats, th.stack((value_loss.detach(), weights.mean(), threshold))))

    def _td_targets(self: "GCSL", following: GCSLNextSamples) -> th.Tensor:
        """
        :param following: the next states of a minibatch, with its relabeled goals
        :return: V's TD(0) targets r + gamma * V_target(s_{t+1}, g) clipped to [0, 1 / (1 - gamma)], without the
            bootstrap term at an episode's last step (no s_{t+1} stored)
        """
        rewards = self._goal_rewards(following.achieved_goals, following.goals)
        with th.no_grad():
            next_values = self.policy.value(following.observations, target=True) * following.has_next
        return (rewards + self.gamma * next_values).clamp(0.0, 1.0 / (1.0 - self.gamma))

    def _sample_weights(self: "GCSL", relabel_weights: th.Tensor, advantages: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """
        WGCSL's weight of each tuple of a minibatch. Its advantages join the queue, and the percentile takes one step.

        :param relabel_weights: the buffer's weights (gamma^h with ``relabel_discount``, else 1)
        :param advantages: A = r + gamma * V_target(s_{t+1}, g) - V(s_t, g)
        :return: relabel weight * min(exp(beta * A), advantage_clip) * (1 if A >= threshold else filtered_weight),
            and the threshold, the queue's current percentile
        """
        self._advantage_queue.add(advantages)
        raised = self.advantage_percentile + self.best_advantage_percentile_step
        self.advantage_percentile = min(raised, self.best_advantage_percentile)
        threshold = self._advantage_queue.percentile(self.advantage_percentile)
        exp_weights = (self.advantage_beta * advantages).exp().clamp(max=self.advantage_clip)
        return relabel_weights * exp_weights * th.where(advantages >= threshold, 1.0, self.filtered_weight), threshold

    def _goal_rewards(self: "GCSL", achieved_goals: np.ndarray, goals: np.ndarray) -> th.Tensor:
        """
        :param achieved_goals: the achieved goals of s_{t+1}, unnormalized
        :param goals: the relabeled goals, unnormalized
        :return: WGCSL's reward, 1.0 where s_{t+1} reaches its goal, else 0.0 (see ``distance_threshold``)
        """
        n_goals = len(goals)
        if self.distance_threshold is not None:
            distances = np.linalg.norm((achieved_goals - goals).reshape(n_goals, -1), axis=1)
            reached = distances <= self.distance_threshold
        elif self.env is None:
            raise ValueError(
                "WGCSL's weights reward reaching a goal with the env's compute_reward, and this model has no env: give "
                "it one (set_env, or load(path, env=...)) or set distance_threshold."
            )
        elif self.env.has_attr("compute_reward"):
            # One call for both: the reward of each achieved goal, and the reward of the goal itself
            rewards = self.env.env_method(
                "compute_reward",
                np.concatenate((achieved_goals, goals)),
                np.concatenate((goals, goals)),
                [{} for _ in range(2 * n_goals)],
                indices=[0],
            )[0]
            rewards = np.asarray(rewards).reshape(2 * n_goals)
            reached = rewards[:n_goals] >= rewards[n_goals:]
        else:
            if not self._warned_exact_goals and np.issubdtype(goals.dtype, np.floating):
                warnings.warn(
                    "The env has no compute_reward and distance_threshold is None: WGCSL's weights count a goal as "
                    "reached only where the achieved goal equals it exactly. Set distance_threshold for continuous goals."
                )
                self._warned_exact_goals = True
            reached = (achieved_goals == goals).reshape(n_goals, -1).all(axis=1)
        return th.as_tensor(reached, dtype=th.float32, device=self.device)


class AdvantageQueue:
    """
    FIFO of the last ``size`` advantages (the authors' ``advque``), kept on the advantages' device.

    :param size: capacity
    """

    def __init__(self, size: int):
        self.size = size
        self.values: th.Tensor | None = None
        self.pos = 0
        self.count = 0

    def add(self, advantages: th.Tensor) -> None:
        """:param advantages: values to push (the oldest ones drop out once ``size`` are held)"""
        advantages = advantages.detach().reshape(-1)[-self.size :]
        if self.values is None:
            self.values = th.zeros(self.size, dtype=advantages.dtype, device=advantages.device)
        slots = (self.pos + th.arange(len(advantages), device=advantages.device)) % self.size
        self.values[slots] = advantages
        self.pos = (self.pos + len(advantages)) % self.size
        self.count = min(self.count + len(advantages), self.size)

    def percentile(self, q: float) -> th.Tensor:
        """
        :param q: percentile in [0, 100]
        :return: the smallest held value that at least q% of the held values do not exceed (0: the minimum)
        """
        assert self.values is not None and self.count > 0, "add values first"
        k = min(max(1, math.ceil(q / 100.0 * self.count)), self.count)
        return th.kthvalue(self.values[: self.count], k).values


def _check_advantage_settings(
    tau: float,
    gamma: float,
    advantage_beta: float,
    advantage_clip: float,
    best_advantage_percentile: float,
    best_advantage_percentile_step: float,
    filtered_weight: float,
    advantage_queue_size: int,
    distance_threshold: float | None,
) -> None:
    """Raise a ``ValueError`` naming the first invalid WGCSL setting."""
    checks = (
        ("tau", tau, 0.0 < tau <= 1.0, "in (0, 1]"),
        ("gamma", gamma, 0.0 < gamma < 1.0, "in (0, 1) (V's targets are clipped to 1 / (1 - gamma))"),
        ("advantage_beta", advantage_beta, advantage_beta >= 0.0, ">= 0"),
        ("advantage_clip", advantage_clip, advantage_clip > 0.0, "> 0"),
        ("best_advantage_percentile", best_advantage_percentile, 0.0 <= best_advantage_percentile <= 100.0, "in [0, 100]"),
        ("best_advantage_percentile_step", best_advantage_percentile_step, best_advantage_percentile_step > 0.0, "> 0"),
        ("filtered_weight", filtered_weight, 0.0 <= filtered_weight <= 1.0, "in [0, 1]"),
        ("advantage_queue_size", advantage_queue_size, advantage_queue_size >= 1, ">= 1"),
        ("distance_threshold", distance_threshold, distance_threshold is None or distance_threshold >= 0.0, "None or >= 0"),
    )
    for name, value, valid, expected in checks:
        if isinstance(value, bool) or not valid:  # NaN fails every comparison
            raise ValueError(f"{name} must be {expected}, got {value!r}.")
