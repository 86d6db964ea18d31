from typing import Any, ClassVar, TypeVar

from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback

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
    WGCSL is GCSL with ``advantage_weights=True`` (the computation is ``sb3_gcsl.common.advantage_weights``), whose
    settings it exposes; GCSL itself uses them, with these defaults, on envs with time limits above 100 steps.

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
        (``GCSLPolicy``'s and ``value_net_arch``), ...; see ``GCSL``: unless ``train_freq`` or ``gradient_steps`` is
        given, one gradient step per 2 env steps); in ``replay_buffer_kwargs``,
        ``relabel_discount`` defaults to gamma (WGCSL's discounted relabeling weight), ``relabel_discount=None``
        turns it off
    """

    policy_aliases: ClassVar[dict[str, type[BasePolicy]]] = {"MultiInputPolicy": MultiInputPolicy}
    policy: WGCSLPolicy
    _fixed_advantage_weights: ClassVar[bool | None] = True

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
        self._set_advantage_settings(
            tau, gamma, advantage_beta, advantage_clip, best_advantage_percentile, best_advantage_percentile_step,
            filtered_weight, advantage_queue_size, distance_threshold,
        )  # fmt: skip
        if _init_setup_model:
            self._setup_model()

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
