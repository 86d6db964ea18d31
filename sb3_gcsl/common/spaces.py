"""Checks of the spaces and observations GCSL supports, shared by the buffer, the policy and the algorithm."""

import numpy as np
from gymnasium import spaces

GOAL_KEYS = ("observation", "achieved_goal", "desired_goal")


def check_goal_observation_space(observation_space: spaces.Space) -> None:
    """
    Raise a clear error unless ``observation_space`` is a goal-conditioned ``Dict`` space:
    keys ``observation``, ``achieved_goal`` and ``desired_goal``, with goals of one shape.

    :param observation_space: the environment's observation space
    """
    if not isinstance(observation_space, spaces.Dict):
        raise TypeError(
            f"GCSL needs a goal-conditioned env with a Dict observation space, got {type(observation_space).__name__}. "
            "Wrap the env so that it returns {'observation', 'achieved_goal', 'desired_goal'} "
            "(the gymnasium-robotics GoalEnv convention)."
        )
    missing = [key for key in GOAL_KEYS if key not in observation_space.spaces]
    if missing:
        raise ValueError(
            f"The Dict observation space lacks the key(s) {missing}; it has {list(observation_space.spaces)}. "
            f"GCSL relabels goals, so it needs all of {list(GOAL_KEYS)}."
        )
    for key in GOAL_KEYS:
        if not isinstance(observation_space[key], spaces.Box):
            raise TypeError(f"observation_space['{key}'] must be a Box, got {type(observation_space[key]).__name__}.")
    achieved, desired = observation_space["achieved_goal"], observation_space["desired_goal"]
    if achieved.shape != desired.shape:
        raise ValueError(
            f"achieved_goal has shape {achieved.shape} but desired_goal has shape {desired.shape}: GCSL uses reached "
            "states as goals, so both must have the same shape."
        )
    if achieved.dtype != desired.dtype:
        raise ValueError(
            f"achieved_goal has dtype {achieved.dtype} but desired_goal has dtype {desired.dtype}; they must match."
        )


def check_achieved_goal_key(observation_space: spaces.Dict, achieved_goal_key: str | None) -> None:
    """
    Raise a clear error unless ``achieved_goal_key`` is ``None`` or names an observation key whose entry can stand for
    the achieved goal: a ``Box`` other than the goals themselves, with the shape and dtype of ``achieved_goal``.

    :param observation_space: a goal-conditioned ``Dict`` observation space (already checked)
    :param achieved_goal_key: the key ``GCSLReplayBuffer`` reads achieved goals from, or ``None``
    """
    if achieved_goal_key is None:
        return
    if not isinstance(achieved_goal_key, str):
        raise TypeError(f"achieved_goal_key must be None or an observation key (str), got {achieved_goal_key!r}.")
    if achieved_goal_key in ("achieved_goal", "desired_goal"):
        raise ValueError(
            f"achieved_goal_key={achieved_goal_key!r} names a goal key: pass the observation key that holds the same "
            "data as achieved_goal (e.g. 'observation' in an image env), or None to store achieved_goal itself."
        )
    if achieved_goal_key not in observation_space.spaces:
        raise ValueError(
            f"achieved_goal_key={achieved_goal_key!r} is not a key of the observation space, which has "
            f"{list(observation_space.spaces)}."
        )
    space, achieved = observation_space[achieved_goal_key], observation_space["achieved_goal"]
    if not isinstance(space, spaces.Box):
        raise TypeError(f"observation_space[{achieved_goal_key!r}] must be a Box, got {type(space).__name__}.")
    if space.shape != achieved.shape or space.dtype != achieved.dtype:
        raise ValueError(
            f"achieved_goal_key={achieved_goal_key!r}: that key's space has shape {space.shape} and dtype {space.dtype}, "
            f"but achieved_goal has shape {achieved.shape} and dtype {achieved.dtype}; the achieved goal can be read "
            "from an observation key only when it is the same data (e.g. the observation image of an image env)."
        )


def check_action_space(action_space: spaces.Space) -> None:
    """
    Raise a clear error unless GCSL can discretize ``action_space``: a floating-point ``Box`` with finite bounds,
    a ``Discrete`` or a ``MultiDiscrete`` space.

    :param action_space: the environment's action space
    """
    if isinstance(action_space, spaces.Box):
        if not np.issubdtype(action_space.dtype, np.floating):
            raise TypeError(f"GCSL supports floating-point Box actions, got dtype {action_space.dtype}.")
        if not (np.all(np.isfinite(action_space.low)) and np.all(np.isfinite(action_space.high))):
            raise ValueError(
                f"GCSL discretizes Box actions into bins between their bounds, but {action_space} has infinite bounds. "
                "Give the action space finite low/high, the range the policy may use, with the wrapper that declares "
                "them and clips actions to them: env = sb3_gcsl.envs.wrappers.BoundedActions(env, low=-1.0, high=1.0) "
                "(gymnasium.wrappers.ClipAction keeps infinite bounds in gymnasium 1.x, and RescaleAction refuses them)."
            )
    elif not isinstance(action_space, (spaces.Discrete, spaces.MultiDiscrete)):
        raise TypeError(
            "GCSL supports Box (finite bounds), Discrete and MultiDiscrete action spaces, "
            f"got {type(action_space).__name__}. "
            "Wrap the env to expose one of those (a MultiBinary space is a MultiDiscrete with nvec=2)."
        )


def check_finite_observation(observation: dict[str, np.ndarray], step: int) -> None:
    """
    Raise a ``ValueError`` naming the step and the key when a floating-point observation entry is NaN or infinite,
    so that no non-finite value ever reaches the replay buffer.

    :param observation: the (vectorised) observation dict returned by the env
    :param step: the global step counter, for the message
    """
    for key, value in observation.items():
        if np.issubdtype(value.dtype, np.floating) and not np.isfinite(value).all():
            raise ValueError(
                f"The env returned a non-finite value in observation['{key}'] at step {step}: {value}. "
                "GCSL does not store or train on NaN/inf; fix the env (or clip it with a wrapper)."
            )
