import copy
import io
import pathlib
from collections.abc import Iterable
from typing import Any, ClassVar, TypeVar

import numpy as np
import torch as th
from stable_baselines3.common.base_class import maybe_make_env
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import (
    GymEnv,
    MaybeCallback,
    RolloutReturn,
    Schedule,
    TrainFreq,
    TrainFrequencyUnit,
)
from stable_baselines3.common.utils import polyak_update
from stable_baselines3.common.vec_env import VecEnv

from sb3_gcsl.buffers import GCSLReplayBuffer, GCSLReplayBufferSamples
from sb3_gcsl.common.advantage_weights import ADVANTAGE_STAT_NAMES, AdvantageQueue, AdvantageWeighting
from sb3_gcsl.common.horizon import DEFAULT_HORIZON, EpisodeStepCounter, time_limit
from sb3_gcsl.common.offline import OfflineTraining
from sb3_gcsl.common.save_util import atomic_destination, check_model_file, load_gcsl_replay_buffer
from sb3_gcsl.common.spaces import check_action_space, check_finite_observation, check_goal_observation_space
from sb3_gcsl.common.torch_layers import skip_duplicate_image
from sb3_gcsl.common.validation import check_int
from sb3_gcsl.gcsl.hyperparameters import check_hyperparameters, check_train_freq
from sb3_gcsl.gcsl.policies import GCSLPolicy, MultiInputPolicy

SelfGCSL = TypeVar("SelfGCSL", bound="GCSL")


class GCSL(OfflineTraining, AdvantageWeighting, OffPolicyAlgorithm):
    """
    Goal-Conditioned Supervised Learning (GCSL).

    Paper: "Learning to Reach Goals via Iterated Supervised Learning", Ghosh et al., ICLR 2021
    (https://arxiv.org/abs/1912.06088). Algorithm 1: run the goal-conditioned policy for an episode, store it,
    relabel every (s_t, a_t) with a state s_{t+h} the episode actually reached (``GCSLReplayBuffer``), and maximise
    log pi(a_t | s_t, s_{t+h} [, h]) over the buffer. No reward and no value function are used, except where
    ``advantage_weights`` weighs the tuples by WGCSL's weights (by default on episodes longer than 100 steps).
    Defaults follow the authors' code: [400, 300] ReLU MLP over 3 bins per action dimension, Adam 5e-4,
    batch 256, one gradient step per env step done after each episode, uniform random actions for the first
    10,000 steps.

    Where each line of Algorithm 1 happens (SB3's ``OffPolicyAlgorithm`` drives the loop; "<-" reads "called by"):

    - 2, initialise pi_1 and the dataset D: ``GCSL._setup_model`` builds the ``GCSLPolicy`` and the
      ``GCSLReplayBuffer`` <- ``GCSL.__init__``.
    - 3, for k = 1, 2, ...: the loop of ``OffPolicyAlgorithm.learn``, alternating ``collect_rollouts`` (one episode,
      ``train_freq``) and ``GCSL.train``, until ``total_timesteps``.
    - 4, sample g ~ p(g): the env's ``reset`` draws the ``desired_goal``; SB3's VecEnv resets an env when its episode
      ends (inside ``env.step`` in ``OffPolicyAlgorithm.collect_rollouts``; the first reset is in ``_setup_learn``).
    - 4, execute pi_k: ``GCSL._sample_action`` <- ``OffPolicyAlgorithm.collect_rollouts`` (uniformly random bins
      for the first ``random_exploration_steps``, then ``GCSLPolicy.act`` with ``exploration_alpha`` /
      ``exploration_epsilon``).
    - 5, log the trajectory: ``GCSLReplayBuffer.add`` <- ``GCSL._store_transition`` <-
      ``OffPolicyAlgorithm.collect_rollouts``, one step of every env per call; an episode becomes sampleable at its
      end.
    - 6, add the relabeled tuples (s_t, a_t, s_{t+h}, h): never materialised; ``GCSLReplayBuffer.sample`` draws them
      on the fly, uniformly over all stored (t, h) pairs (``GCSLReplayBuffer._sample_pairs``) <- ``GCSL.train``.
    - 7, maximise E_D[log pi(a | s, g, h)]: ``GCSL.train`` <- ``OffPolicyAlgorithm.learn`` after each collection,
      ``gradient_steps`` Adam steps on the cross-entropy of minibatches from D.

    :param policy: the policy model to use (``"MultiInputPolicy"`` or a ``GCSLPolicy`` subclass)
    :param env: the goal-conditioned env (Dict observation {observation, achieved_goal, desired_goal}),
        or its registered id
    :param learning_rate: learning rate of Adam, a float or a schedule of the remaining progress (1 to 0)
    :param buffer_size: replay buffer capacity in transitions (authors: 20,000 trajectories of 50 steps)
    :param learning_starts: number of env steps collected before the first gradient step
    :param batch_size: minibatch size of each gradient step
    :param train_freq: how much to collect between training blocks, as in SB3 (e.g. ``(1, "episode")``);
        ``None`` means one episode with one env, and one episode length (the env's time limit, else
        ``DEFAULT_HORIZON``, 50) of steps per env with several envs, since SB3 trains per episode only with one env
    :param gradient_steps: gradient steps per training block; -1 means as many as env steps collected. ``None``
        (with ``train_freq=None``) is -1, or with ``advantage_weights`` one gradient step per 2 env steps collected
        (``train_freq=(2, "step")``, ``gradient_steps`` = the number of envs), the schedule at which WGCSL's weights
        were measured
    :param random_exploration_steps: number of first env steps taken with uniformly random (discretized) actions
        (actions are also random before ``learning_starts``)
    :param exploration_alpha: after the random phase, actions are drawn from pi_explore proportional to pi^alpha
        (paper, A.1); alpha < 1 explores more, 0 is uniform, ``float("inf")`` takes the most likely action (the
        authors' code collects this way). Read at every step: changing it on the model takes effect at once
    :param exploration_epsilon: probability of replacing a stochastic action by a uniformly random one
    :param ema_decay: keep an exponential moving average of the policy's weights, ``ema_policy``, updated after every
        gradient step with this decay (e.g. 0.999; 0 keeps none): ``predict`` (evaluation, the zoo's ``enjoy``) and
        ``export_onnx`` then act with the averaged weights, rollouts with the trained ones, as TD3 with its actor
    :param advantage_weights: weigh each relabeled tuple by WGCSL's weights (``AdvantageWeighting``: a goal-conditioned
        value learned beside the policy, the discounted relabeling weight, the exponential advantage weight and the
        best-advantage filter, with the authors' settings; ``sb3_gcsl.WGCSL`` exposes them). ``None`` decides from the
        env's time limit T: True where T > ``LONG_HORIZON`` (100), False without a time limit. The paper's GCSL is
        ``advantage_weights=False``. The weights reward reaching a goal through the env's ``compute_reward``
    :param replay_buffer_class: ``GCSLReplayBuffer`` or a subclass
    :param replay_buffer_kwargs: keyword arguments of the replay buffer (e.g. ``max_relabel_horizon``;
        ``relabel_discount="auto"`` is WGCSL's gamma, 1 - 1/T, T the env's time limit). Unless it sets
        ``achieved_goal_key``, an env with an ``achieved_goal_key`` attribute (the image envs of
        :mod:`sb3_gcsl.envs.image`: ``"observation"``) gives it, so that each image is stored once
    :param policy_kwargs: keyword arguments of the policy (``net_arch``, ``n_bins``, ``discretization``,
        ``horizon_conditioned``, ``max_horizon``, ...). Unless given, ``max_horizon`` is the env's time limit, so
        that the policy is the paper's time-varying pi(a | s, g, h) on envs with one (``GCSLPolicy`` decides, see its
        ``horizon_conditioned``); ``horizon_conditioned=False`` is the paper's default, time-invariant policy, which
        ``zoo_hyperparams/gcsl.yml`` uses on the paper's tasks
    :param stats_window_size: window size for the rollout logging (success rate, episode length)
    :param tensorboard_log: the log location for tensorboard (if None, no logging)
    :param verbose: 0 no output, 1 info messages, 2 debug messages
    :param seed: seed of the pseudo random generators
    :param device: device of the policy ("cpu", "cuda", "auto")
    :param _init_setup_model: whether or not to build the network at the creation of the instance
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MultiInputPolicy": MultiInputPolicy}
    policy: GCSLPolicy
    replay_buffer: GCSLReplayBuffer
    # The value of advantage_weights whatever the caller passes (None: GCSL's choice); WGCSL's is True, HGCSL's False
    _fixed_advantage_weights: ClassVar[bool | None] = None

    def __init__(
        self,
        policy: str | type[GCSLPolicy],
        env: GymEnv | str,
        learning_rate: float | Schedule = 5e-4,
        buffer_size: int = 1_000_000,
        learning_starts: int = 1_000,
        batch_size: int = 256,
        train_freq: int | tuple[int, str] | None = None,
        gradient_steps: int | None = None,
        random_exploration_steps: int = 10_000,
        exploration_alpha: float = 1.0,
        exploration_epsilon: float = 0.0,
        ema_decay: float = 0.0,
        advantage_weights: bool | None = None,
        replay_buffer_class: type[GCSLReplayBuffer] | None = None,
        replay_buffer_kwargs: dict[str, Any] | None = None,
        policy_kwargs: dict[str, Any] | None = None,
        stats_window_size: int = 100,
        tensorboard_log: str | None = None,
        verbose: int = 0,
        seed: int | None = None,
        device: th.device | str = "auto",
        _init_setup_model: bool = True,
    ):
        if isinstance(policy, str) and policy not in self.policy_aliases:
            raise ValueError(
                f"{type(self).__name__} has no policy {policy!r}: goal envs have Dict observations (observation, "
                f'achieved_goal, desired_goal), so use {type(self).__name__}("MultiInputPolicy", env), or pass a '
                "GCSLPolicy subclass."
            )
        check_hyperparameters(
            learning_rate, buffer_size, learning_starts, batch_size, -1 if gradient_steps is None else gradient_steps,
            random_exploration_steps,
            exploration_alpha, exploration_epsilon, ema_decay, replay_buffer_class,
        )  # fmt: skip
        if env is not None:
            env = maybe_make_env(env, verbose)
            check_goal_observation_space(env.observation_space)
            check_action_space(env.action_space)
        super().__init__(
            policy,
            env,
            learning_rate,
            buffer_size,
            learning_starts,
            batch_size,
            tau=1.0,  # no target network
            gamma=1.0,  # no bootstrapping
            train_freq=(1, "episode") if train_freq is None else train_freq,
            gradient_steps=-1 if gradient_steps is None else gradient_steps,
            replay_buffer_class=replay_buffer_class or GCSLReplayBuffer,
            # Copies: SB3 writes into these dicts, and a caller may reuse them for another model
            replay_buffer_kwargs=dict(replay_buffer_kwargs or {}),
            policy_kwargs=dict(policy_kwargs or {}),
            stats_window_size=stats_window_size,
            tensorboard_log=tensorboard_log,
            verbose=verbose,
            device=device,
            support_multi_env=True,
            seed=seed,
            sde_support=False,
        )
        self.random_exploration_steps = random_exploration_steps
        self.exploration_alpha = exploration_alpha
        self.exploration_epsilon = exploration_epsilon
        self.ema_decay = ema_decay
        self.ema_policy: GCSLPolicy | None = None
        # Steps taken in each env's episode during rollouts: the remaining horizon of a horizon-conditioned policy
        self._rollout_steps = EpisodeStepCounter()
        # Saved with the model, so that a load with another number of envs derives the defaults again
        self._default_train_freq = train_freq is None
        self._default_gradient_steps = gradient_steps is None
        self._resolve_advantage_weights(advantage_weights)

        if self.env is not None:
            self._resolve_train_freq()
            if self.horizon is not None and self.buffer_size < self.horizon * self.n_envs:
                raise ValueError(
                    f"buffer_size={self.buffer_size} cannot hold one episode ({self.horizon} steps) of each of the "
                    f"{self.n_envs} envs; use at least {self.horizon * self.n_envs}."
                )
            skip_duplicate_image(self.env, self.observation_space, self.replay_buffer_kwargs, self.policy_kwargs)
        self._resolve_horizon_input()
        if self.replay_buffer_kwargs.get("relabel_discount") == "auto":  # WGCSL's gamma: 1 - 1/T
            self.replay_buffer_kwargs["relabel_discount"] = 1.0 - 1.0 / (self.horizon or DEFAULT_HORIZON)
        if _init_setup_model:
            self._setup_model()

    @property
    def horizon(self) -> int | None:
        """
        T, the episode length: the time limit (``TimeLimit``) of the env's first sub-env, None without an env or
        without a time limit. GCSL reads T only here: the time-varying policy's default ``max_horizon``, the smallest
        buffer, the default ``train_freq`` with several envs, the episodes of ``collect_rollouts``, the default
        ``advantage_weights`` and WGCSL's gamma.
        """
        return None if self.env is None else time_limit(self.env)

    def _resolve_horizon_input(self) -> None:
        """
        Decide at construction whether the policy is time-varying, and save it in ``policy_kwargs``: ``max_horizon``
        defaults to T, and ``horizon_conditioned`` to whether there is one, so that a loaded model keeps its inputs
        whatever env it is loaded with. Said at ``verbose >= 1``, since wrapping an env can change T.
        """
        if self.policy_kwargs.get("max_horizon") is None and self.horizon is not None:
            self.policy_kwargs["max_horizon"] = self.horizon
        if self.policy_kwargs.get("horizon_conditioned") is None:
            self.policy_kwargs["horizon_conditioned"] = self.policy_kwargs.get("max_horizon") is not None
        if self.verbose >= 1:
            max_horizon = self.policy_kwargs.get("max_horizon")
            print(
                f"Time-varying policy pi(a | s, g, h), h <= {max_horizon} (the env's time limit unless max_horizon is given)"
                if self.policy_kwargs["horizon_conditioned"]
                else "Time-invariant policy pi(a | s, g)"
            )

    def _resolve_train_freq(self) -> None:
        """
        Derive the default ``train_freq`` (``None``) from the current number of envs, then check it. Runs at
        construction and in ``_setup_model``, hence also in ``load``, whose env may have more envs than the saved model.
        """
        half_updates = self.advantage_weights and self._default_train_freq and self._default_gradient_steps
        if self._default_train_freq:
            episode = (1, "episode") if self.n_envs == 1 else (self.horizon or DEFAULT_HORIZON, "step")
            self.train_freq = (2, "step") if half_updates else episode
        if self._default_gradient_steps:
            self.gradient_steps = self.n_envs if half_updates else -1
        check_train_freq(self.train_freq, self.n_envs)

    def _setup_model(self) -> None:
        self._resolve_train_freq()
        if self.replay_buffer is None:
            # Built here rather than in OffPolicyAlgorithm, whose HerReplayBuffer branch insists on an env:
            # relabeling needs none, and rl_zoo3's enjoy loads models without one.
            self.replay_buffer = self.replay_buffer_class(  # type: ignore[assignment]
                self.buffer_size,
                self.observation_space,
                self.action_space,
                env=self.env,
                device=self.device,
                n_envs=self.n_envs,
                **self.replay_buffer_kwargs,
            )
        super()._setup_model()
        self._advantage_queue = AdvantageQueue(self.advantage_queue_size) if self.advantage_weights else None
        # A copy, not a new policy: building one would draw its init from the seeded generator and change training
        self.ema_policy = copy.deepcopy(self.policy).requires_grad_(False) if self.ema_decay > 0 else None

    @property
    def acting_policy(self) -> GCSLPolicy:
        """:return: the policy that ``predict`` and ``export_onnx`` use: ``ema_policy`` if kept, else ``policy``"""
        return self.policy if self.ema_policy is None else self.ema_policy

    def predict(
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, tuple[np.ndarray, ...] | None]:
        """SB3's ``predict``, with ``acting_policy``: the averaged weights when ``ema_decay`` > 0."""
        return self.acting_policy.predict(observation, state, episode_start, deterministic)  # type: ignore[arg-type]

    def _update_ema(self) -> None:
        """After a gradient step: move ``ema_policy``'s weights towards the trained ones by ``1 - ema_decay``."""
        if self.ema_policy is not None:
            polyak_update(self.policy.parameters(), self.ema_policy.parameters(), 1.0 - self.ema_decay)

    def _setup_learn(
        self,
        total_timesteps: int,
        callback: MaybeCallback = None,
        reset_num_timesteps: bool = True,
        tb_log_name: str = "run",
        progress_bar: bool = False,
    ):
        resets_env = reset_num_timesteps or self._last_obs is None
        if resets_env:
            # The env restarts its episodes: close the stored running ones so they are not glued to new ones
            self.replay_buffer.truncate_last_trajectory()
            self._rollout_steps.reset(self.n_envs if self.env is None else self.env.num_envs)
        total_timesteps, callback = super()._setup_learn(
            total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar
        )
        if resets_env:
            check_finite_observation(self._last_obs, self.num_timesteps)  # type: ignore[arg-type]
        return total_timesteps, callback

    def _sample_action(
        self,
        learning_starts: int,
        action_noise: ActionNoise | None = None,
        n_envs: int = 1,
    ) -> tuple[np.ndarray, np.ndarray]:
        """
        Uniformly random bins during the first ``max(learning_starts, random_exploration_steps)`` steps, then samples
        of the exploratory policy. The stored action is exactly the executed one (a bin), so labels are exact.

        :param learning_starts: steps before learning starts
        :param action_noise: unused (GCSL explores through ``exploration_alpha`` / ``exploration_epsilon``)
        :param n_envs: number of envs
        :return: the env actions and the actions to store (scaled to [-1, 1] for Box spaces)
        """
        if self.num_timesteps < max(learning_starts, self.random_exploration_steps):
            buffer_actions = self.policy.head.sample_uniform(n_envs).numpy()
        else:
            # The VecEnv's batched observations already have the policy's shapes (SB3 transposes images in the env
            # wrapper), so obs_to_tensor's deep copy and checks are not needed; the policy only reads them
            obs_tensor = {key: th.as_tensor(value, device=self.device) for key, value in self._last_obs.items()}
            horizons = self.policy.remaining_horizons(self._rollout_steps.steps) if self.policy.horizon_conditioned else None
            with th.no_grad():
                buffer_actions = (
                    self.policy.act(obs_tensor, horizons, False, self.exploration_alpha, self.exploration_epsilon)
                    .cpu()
                    .numpy()
                )
        return self.policy.to_env_actions(buffer_actions), buffer_actions

    def collect_rollouts(
        self,
        env: VecEnv,
        callback: BaseCallback,
        train_freq: TrainFreq,
        replay_buffer: ReplayBuffer,
        action_noise: ActionNoise | None = None,
        learning_starts: int = 0,
        log_interval: int | None = None,
    ) -> RolloutReturn:
        """
        SB3's collection, stopped at the ``learn`` budget: where one more ``train_freq`` (an episode of the env's time
        limit, or a block of steps) would run past ``total_timesteps``, only the steps left are collected, so that
        ``learn(n)`` takes n env steps (with several envs, n rounded up to a multiple of their number). A cut episode
        goes on at the next ``learn(..., reset_num_timesteps=False)``. Arguments and result as in SB3.
        """
        steps_left = -(-(self._total_timesteps - self.num_timesteps) // env.num_envs)
        block = train_freq.frequency
        if train_freq.unit == TrainFrequencyUnit.EPISODE:
            # An episode of unknown length: SB3's collection
            block = steps_left if self.horizon is None else block * self.horizon
        if 0 < steps_left < block:
            train_freq = TrainFreq(steps_left, TrainFrequencyUnit.STEP)
        return super().collect_rollouts(env, callback, train_freq, replay_buffer, action_noise, learning_starts, log_interval)

    def _store_transition(
        self,
        replay_buffer: ReplayBuffer,
        buffer_action: np.ndarray,
        new_obs: np.ndarray | dict[str, np.ndarray],
        reward: np.ndarray,
        dones: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        # new_obs holds the first observation of the next episode where one ended, its last one is in the infos
        check_finite_observation(new_obs, self.num_timesteps)  # type: ignore[arg-type]
        for info in infos:
            if "terminal_observation" in info:
                check_finite_observation(info["terminal_observation"], self.num_timesteps)
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self._rollout_steps.advance(dones)

    def train(self, gradient_steps: int, batch_size: int = 256) -> None:
        """
        Maximise the likelihood of the taken actions given the relabeled goals: one Adam step on the weighted negative
        log-likelihood (``_policy_loss``) per minibatch.

        :param gradient_steps: number of gradient steps
        :param batch_size: minibatch size
        """
        if not self._has_finished_episode():
            return
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        step = self._weighted_gradient_step if self.advantage_weights else self._gradient_step
        stats = [step(batch_size) for _ in range(gradient_steps)]
        self._record_train_stats(gradient_steps, stats)

    def _gradient_step(self, batch_size: int) -> th.Tensor:
        """
        :param batch_size: minibatch size
        :return: the statistics of one Adam step on a minibatch's loss (``_train_stat_names``)
        """
        batch = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
        loss, stats = self._policy_loss(batch, batch.weights)

        self.policy.optimizer.zero_grad()
        loss.backward()
        self.policy.optimizer.step()
        self._update_ema()
        return stats

    def _has_finished_episode(self) -> bool:
        """:return: whether the buffer holds a finished episode, the first data relabeling can use (else train skips)"""
        return self.replay_buffer._longest_episode > 0

    def _policy_loss(self, batch: GCSLReplayBufferSamples, weights: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """
        GCSL's objective on a minibatch: the weighted negative log-likelihood of the taken actions given the relabeled
        goals (and horizons), a cross-entropy over the policy's bins (or the Gaussian head's log-density).

        :param batch: relabeled tuples (s_t, a_t, g, h)
        :param weights: weight of each tuple (the buffer's, or WGCSL's)
        :return: the loss, and its statistics (see ``_train_stat_names``), detached
        """
        head = self.policy.head
        outputs = self.policy(batch.observations, batch.horizons)
        loss = (weights * head.negative_log_likelihood(outputs, batch.actions)).mean()
        with th.no_grad():
            fit = head.fit_statistic(outputs, batch.actions)
            entropy = head.entropy(outputs).mean()
        return loss, th.stack((loss.detach(), fit, entropy))

    def _train_stat_names(self) -> tuple[str, ...]:
        """
        :return: the names under which ``_record_train_stats`` logs the entries of each gradient step's statistics
            (``train/<name>``): the loss, the head's fit (``accuracy`` of the most likely bin, or the Gaussian's
            ``action_error``) and the entropy
        """
        names = ("loss", self.policy.head.fit_statistic_name, "entropy")
        return (*names, *ADVANTAGE_STAT_NAMES) if self.advantage_weights else names

    def _record_train_stats(self, gradient_steps: int, stats: list[th.Tensor]) -> None:
        """
        Count the gradient steps of a training block and log the means of their statistics.

        :param gradient_steps: gradient steps of the block
        :param stats: one tensor per gradient step, an entry per name of ``_train_stat_names``
        """
        self._n_updates += gradient_steps
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        for name, value in zip(self._train_stat_names(), th.stack(stats).mean(dim=0).tolist(), strict=True):
            self.logger.record(f"train/{name}", value)

    def learn(
        self: SelfGCSL,
        total_timesteps: int,
        callback: MaybeCallback = None,
        log_interval: int = 4,
        tb_log_name: str = "GCSL",
        reset_num_timesteps: bool = True,
        progress_bar: bool = False,
    ) -> SelfGCSL:
        # As in SB3, a budget of 0 trains nothing (a resumed run whose budget is spent); floats are refused
        check_int("total_timesteps", total_timesteps, low=0)
        return super().learn(
            total_timesteps=total_timesteps,
            callback=callback,
            log_interval=log_interval,
            tb_log_name=tb_log_name,
            reset_num_timesteps=reset_num_timesteps,
            progress_bar=progress_bar,
        )

    @classmethod
    def load(
        cls: type[SelfGCSL],
        path: str | pathlib.Path | io.BufferedIOBase,
        env: GymEnv | None = None,
        device: th.device | str = "auto",
        custom_objects: dict[str, Any] | None = None,
        print_system_info: bool = False,
        force_reset: bool = True,
        **kwargs,
    ) -> SelfGCSL:
        """
        Load a model saved by ``save``, as SB3's ``load`` does, after checking that the file is an intact GCSL
        archive, so that a missing, truncated or foreign file gets a clear ``FileNotFoundError`` / ``ValueError``.
        Loading unpickles objects (spaces, schedules, classes), which can run code: only load trusted files.

        :param path: path (``.zip`` may be left out) or file-like object to load from
        :param env: the env to run the loaded model on; its spaces must equal the model's (None: predict only)
        :param device: device of the policy
        :param custom_objects: objects to use instead of the saved ones of the same name
        :param print_system_info: print the saved and the current system info
        :param force_reset: reset the env before training
        :param kwargs: attributes to change on the loaded model
        :return: the loaded model
        """
        check_model_file(path)
        if "train_freq" in kwargs:
            kwargs["_default_train_freq"] = kwargs["train_freq"] is None
        if "gradient_steps" in kwargs:
            kwargs["_default_gradient_steps"] = kwargs["gradient_steps"] is None
        return super().load(path, env, device, custom_objects, print_system_info, force_reset, **kwargs)

    def set_env(self, env: GymEnv, force_reset: bool = True) -> None:
        """
        Set the env to train on, as SB3's ``set_env``: its spaces and number of envs must equal the model's.

        :param env: the new env
        :param force_reset: reset the env before training
        """
        n_envs = env.num_envs if isinstance(env, VecEnv) else 1
        if n_envs != self.n_envs:
            raise ValueError(
                f"set_env needs as many envs as the model has ({self.n_envs}), got {n_envs}: the replay buffer has one "
                f"column per env. To go on with {n_envs} envs, save the model and use GCSL.load(path, env=env), which "
                "builds a new replay buffer (the default train_freq=None then trains every episode length of steps)."
            )
        super().set_env(env, force_reset)

    def save(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        exclude: Iterable[str] | None = None,
        include: Iterable[str] | None = None,
    ) -> None:
        """
        Save the model as SB3's ``save`` does, into a temporary file beside ``path`` that then replaces it at once: an
        interrupted save never destroys the model saved there before.

        :param path: path (``.zip`` is added when it has no suffix) or file-like object to save to
        :param exclude: names of attributes not to save, besides the defaults
        :param include: names of attributes to save that would be excluded
        """
        with atomic_destination(path, "zip") as destination:
            super().save(destination, exclude, include)

    def save_replay_buffer(self, path: str | pathlib.Path | io.BufferedIOBase) -> None:
        """
        Save the replay buffer as a pickle file, as SB3 does, replacing ``path`` at once (see ``save``).

        :param path: path (``.pkl`` is added when it has no suffix) or file-like object to save to
        """
        with atomic_destination(path, "pkl") as destination:
            super().save_replay_buffer(destination)

    def load_replay_buffer(
        self,
        path: str | pathlib.Path | io.BufferedIOBase,
        truncate_last_traj: bool = True,
    ) -> None:
        """
        Load a replay buffer saved by ``save_replay_buffer``. Unlike SB3's ``HerReplayBuffer``, it needs no env.

        :param path: path (``.pkl`` may be left out) or file-like object to load from
        :param truncate_last_traj: end the episodes that were running when the buffer was saved, so that they become
            shorter trajectories; ``False`` continues them, which is right only if the env continues them too
        """
        replay_buffer = load_gcsl_replay_buffer(path, self.n_envs, self.observation_space, self.action_space, self.verbose)
        replay_buffer.env = self.env
        replay_buffer.device = self.device
        if truncate_last_traj:
            replay_buffer.truncate_last_trajectory()
        self.replay_buffer = replay_buffer

    def _excluded_save_params(self) -> list[str]:
        return [*super()._excluded_save_params(), "_rollout_steps", "ema_policy", "_advantage_queue"]

    def _get_torch_save_params(self) -> tuple[list[str], list[str]]:
        return ["policy", "policy.optimizer", *(["ema_policy"] if self.ema_policy is not None else [])], []
