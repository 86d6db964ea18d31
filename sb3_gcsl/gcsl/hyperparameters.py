"""The checks of GCSL's hyperparameters: a bad value gets a ``TypeError`` / ``ValueError`` naming it and the fix."""

import numpy as np
from stable_baselines3.common.type_aliases import Schedule, TrainFreq, TrainFrequencyUnit

from sb3_gcsl.buffers import GCSLReplayBuffer
from sb3_gcsl.common.validation import check_int, is_int, is_real


def check_hyperparameters(
    learning_rate: float | Schedule,
    buffer_size: int,
    learning_starts: int,
    batch_size: int,
    gradient_steps: int,
    random_exploration_steps: int,
    exploration_alpha: float,
    exploration_epsilon: float,
    ema_decay: float,
    replay_buffer_class: type | None,
) -> None:
    """Raise a ``ValueError`` / ``TypeError`` naming the first invalid hyperparameter."""
    for name, value, low in (
        ("buffer_size", buffer_size, 1),
        ("batch_size", batch_size, 1),
        ("learning_starts", learning_starts, 0),
        ("random_exploration_steps", random_exploration_steps, 0),
        ("gradient_steps", gradient_steps, -1),
    ):
        check_int(name, value, low)
    if not callable(learning_rate) and not (
        isinstance(learning_rate, (int, float)) and np.isfinite(learning_rate) and learning_rate > 0
    ):
        raise ValueError(f"learning_rate must be a positive finite number or a schedule, got {learning_rate!r}.")
    for name, value in (
        ("exploration_alpha", exploration_alpha),
        ("exploration_epsilon", exploration_epsilon),
        ("ema_decay", ema_decay),
    ):
        if not is_real(value):
            raise TypeError(f"{name} must be a number, got {value!r}.")
    if not exploration_alpha >= 0.0:  # also rejects NaN
        raise ValueError(
            f"exploration_alpha must be a number >= 0 (1: sample pi itself, inf: its most likely action), "
            f"got {exploration_alpha!r}."
        )
    if not 0.0 <= exploration_epsilon <= 1.0:
        raise ValueError(f"exploration_epsilon must be a probability in [0, 1], got {exploration_epsilon!r}.")
    if not 0.0 <= ema_decay < 1.0:
        raise ValueError(f"ema_decay must be in [0, 1) (e.g. 0.999; 0 keeps no average of the weights), got {ema_decay!r}.")
    if replay_buffer_class is not None and not (
        isinstance(replay_buffer_class, type) and issubclass(replay_buffer_class, GCSLReplayBuffer)
    ):
        raise TypeError(f"replay_buffer_class must be GCSLReplayBuffer or a subclass, got {replay_buffer_class!r}.")


def check_train_freq(train_freq: int | tuple[int, str] | TrainFreq, n_envs: int) -> None:
    """
    Raise a ``ValueError`` unless ``train_freq`` collects at least one step or episode, and counts episodes only with
    one env (SB3 trains per episode only then).

    :param train_freq: as given to GCSL (an int or a tuple), or SB3's ``TrainFreq`` of a loaded model
    :param n_envs: number of envs
    """
    freq = train_freq if isinstance(train_freq, tuple) else (train_freq, "step")
    # A loaded model holds SB3's TrainFreq: show it as the tuple a user passes
    shown = (freq[0], freq[1].value) if isinstance(train_freq, TrainFreq) else train_freq
    if not is_int(freq[0]) or freq[0] < 1:
        raise ValueError(
            f"train_freq={shown!r} must collect at least one step or episode between training blocks: "
            "use None, an int n >= 1 (steps) or a tuple (n, 'step' | 'episode')."
        )
    if n_envs > 1 and str(getattr(freq[1], "value", freq[1])) == TrainFrequencyUnit.EPISODE.value:
        raise ValueError(
            f"train_freq={shown!r} counts episodes, which SB3 supports with one env only, but the env has "
            f"{n_envs}. Use train_freq=None (one episode length of steps) or (n, 'step'); for a loaded model, "
            "GCSL.load(path, env=env, train_freq=None)."
        )
