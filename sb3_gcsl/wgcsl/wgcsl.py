import math
import warnings
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback
from stable_baselines3.common.utils import polyak_update
from torch.nn import functional as F

from sb3_gcsl.buffers import GCSLNextSamples
from sb3_gcsl.common.horizon import DEFAULT_HORIZON
from sb3_gcsl.gcsl.gcsl import GCSL
from sb3_gcsl.wgcsl.policies import MultiInputPolicy, WGCSLPolicy

SelfWGCSL = TypeVar("SelfWGCSL", bound="WGCSL")


class WGCSL(GCSL):
    """
    Weighted Goal-Conditioned Supervised Learning (WGCSL): GCSL whose cross-entropy weighs each relabeled tuple
    (s_t, a_t, g = s_{t+h}, h) by

        w = gamma^h * min(exp(beta * A), advantage_clip) * (1 if A >= threshold else filtered_weight),
        A = r + gamma * V_target(s_{t+1}, g) - V(s_t, g),

    the product of WGCSL's discounted relabeling weight, goal-conditioned exponential advantage weight and best-advantage
    filter. The threshold is a percentile of the last ``advantage_queue_size`` advantages; the percentile starts at 0 and
    grows by ``best_advantage_percentile_step`` per gradient step up to ``best_advantage_percentile``.
    V(s, g) is learned by TD(0) on the same relabeled tuples with the 0/1 reward r of reaching g at s_{t+1} (see
    ``distance_threshold``), a target network V_target averaged with Polyak ``tau``, and targets clipped to
    [0, 1 / (1 - gamma)]. The policy is GCSL's (discretized actions, cross-entropy), and so are acting and ``predict``.

    Paper: "Rethinking Goal-conditioned Supervised Learning and Its Connection to Offline RL", Yang et al., ICLR 2022
    (https://arxiv.org/abs/2202.04478); defaults from the authors' code (github YangRui2015/AWGCSL,
    ``wgcsl/algo/supervised_sampler.py``, ``adv_que.py``, ``config.py``): gamma = 1 - 1/T, clip 10, filtered weight 0.05,
    a FIFO of 50,000 advantages, percentile step 0.15 up to 80. Where this differs from their code:

    - V's targets use relabeled goals only: the authors keep the commanded goal for 20% of them, but
      ``GCSLReplayBuffer`` does not store the commanded ``desired_goal`` (every GCSL sample replaces it; memory).
    - V is a state value of the stored transitions (the data's own actions), with its own network; the authors' is
      Q(s, pi(s, g), g) of a critic Q(s, a, g) trained beside their deterministic actor.
    - A bootstraps with V_target (the TD target), the authors' with the online network.
    - An episode's last step has no stored next state (``GCSLReplayBuffer.sample_with_next``): its TD target is r, as at
      a terminal state. Biased where the episode was cut by a time limit, but that is 1 of the T (T + 1) / 2 pairs of
      an episode of T steps (its only pair: h = 1, r = 1).
    - V and the policy take one step each per gradient step, and V_target one Polyak step (the authors: 0.1 once per
      cycle of a few gradient steps).

    :param policy: the policy model to use (``"MultiInputPolicy"`` or a ``WGCSLPolicy`` subclass)
    :param env: the goal-conditioned env (Dict observation {observation, achieved_goal, desired_goal}),
        or its registered id
    :param tau: Polyak coefficient of V's target network, per gradient step
    :param gamma: discount of V and of the relabeling weight; None: 1 - 1/T, T the env's time limit (else
        ``DEFAULT_HORIZON``, 50)
    :param advantage_beta: inverse temperature beta of the exponential advantage weight (authors: 1; 0 turns it off)
    :param advantage_clip: largest exponential advantage weight (authors: 10)
    :param best_advantage_percentile: final percentile of the best-advantage filter (authors: 80; 0 turns it off)
    :param best_advantage_percentile_step: percentile points added per gradient step (authors: 0.15, 0.01 for their
        harder Fetch tasks)
    :param filtered_weight: weight factor of tuples below the threshold (authors: 0.05)
    :param advantage_queue_size: number of recent advantages whose percentile is the threshold (authors: 50,000); the
        queue is not saved with the model and refills after a load
    :param distance_threshold: g counts as reached at s_{t+1} when the Euclidean distance of its achieved goal to g is
        at most this. None: ask the env's ``compute_reward`` (through ``env_method``), reached where it gives the
        reward of g itself (so the -1/0 and 0/1 sparse rewards of goal envs both work; a dense reward then means exact
        equality), or, for an env without ``compute_reward``, exact equality
    :param _init_setup_model: whether or not to build the network at the creation of the instance
    :param kwargs: GCSL's parameters, by keyword, with GCSL's defaults (``learning_rate``, for V too,
        ``buffer_size``, ``batch_size``, ``random_exploration_steps``, ``exploration_alpha``, ``policy_kwargs``
        (``GCSLPolicy``'s and ``value_net_arch``), ...; see ``GCSL``); in ``replay_buffer_kwargs``,
        ``relabel_discount`` defaults to gamma (WGCSL's discounted relabeling weight), ``relabel_discount=None``
        turns it off
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MultiInputPolicy": MultiInputPolicy}
    policy: WGCSLPolicy

    def __init__(
        self,
        policy: str | type[WGCSLPolicy],
        env: GymEnv | str,
        tau: float = 0.025,
        gamma: float | None = None,
        advantage_beta: float = 1.0,
        advantage_clip: float = 10.0,
        best_advantage_percentile: float = 80.0,
        best_advantage_percentile_step: float = 0.15,
        filtered_weight: float = 0.05,
        advantage_queue_size: int = 50_000,
        distance_threshold: float | None = None,
        _init_setup_model: bool = True,
        **kwargs: Any,
    ):
        super().__init__(policy, env, _init_setup_model=False, **kwargs)
        if gamma is None:
            gamma = 1.0 - 1.0 / (self.horizon or DEFAULT_HORIZON)
        _check_wgcsl_hyperparameters(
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
        self._advantage_queue: _AdvantageQueue | None = None
        self._warned_exact_goals = False
        if _init_setup_model:
            self._setup_model()

    def _setup_model(self) -> None:
        super()._setup_model()
        self._advantage_queue = _AdvantageQueue(self.advantage_queue_size)

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        """
        Per minibatch of relabeled tuples: a TD(0) step of V on the reached-goal reward, the tuples' WGCSL weights from
        the advantage, one Adam step on (weighted cross-entropy + V's squared TD error), and a Polyak step of V_target.

        :param gradient_steps: number of gradient steps
        :param batch_size: minibatch size
        """
        if not self._has_finished_episode():
            return
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        stats = []
        for _ in range(gradient_steps):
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
            stats.append(th.cat((policy_stats, th.stack((value_loss.detach(), weights.mean(), threshold)))))
        self._record_train_stats(gradient_steps, stats)

    def _train_stat_names(self) -> tuple[str, ...]:
        """:return: GCSL's statistics, then V's loss, the mean WGCSL weight and the advantage threshold"""
        return (*super()._train_stat_names(), "value_loss", "mean_weight", "advantage_threshold")

    def _td_targets(self, following: GCSLNextSamples) -> th.Tensor:
        """
        :param following: the next states of a minibatch, with its relabeled goals
        :return: V's TD(0) targets r + gamma * V_target(s_{t+1}, g) clipped to [0, 1 / (1 - gamma)], without the
            bootstrap term at an episode's last step (no s_{t+1} stored)
        """
        rewards = self._goal_rewards(following.achieved_goals, following.goals)
        with th.no_grad():
            next_values = self.policy.value(following.observations, target=True) * following.has_next
        return (rewards + self.gamma * next_values).clamp(0.0, 1.0 / (1.0 - self.gamma))

    def _sample_weights(self, relabel_weights: th.Tensor, advantages: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """
        WGCSL's weight of each tuple of a minibatch. Its advantages join the queue, and the percentile takes one step.

        :param relabel_weights: the buffer's weights (gamma^h with ``relabel_discount``, else 1)
        :param advantages: A = r + gamma * V_target(s_{t+1}, g) - V(s_t, g)
        :return: relabel weight * min(exp(beta * A), advantage_clip) * (1 if A >= threshold else filtered_weight),
            and the threshold, the queue's current percentile
        """
        assert self._advantage_queue is not None, "_setup_model builds the queue"
        self._advantage_queue.add(advantages)
        raised = self.advantage_percentile + self.best_advantage_percentile_step
        self.advantage_percentile = min(raised, self.best_advantage_percentile)
        threshold = self._advantage_queue.percentile(self.advantage_percentile)
        exp_weights = (self.advantage_beta * advantages).exp().clamp(max=self.advantage_clip)
        return relabel_weights * exp_weights * th.where(advantages >= threshold, 1.0, self.filtered_weight), threshold

    def _goal_rewards(self, achieved_goals: np.ndarray, goals: np.ndarray) -> th.Tensor:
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
                "WGCSL rewards reaching a goal with the env's compute_reward, and this model has no env: give it one "
                "(set_env, or load(path, env=...)) or set distance_threshold."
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
                    "The env has no compute_reward and distance_threshold is None: WGCSL counts a goal as reached only "
                    "where the achieved goal equals it exactly. Set distance_threshold for continuous goals."
                )
                self._warned_exact_goals = True
            reached = (achieved_goals == goals).reshape(n_goals, -1).all(axis=1)
        return th.as_tensor(reached, dtype=th.float32, device=self.device)

    def learn(
        self: SelfWGCSL,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "WGCSL",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfWGCSL:
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_advantage_queue"]


class _AdvantageQueue:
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


def _check_wgcsl_hyperparameters(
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
    """Raise a ``ValueError`` naming the first invalid WGCSL hyperparameter."""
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
