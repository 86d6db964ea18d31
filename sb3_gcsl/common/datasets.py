"""
Episodes for GCSL's replay buffer from demonstrations and offline data (paper Section 5.4): reading Minari datasets and
plain episodes, checking every episode against a policy's spaces, mapping continuous actions to the policy's bins, and
``OfflineEnv``, the stand-in env of a model that only learns offline. ``GCSL.add_demonstrations`` uses it.
"""

import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

if TYPE_CHECKING:
    from minari import MinariDataset

    from sb3_gcsl.gcsl.policies import GCSLPolicy

# Box actions this far (relative to the bounds' range) outside the action space still count as inside, then are clipped:
# recorded actions pass through float32 and unscaling
ACTION_BOUND_TOLERANCE = 1e-5
# Actions this close to their bins (env units) count as bins, e.g. those a GCSL model recorded (float32 rounding)
BIN_MATCH_TOLERANCE = 1e-6


@dataclass(frozen=True)
class BinMapping:
    """
    How far continuous demonstration actions were from the policy's bins they were mapped to.

    :param n_actions: number of actions mapped
    :param mean_distance: mean Euclidean distance between an action and its bin, in the env's action units
    :param max_distance: largest such distance
    """

    n_actions: int
    mean_distance: float
    max_distance: float

    def warn_if_inexact(self, bin_sizes: Any) -> None:
        """
        Warn once when an action was not on a bin (farther than ``BIN_MATCH_TOLERANCE``), naming the fixes.

        :param bin_sizes: the policy's bins per action dimension (as its discretizer's ``sizes``)
        """
        if self.max_distance > BIN_MATCH_TOLERANCE:
            warnings.warn(
                f"add_demonstrations mapped {self.n_actions} continuous actions to the nearest of the policy's "
                f"{bin_sizes} bins: distance to the bin mean {self.mean_distance:.4g}, max "
                f"{self.max_distance:.4g} (env action units). To imitate continuous actions as they are, use "
                "policy_kwargs=dict(action_head='gaussian') (docs/demonstrations.md); more bins (n_bins=...) map closer.",
                stacklevel=3,
            )


def prepare_episodes(
    source: Any, policy: "GCSLPolicy"
) -> tuple[list[tuple[dict[str, np.ndarray], np.ndarray]], BinMapping | None]:
    """
    Validate every episode of ``source`` against the policy's spaces and convert it to what ``GCSLReplayBuffer`` stores.
    Continuous actions are mapped to the nearest of the policy's bins (per dimension, in the scaled [-1, 1] space that
    the buffer stores), exactly the actions the policy can output. Raises before returning anything if one episode is
    invalid, so a caller adds all episodes or none.

    :param source: a ``minari.MinariDataset``, the id of a local Minari dataset, or an iterable of episodes laid out as
        Minari's ``EpisodeData`` (objects or dicts with ``observations``, a dict of arrays with T + 1 rows, the initial
        observation first, and ``actions``, T rows in the env's action space)
    :param policy: the GCSL policy whose spaces and discretizer the episodes must fit
    :return: ``(observations, buffer_actions)`` per episode, and the bin mapping error of Box actions (else None)
    """
    episodes = _read_episodes(source, policy.observation_space, policy.action_space)
    prepared, distances = [], []
    for index, episode in enumerate(episodes):
        observations, actions = _episode_arrays(episode, index)
        length = _check_actions(actions, policy.action_space, index)
        observations = _check_observations(observations, policy.observation_space, length, index)
        buffer_actions, distance = map_actions_to_bins(actions, policy)
        prepared.append((observations, buffer_actions))
        if distance is not None:
            distances.append(distance)
    if not prepared:
        raise ValueError(f"The demonstration source holds no episode: {_describe(source)}.")
    if not distances:
        return prepared, None
    all_distances = np.concatenate(distances)
    return prepared, BinMapping(len(all_distances), float(all_distances.mean()), float(all_distances.max()))


def count_transitions(source: Any) -> tuple[Any, int, int]:
    """
    Count the episodes and transitions of a demonstration source before a model exists (``GCSL.from_demonstrations``
    sizes the replay buffer with them); the episodes are checked later, by ``prepare_episodes``.

    :param source: what ``add_demonstrations`` takes
    :return: the source, read into a list where it is an iterable of episodes (so that it can be read again; a dataset
        id becomes its Minari dataset), its number of episodes and its number of transitions
    """
    if isinstance(source, str):
        source = import_minari().load_dataset(source)
    if _is_minari_dataset(source):
        return source, int(source.total_episodes), int(source.total_steps)
    episodes = list(_read_episodes(source, None, None))
    lengths = [np.shape(_episode_arrays(episode, index)[1]) for index, episode in enumerate(episodes)]
    return episodes, len(episodes), sum(shape[0] for shape in lengths if shape)  # prepare_episodes raises on bad ones


def map_actions_to_bins(actions: np.ndarray, policy: "GCSLPolicy") -> tuple[np.ndarray, np.ndarray | None]:
    """
    Map env actions to the actions the replay buffer stores: for a ``Box``, the nearest of the policy's bins in the
    scaled [-1, 1] space (each dimension rounded to its nearest bin), or with a Gaussian head (no discretizer) the
    scaled action itself; discrete actions are kept as they are.

    :param actions: valid actions in the env's action space, shape ``(T, *action_shape)``
    :param policy: the GCSL policy (its action space and discretizer)
    :return: the actions to store, shape (T, action_dim), and for a ``Box`` mapped to bins the Euclidean distance of
        each action to its bin in the env's units (else None)
    """
    length = len(actions)
    if not isinstance(policy.action_space, spaces.Box):
        return np.asarray(actions).reshape(length, -1), None
    low, high = policy.action_space.low, policy.action_space.high
    actions = np.clip(np.asarray(actions, dtype=np.float64).reshape(length, *low.shape), low, high)
    scaled = policy.scale_action(actions)
    discretizer = policy.discretizer
    if discretizer is None:  # the Gaussian head imitates the continuous actions as they are
        return scaled.reshape(length, -1).astype(np.float32), None
    bins = discretizer.labels_to_actions(discretizer.actions_to_labels(th.as_tensor(scaled.reshape(length, -1)))).numpy()
    distances = np.linalg.norm((policy.unscale_action(bins.astype(np.float64)) - actions).reshape(length, -1), axis=1)
    return bins.reshape(length, -1).astype(np.float32), distances


def _read_episodes(source: Any, observation_space: spaces.Space, action_space: spaces.Space) -> Iterable[Any]:
    """The episodes of ``source``; a Minari dataset must have the model's spaces."""
    if isinstance(source, str):
        minari = import_minari()
        source = minari.load_dataset(source)
    if _is_minari_dataset(source):
        for name, dataset_space, model_space in (
            ("observation", source.observation_space, observation_space),
            ("action", source.action_space, action_space),
        ):
            if dataset_space != model_space:
                raise ValueError(
                    f"The Minari dataset {source.id!r} has the {name} space {dataset_space}, but the model has "
                    f"{model_space}. Use a dataset recorded on the model's env (or a model built for the dataset's env)."
                )
        return source.iterate_episodes()
    if isinstance(source, Mapping) or hasattr(source, "observations"):
        raise TypeError(
            "add_demonstrations takes a collection of episodes (or a Minari dataset), got a single episode: wrap it in a list."
        )
    if not isinstance(source, Iterable):
        raise TypeError(
            f"add_demonstrations takes a Minari dataset, a dataset id or an iterable of episodes, got {_describe(source)}."
        )
    return source


def _episode_arrays(episode: Any, index: int) -> tuple[Any, Any]:
    """``(observations, actions)`` of an ``EpisodeData``-like object or a dict."""
    if isinstance(episode, Mapping):
        if "observations" in episode and "actions" in episode:
            return episode["observations"], episode["actions"]
    elif hasattr(episode, "observations") and hasattr(episode, "actions"):
        return episode.observations, episode.actions
    raise TypeError(
        f"Episode {index} is {_describe(episode)}: an episode needs 'observations' (a dict of arrays with T + 1 rows) "
        "and 'actions' (T rows), as attributes (Minari's EpisodeData) or dict keys."
    )


def _check_actions(actions: Any, action_space: spaces.Space, index: int) -> int:
    """Raise unless ``actions`` are T >= 1 finite actions inside ``action_space``; return T."""
    try:
        actions = np.asarray(actions)
    except (TypeError, ValueError) as error:
        raise TypeError(f"Episode {index}: actions are not an array ({error}).") from error
    if not (np.issubdtype(actions.dtype, np.number) or actions.dtype == np.bool_):
        raise TypeError(f"Episode {index}: actions must be numbers, got dtype {actions.dtype}.")
    if actions.ndim == 0 or len(actions) == 0:
        raise ValueError(f"Episode {index} has no action: an episode needs at least one step (T >= 1).")
    length = len(actions)
    shape = action_space.shape
    if actions.shape[1:] != shape and not (isinstance(action_space, spaces.Discrete) and actions.shape[1:] == (1,)):
        raise ValueError(
            f"Episode {index}: actions have shape {actions.shape}, expected ({length}, {', '.join(map(str, shape))}) "
            f"for the action space {action_space}."
        )
    if not np.isfinite(actions).all():
        raise ValueError(f"Episode {index}: actions contain NaN or inf (first at step {_first_bad_row(actions)}).")
    if isinstance(action_space, spaces.Box):
        tolerance = ACTION_BOUND_TOLERANCE * np.maximum(action_space.high - action_space.low, 1.0)
        outside = (actions < action_space.low - tolerance) | (actions > action_space.high + tolerance)
    else:
        start = np.asarray(action_space.start)
        size = action_space.n if isinstance(action_space, spaces.Discrete) else action_space.nvec
        values = actions.reshape(length, *shape) if actions.shape[1:] != shape else actions
        outside = (values != np.round(values)) | (values < start) | (values >= start + size)
    if outside.any():
        step = int(np.flatnonzero(outside.reshape(length, -1).any(axis=1))[0])
        raise ValueError(
            f"Episode {index}: the action at step {step}, {actions[step]}, is outside the action space {action_space}."
        )
    return length


def _check_observations(observations: Any, observation_space: spaces.Dict, length: int, index: int) -> dict[str, np.ndarray]:
    """Raise unless ``observations`` has the space's keys, T + 1 rows of each entry's shape and finite values."""
    if not isinstance(observations, Mapping):
        raise TypeError(
            f"Episode {index}: observations must be a dict of arrays with the keys {list(observation_space.spaces)}, "
            f"got {_describe(observations)}."
        )
    missing = [key for key in observation_space.spaces if key not in observations]
    extra = [key for key in observations if key not in observation_space.spaces]
    if missing or extra:
        raise ValueError(
            f"Episode {index}: the observation keys differ from the model's {list(observation_space.spaces)}: "
            f"missing {missing}, extra {extra}."
        )
    checked = {}
    for key, space in observation_space.spaces.items():
        values = np.asarray(observations[key])
        if values.shape[1:] != space.shape or len(values) != length + 1:
            raise ValueError(
                f"Episode {index}: observations['{key}'] has shape {values.shape}, expected "
                f"({length + 1}, {', '.join(map(str, space.shape))}): T + 1 = {length + 1} observations (the initial "
                f"one first) for T = {length} actions."
            )
        if not np.can_cast(values.dtype, space.dtype, casting="same_kind"):
            raise TypeError(f"Episode {index}: observations['{key}'] has dtype {values.dtype}, the space {space.dtype}.")
        if np.issubdtype(values.dtype, np.floating) and not np.isfinite(values).all():
            raise ValueError(
                f"Episode {index}: observations['{key}'] contains NaN or inf (first at row {_first_bad_row(values)})."
            )
        checked[key] = values.astype(space.dtype, copy=False)
    return checked


def _first_bad_row(values: np.ndarray) -> int:
    return int(np.flatnonzero(~np.isfinite(values.reshape(len(values), -1)).all(axis=1))[0])


def _describe(value: Any) -> str:
    text = repr(value)
    return f"a {type(value).__name__} ({text[:80]}{'...' if len(text) > 80 else ''})"


def import_minari() -> Any:
    try:
        import minari
    except ImportError as error:
        raise ImportError(
            "Reading and writing Minari datasets needs minari: pip install 'sb3-gcsl[offline]' (or 'minari[hdf5]')."
        ) from error
    return minari


def _is_minari_dataset(source: Any) -> bool:
    try:
        from minari import MinariDataset
    except ImportError:
        return False
    return isinstance(source, MinariDataset)


class OfflineEnv(gym.Env):
    """
    A stand-in env that has only spaces (and optionally an episode length), for a GCSL model that learns from a dataset
    without ever acting: ``GCSL("MultiInputPolicy", OfflineEnv.from_dataset(dataset))``. ``reset`` and ``step`` raise,
    so an accidental ``learn`` fails loudly; give the model a real env (``model.set_env``) to continue online.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space
    :param max_episode_steps: episode length T, exposed as ``spec.max_episode_steps`` (a horizon-conditioned policy reads
        its ``max_horizon`` there); None for unknown
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, observation_space: spaces.Dict, action_space: spaces.Space, max_episode_steps: int | None = None):
        self.observation_space = observation_space
        self.action_space = action_space
        self.spec = EnvSpec("OfflineEnv-v0", max_episode_steps=max_episode_steps)

    @classmethod
    def from_dataset(cls, dataset: "MinariDataset") -> "OfflineEnv":
        """
        :param dataset: a Minari dataset
        :return: an ``OfflineEnv`` with the dataset's spaces and the episode length of the env it was recorded on
        """
        env_spec = dataset.spec.env_spec
        return cls(dataset.observation_space, dataset.action_space, None if env_spec is None else env_spec.max_episode_steps)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        raise RuntimeError(
            "OfflineEnv has no dynamics: this model can only learn offline (train_offline). Give it a real env with "
            "model.set_env(env) to act or to learn online."
        )

    def step(self, action: Any) -> Any:
        return self.reset()
