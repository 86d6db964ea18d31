"""
The paper's baselines where they differ from what SB3 ships.

:class:`PaperHerReplayBuffer` is the goal relabeling of the paper's TD3-HER baseline (Appendix A.2), for SB3's
off-policy algorithms (``TD3("MultiInputPolicy", env, replay_buffer_class=PaperHerReplayBuffer)``) and the zoo
(``zoo_hyperparams/td3.yml``).

:class:`ActionPenaltyCallback` (or :func:`add_action_penalty`) adds the quadratic action penalty of OpenAI's HER
implementation (``action_l2``) to the actor loss of SB3's ``TD3`` or ``DDPG``: a guard against the actor's tanh
saturating at the bounds of the action space, which the paper does not mention (docs/RESULTS.md, Figure 6, measures
the saturation on GoalPusher-v0).
"""

from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import HerReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.type_aliases import DictReplayBufferSamples
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

from sb3_gcsl.common.validation import is_real

# Which goal a sampled transition is relabeled with (the values of ``PaperHerReplayBuffer.sample_relabels``)
ORIGINAL_GOAL, NEXT_GOAL, FUTURE_GOAL = 0, 1, 2


class PaperHerReplayBuffer(HerReplayBuffer):
    """
    Hindsight relabeling and reward of the paper's TD3-HER baseline (Ghosh et al., Appendix A.2).

    Every sampled transition ``((s, g), a, (s', g))`` becomes ``((s, g'), a, (s', g'))`` with

    - ``g' = g``, the commanded goal, with probability ``original_goal_prob``;
    - ``g' = s'``, the transition's own next achieved goal, with probability ``next_goal_prob``;
    - ``g' =`` the achieved goal of a uniformly chosen strictly later state of the same episode, with probability
      ``future_goal_prob``. The last transition of an episode has no later state; its future draws take
      ``g' = s'`` (and so count as next-goal relabels).

    The reward is the paper's, not the env's ``compute_reward``: 1 and terminal (``done = 1``) when ``g' = s'``,
    0 and not terminal otherwise, so that the optimal Q-value decays geometrically with the number of steps to the
    goal (the paper's ``exp(-T(s, g))``). A true termination of the env (not a time limit) stays terminal, with
    reward 0, whatever the goal.
    Goals are drawn only from the transition's own episode, and only from finished episodes (as SB3's
    ``HerReplayBuffer``, whose episode bookkeeping, saving and loading this class inherits).

    :param buffer_size: Max number of transitions in the buffer
    :param observation_space: Dict observation space with ``observation``, ``achieved_goal`` and ``desired_goal``
    :param action_space: Action space
    :param env: The training environment; not needed for the rewards (SB3's off-policy algorithms pass it)
    :param device: PyTorch device
    :param n_envs: Number of parallel environments
    :param optimize_memory_usage: Not supported (as in ``HerReplayBuffer``)
    :param handle_timeout_termination: Treat time-limit truncations as non-terminal (bootstrap through them)
    :param original_goal_prob: probability of keeping the commanded goal (paper: 0.1)
    :param next_goal_prob: probability of relabeling with the next achieved goal ``s'`` (paper: 0.5)
    :param future_goal_prob: probability of relabeling with a later achieved goal of the episode (paper: 0.4)
    """

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        env: VecEnv | None = None,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        handle_timeout_termination: bool = True,
        original_goal_prob: float = 0.1,
        next_goal_prob: float = 0.5,
        future_goal_prob: float = 0.4,
    ) -> None:
        probs = {
            "original_goal_prob": original_goal_prob,
            "next_goal_prob": next_goal_prob,
            "future_goal_prob": future_goal_prob,
        }
        if not isinstance(observation_space, spaces.Dict) or not {"achieved_goal", "desired_goal"} <= set(
            observation_space.spaces
        ):
            raise ValueError(
                "PaperHerReplayBuffer needs a Dict observation space with achieved_goal and desired_goal, "
                f"got {observation_space}"
            )
        if observation_space["achieved_goal"].shape != observation_space["desired_goal"].shape:
            raise ValueError(
                "achieved_goal and desired_goal must have the same shape, got "
                f"{observation_space['achieved_goal'].shape} and {observation_space['desired_goal'].shape}"
            )
        for name, prob in probs.items():
            if not (np.isfinite(prob) and prob >= 0):
                raise ValueError(f"{name} must be a non-negative probability, got {prob}")
        if not np.isclose(sum(probs.values()), 1.0, rtol=0.0, atol=1e-8):
            raise ValueError(f"original_goal_prob + next_goal_prob + future_goal_prob must be 1, got {probs}")
        super().__init__(
            buffer_size,
            observation_space,
            action_space,
            env,  # type: ignore[arg-type]
            device=device,
            n_envs=n_envs,
            optimize_memory_usage=optimize_memory_usage,
            handle_timeout_termination=handle_timeout_termination,
        )
        self.original_goal_prob = float(original_goal_prob)
        self.next_goal_prob = float(next_goal_prob)
        self.future_goal_prob = float(future_goal_prob)

    @property
    def relabel_probs(self) -> np.ndarray:
        """:return: the probabilities of the original, next and future goal, indexed by ``ORIGINAL_GOAL`` etc."""
        probs = np.array([self.original_goal_prob, self.next_goal_prob, self.future_goal_prob])
        return probs / probs.sum()

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> DictReplayBufferSamples:  # type: ignore[override]
        """
        Sample relabeled transitions of finished episodes, with the paper's reward and termination.

        :param batch_size: Number of transitions to sample
        :param env: Associated VecEnv to normalize the observations/rewards when sampling
        :return: Samples
        """
        is_valid = self.ep_length > 0
        if not np.any(is_valid):
            raise RuntimeError(
                "Unable to sample before the end of the first episode. We recommend choosing a value "
                "for learning_starts that is greater than the maximum number of timesteps in the environment."
            )
        sampled = np.random.choice(np.flatnonzero(is_valid), size=batch_size, replace=True)
        batch_indices, env_indices = np.unravel_index(sampled, is_valid.shape)
        relabels, goal_indices = self.sample_relabels(batch_indices, env_indices)

        obs = {key: obs[batch_indices, env_indices] for key, obs in self.observations.items()}
        next_obs = {key: obs[batch_indices, env_indices] for key, obs in self.next_observations.items()}
        new_goals = obs["desired_goal"].copy()
        relabeled = relabels != ORIGINAL_GOAL
        new_goals[relabeled] = self.next_observations["achieved_goal"][goal_indices[relabeled], env_indices[relabeled]]
        obs["desired_goal"] = new_goals
        next_obs["desired_goal"] = new_goals

        reached = relabels == NEXT_GOAL
        # Time-limit truncations are not terminal (timeouts is all False without handle_timeout_termination)
        env_terminal = self.dones[batch_indices, env_indices] * (1 - self.timeouts[batch_indices, env_indices])
        dones = np.maximum(reached, env_terminal).astype(np.float32)
        rewards = reached.astype(np.float32)

        obs_ = self._normalize_obs(obs, env)
        next_obs_ = self._normalize_obs(next_obs, env)
        assert isinstance(obs_, dict) and isinstance(next_obs_, dict)
        return DictReplayBufferSamples(
            observations={key: self.to_torch(value) for key, value in obs_.items()},
            actions=self.to_torch(self.actions[batch_indices, env_indices]),
            next_observations={key: self.to_torch(value) for key, value in next_obs_.items()},
            dones=self.to_torch(dones).reshape(-1, 1),
            rewards=self.to_torch(self._normalize_reward(rewards.reshape(-1, 1), env)),
        )

    def sample_relabels(self, batch_indices: np.ndarray, env_indices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """
        Draw which goal relabels each transition, and the buffer row whose next achieved goal it is.

        :param batch_indices: buffer rows of the transitions (of finished episodes)
        :param env_indices: their env columns
        :return: ``relabels`` (``ORIGINAL_GOAL``, ``NEXT_GOAL`` or ``FUTURE_GOAL`` per transition) and
            ``goal_indices`` (the row of the goal's transition in the same episode and env column; the
            transition's own row for original and next goals)
        """
        relabels = np.random.choice(3, size=len(batch_indices), p=self.relabel_probs)
        ep_start = self.ep_start[batch_indices, env_indices]
        ep_length = self.ep_length[batch_indices, env_indices]
        index_in_episode = (batch_indices - ep_start) % self.buffer_size
        # A later state s_{t+1+k}, k >= 1, is the next achieved goal of a later transition t + k of the episode
        has_later = index_in_episode + 1 < ep_length
        relabels[(relabels == FUTURE_GOAL) & ~has_later] = NEXT_GOAL
        future = relabels == FUTURE_GOAL
        goal_indices = batch_indices.copy()
        goal_in_episode = np.random.randint(index_in_episode[future] + 1, ep_length[future])
        goal_indices[future] = (ep_start[future] + goal_in_episode) % self.buffer_size
        return relabels, goal_indices


class ActionL2Penalty(th.nn.Module):
    """
    The identity on a deterministic actor's actions, whose backward pass adds the gradient of
    ``weight * mean(actions ** 2)`` (mean over the batch and the action dimensions; the actions are the tanh outputs,
    in [-1, 1]) to the gradient of whatever loss they feed: for SB3's ``TD3`` and ``DDPG``, only the actor loss, the
    one loss computed with gradients through the actor. The logged ``train/actor_loss`` leaves the penalty out.

    :param weight: the penalty's weight (OpenAI's HER: ``action_l2 = 1`` for its 0/-1 rewards, whose Q-values span
        about -1 / (1 - gamma) to 0; the paper's TD3-HER reward gives Q-values in [0, 1], so a comparable weight
        is about 1 - gamma as large)
    """

    def __init__(self, weight: float) -> None:
        super().__init__()
        self.weight = weight

    def forward(self, actions: th.Tensor) -> th.Tensor:
        if actions.requires_grad and self.weight > 0:
            penalty_gradient = (2 * self.weight / actions.numel()) * actions.detach()
            actions.register_hook(lambda gradient: gradient + penalty_gradient)
        return actions

    def extra_repr(self) -> str:
        return f"weight={self.weight}"


def checked_weight(weight: Any) -> float:
    """:return: ``weight`` as a float; ValueError unless it is a finite number >= 0"""
    if not is_real(weight) or not np.isfinite(weight) or weight < 0:
        raise ValueError(f"The action penalty's weight must be a finite number >= 0, got {weight!r}")
    return float(weight)


def add_action_penalty(model: Any, weight: float) -> None:
    """
    Add :class:`ActionL2Penalty` to the actor of a ``TD3`` or ``DDPG`` model, at the end of ``model.actor.mu`` (after
    its tanh); a second call sets the weight of the first one. It holds no parameters, so saved models load with or
    without it; a loaded model trains without it until it is added again.

    :param model: a ``TD3`` or ``DDPG`` model
    :param weight: the penalty's weight (non-negative)
    """
    weight = checked_weight(weight)
    actor = getattr(getattr(model, "actor", None), "mu", None)
    if not isinstance(actor, th.nn.Sequential):
        raise TypeError(
            f"add_action_penalty needs a TD3 or DDPG model (an actor with a `mu` network), got {type(model).__name__}"
        )
    penalties = [module for module in actor if isinstance(module, ActionL2Penalty)]
    if penalties:
        penalties[0].weight = weight
    else:
        actor.append(ActionL2Penalty(weight))


class ActionPenaltyCallback(BaseCallback):
    """
    :func:`add_action_penalty` at the start of every ``learn``, so that it also works from the zoo's hyperparameter
    files (``callback: {sb3_gcsl.baselines.ActionPenaltyCallback: {weight: 0.05}}``) and for loaded models.

    :param weight: the penalty's weight (:class:`ActionL2Penalty`)
    :param verbose: SB3's verbosity
    """

    def __init__(self, weight: float, verbose: int = 0) -> None:
        super().__init__(verbose)
        self.weight = checked_weight(weight)

    def _on_training_start(self) -> None:
        add_action_penalty(self.model, self.weight)

    def _on_step(self) -> bool:
        return True
