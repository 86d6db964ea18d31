from typing import Any, ClassVar

import numpy as np
import torch as th
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv

from sb3_gcsl.gcsl.gcsl import GCSL
from sb3_gcsl.hgcsl.policies import HGCSLPolicy, MultiInputPolicy


class HGCSL(GCSL):
    """
    Hierarchical Goal-Conditioned Supervised Learning: GCSL with a high level that proposes a subgoal ``subgoal_steps``
    ahead and GCSL's policy to reach it, both trained by relabeled maximum likelihood from the same buffer, with no
    value function. This is HIQL's policy structure (Park et al., NeurIPS 2023) without its value, as the hierarchical
    flow BC of Park et al. 2025 ("Horizon Reduction Makes RL Scalable", ``agents/hgcfbc.py``), with a mixture of
    Gaussians or a categorical over landmarks for the high level instead of a flow (``HGCSLPolicy``).

    Per relabeled pair (s_t, g = s_{t+h}) (``GCSLReplayBuffer.sample_subgoals``):

    - the low level maximises log pi(a_t | s_t, s_{t+k} [, k]), k = min(``subgoal_steps``, steps to the episode's end);
    - the high level maximises log pi_h(w | s_t, g), w = s_{t+min(subgoal_steps, h)} (with landmarks: its nearest).

    One Adam step on the sum of both losses per gradient step (the levels share no parameter). A high level of
    landmarks or a grid is placed at the first gradient step, from the buffer's data (``subgoal_heads``), and kept
    (online training keeps the first placement). Acting re-plans the subgoal at every step (``HGCSLPolicy.act``). The
    high level is time-varying as GCSL's policy is, pi_h(w | s, g, h) (``horizon_conditioned``, by default where the
    env has a time limit); the low level is time-invariant.

    :param policy: the policy model to use (``"MultiInputPolicy"`` or an ``HGCSLPolicy`` subclass)
    :param env: the goal-conditioned env (Dict observation {observation, achieved_goal, desired_goal}), or its id
    :param subgoal_steps: steps from a state to its subgoal (HIQL and hierarchical flow BC on point mazes: 25)
    :param _init_setup_model: whether or not to build the network at the creation of the instance
    :param kwargs: GCSL's parameters, by keyword (see ``GCSL``); ``policy_kwargs`` takes ``HGCSLPolicy``'s
        (``subgoal_head``, ``n_landmarks``, ``subgoal_bins``, ``n_components``, ``subgoal_net_arch``, and
        ``GCSLPolicy``'s)
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MultiInputPolicy": MultiInputPolicy}
    policy: HGCSLPolicy
    # The Gaussian configuration is flat: from_demonstrations does not point HGCSL to it
    points_to_the_gaussian_configuration = False
    # No value function: both levels are trained by supervision alone
    _fixed_advantage_weights: ClassVar[bool | None] = False

    def __init__(
        self,
        policy: str | type[HGCSLPolicy],
        env: GymEnv | str,
        subgoal_steps: int = 25,
        _init_setup_model: bool = True,
        **kwargs: Any,
    ):
        self.subgoal_steps = subgoal_steps
        super().__init__(policy, env, _init_setup_model=False, **kwargs)
        if _init_setup_model:
            self._setup_model()

    def _resolve_horizon_input(self) -> None:
        """GCSL's horizon input (the high level's), and the subgoals' steps in ``policy_kwargs``."""
        super()._resolve_horizon_input()
        self.policy_kwargs["subgoal_steps"] = self.subgoal_steps

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        """
        Per minibatch of relabeled pairs: the low level's weighted negative log-likelihood of the taken actions given
        the subgoal, plus the high level's negative log-likelihood of the subgoal (``subgoal_head``), one Adam step.

        :param gradient_steps: number of gradient steps
        :param batch_size: minibatch size
        """
        if not self._has_finished_episode():
            return
        head = self.policy.subgoal_head
        if not head.placed:
            head.place(self.replay_buffer, self.subgoal_steps, np.random.default_rng(int(np.random.randint(2**31))))  # type: ignore[union-attr,arg-type]
            self._sync_ema_head()
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        stats = []
        for _ in range(gradient_steps):
            low, high, subgoals = self.replay_buffer.sample_subgoals(
                batch_size, self.subgoal_steps, env=self._vec_normalize_env
            )
            loss, low_stats = self._policy_loss(low, low.weights)
            outputs = self.policy.subgoal_logits(high.observations, high.horizons)
            achieved = high.observations["achieved_goal"].flatten(start_dim=1)  # type: ignore[index]
            subgoals = subgoals.flatten(start_dim=1)
            subgoal_loss = head.negative_log_likelihood(outputs, subgoals, achieved).mean()

            self.policy.optimizer.zero_grad()
            (loss + subgoal_loss).backward()
            self.policy.optimizer.step()
            self._update_ema()
            with th.no_grad():
                fit = head.fit_statistic(outputs, subgoals, achieved)
            stats.append(th.cat((low_stats, th.stack((subgoal_loss.detach(), fit)))))
        self._record_train_stats(gradient_steps, stats)

    def _sync_ema_head(self) -> None:
        """Give the moving average (``ema_decay``) the head's placement: buffers are not averaged, and never change."""
        if self.ema_policy is not None:
            self.ema_policy.subgoal_head.load_state_dict(self.policy.subgoal_head.state_dict())

    def _train_stat_names(self) -> tuple[str, ...]:
        """:return: GCSL's statistics of the low level, then the high level's loss and fit (accuracy, or error)"""
        return (*super()._train_stat_names(), "subgoal_loss", self.policy.subgoal_head.fit_statistic_name)
