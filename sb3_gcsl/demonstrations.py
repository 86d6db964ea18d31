"""
Demonstrations and offline data for GCSL (paper Section 5.4): validating and converting episodes, reading and writing
Minari datasets, offline training, and a command that records the datasets of the paper's envs.

GCSL needs no change to learn from demonstrations: whole expert episodes go into the replay buffer
(``GCSL.add_demonstrations``), where relabeling uses them like the agent's own trajectories, and GCSL's supervised update
runs on them with no env interaction (``GCSL.train_offline``) or continues online (``GCSL.learn``).
See ``docs/demonstrations.md``.

Command line (writes the datasets under ``--datasets-path`` or ``MINARI_DATASETS_PATH``, by default
``~/.minari/datasets``)::

    python -m sb3_gcsl.demonstrations --datasets-path datasets --env GoalFourRooms-v0 GoalPusher-v0 --episodes 200
"""

import argparse
import os
import time
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
import torch as th
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec
from stable_baselines3.common.callbacks import CallbackList, ProgressBarCallback
from stable_baselines3.common.type_aliases import MaybeCallback
from stable_baselines3.common.utils import configure_logger

if TYPE_CHECKING:
    from minari import MinariDataset

    from sb3_gcsl.gcsl import GCSL
    from sb3_gcsl.policies import GCSLPolicy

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


def map_actions_to_bins(actions: np.ndarray, policy: "GCSLPolicy") -> tuple[np.ndarray, np.ndarray | None]:
    """
    Map env actions to the actions the replay buffer stores: for a ``Box``, the nearest of the policy's bins in the
    scaled [-1, 1] space (each dimension rounded to its nearest bin); discrete actions are kept as they are.

    :param actions: valid actions in the env's action space, shape ``(T, *action_shape)``
    :param policy: the GCSL policy (its action space and discretizer)
    :return: the actions to store, shape (T, action_dim), and for a ``Box`` the Euclidean distance of each action to
        its bin in the env's units (else None)
    """
    length = len(actions)
    if not isinstance(policy.action_space, spaces.Box):
        return np.asarray(actions).reshape(length, -1), None
    low, high = policy.action_space.low, policy.action_space.high
    actions = np.clip(np.asarray(actions, dtype=np.float64).reshape(length, *low.shape), low, high)
    scaled = policy.scale_action(actions)
    discretizer = policy.discretizer
    bins = discretizer.labels_to_actions(discretizer.actions_to_labels(th.as_tensor(scaled.reshape(length, -1)))).numpy()
    distances = np.linalg.norm((policy.unscale_action(bins.astype(np.float64)) - actions).reshape(length, -1), axis=1)
    return bins.reshape(length, -1).astype(np.float32), distances


def add_demonstrations(model: "GCSL", source: Any) -> int:
    """
    Implementation of ``GCSL.add_demonstrations``: validate every episode, then store them all as finished trajectories.

    :param model: the GCSL model
    :param source: see ``prepare_episodes``
    :return: number of transitions added
    """
    episodes, mapping = prepare_episodes(source, model.policy)
    model.replay_buffer.add_episodes(episodes)
    if mapping is not None and mapping.max_distance > BIN_MATCH_TOLERANCE:
        warnings.warn(
            f"add_demonstrations mapped {mapping.n_actions} continuous actions to the nearest of the policy's "
            f"{model.policy.discretizer.sizes} bins: distance to the bin mean {mapping.mean_distance:.4g}, max "
            f"{mapping.max_distance:.4g} (env action units). More bins (policy_kwargs=dict(n_bins=...)) map closer.",
            stacklevel=3,
        )
    return sum(len(actions) for _, actions in episodes)


def _read_episodes(source: Any, observation_space: spaces.Space, action_space: spaces.Space) -> Iterable[Any]:
    """The episodes of ``source``; a Minari dataset must have the model's spaces."""
    if isinstance(source, str):
        minari = _import_minari()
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


def _import_minari() -> Any:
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


class _GradientStepProgressBar(ProgressBarCallback):
    """SB3's progress bar, counting gradient steps."""

    def _on_training_start(self) -> None:
        from tqdm.rich import tqdm

        self.pbar = tqdm(total=self.locals["gradient_steps"])

    def _on_step(self) -> bool:
        self.pbar.update(1)
        return True


def train_offline(
    model: "GCSL",
    gradient_steps: int,
    batch_size: int | None = None,
    callback: MaybeCallback = None,
    log_interval: int = 1000,
    tb_log_name: str = "GCSL_offline",
    progress_bar: bool = False,
) -> None:
    """
    Implementation of ``GCSL.train_offline``: ``gradient_steps`` calls of ``model.train(1)``, each followed by one
    ``callback.on_step()``; the ``train/*`` values are averaged over each ``log_interval`` steps and dumped with the
    total number of gradient steps (``train/n_updates``) as the x-axis. The env is never touched.

    :param model: the GCSL model
    :param gradient_steps: number of gradient steps
    :param batch_size: minibatch size (None: the model's ``batch_size``)
    :param callback: SB3 callback(s), called once per gradient step
    :param log_interval: gradient steps between two log dumps (0 or less: one dump at the end)
    :param tb_log_name: name of the tensorboard run
    :param progress_bar: show a progress bar of the gradient steps (needs tqdm and rich)
    """
    for name, value in (("gradient_steps", gradient_steps), ("log_interval", log_interval)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
            raise TypeError(f"{name} must be an int, got {value!r}.")
    if gradient_steps < 1:
        raise ValueError(f"gradient_steps must be at least 1, got {gradient_steps}.")
    batch_size = model.batch_size if batch_size is None else batch_size
    if not isinstance(batch_size, (int, np.integer)) or isinstance(batch_size, bool) or batch_size < 1:
        raise ValueError(f"batch_size must be an int >= 1, got {batch_size!r}.")
    if model.replay_buffer is None or model.replay_buffer._longest_episode == 0:
        raise RuntimeError(
            "train_offline needs finished episodes in the replay buffer: call model.add_demonstrations(...) first."
        )

    if not model._custom_logger:
        model._logger = configure_logger(model.verbose, model.tensorboard_log, tb_log_name, True)
    callback = model._init_callback(callback)
    if progress_bar:
        callback = CallbackList([callback, _GradientStepProgressBar()])
        callback.init_callback(model)
    logger = model.logger
    start_time = time.time()
    sums: dict[str, float] = {}
    n_summed = 0
    callback.on_training_start(locals(), globals())
    for step in range(gradient_steps):
        model._current_progress_remaining = 1.0 - step / gradient_steps  # a learning rate schedule runs over the steps
        model.train(gradient_steps=1, batch_size=batch_size)
        # train() records the values of its one step: average them over the log interval, as train(n) does over n
        for key, value in logger.name_to_value.items():
            if key.startswith("train/") and key != "train/n_updates" and isinstance(value, (int, float)):
                sums[key] = sums.get(key, 0.0) + value
        n_summed += 1
        if log_interval > 0 and (step + 1) % log_interval == 0:
            _dump_offline_logs(model, sums, n_summed, start_time, step + 1)
            sums, n_summed = {}, 0
        callback.update_locals(locals())
        if not callback.on_step():
            break
    if n_summed > 0:
        _dump_offline_logs(model, sums, n_summed, start_time, step + 1)
    callback.on_training_end()


def _dump_offline_logs(model: "GCSL", sums: dict[str, float], n_summed: int, start_time: float, steps: int) -> None:
    logger = model.logger
    for key, total in sums.items():
        logger.record(key, total / max(n_summed, 1), exclude=logger.name_to_excluded.get(key))
    elapsed = max(time.time() - start_time, 1e-9)
    logger.record("time/gradient_steps", steps)
    logger.record("time/gradient_steps_per_second", int(steps / elapsed))
    logger.record("time/time_elapsed", int(elapsed), exclude="tensorboard")
    logger.dump(step=model._n_updates)


def rollout_episodes(
    env: gym.Env,
    policy: Any,
    n_episodes: int,
    noise: float = 0.0,
    seed: int | None = None,
    deterministic: bool = True,
) -> list[dict[str, Any]]:
    """
    Run a policy for whole episodes and keep what a Minari dataset holds.

    :param env: a goal env (not vectorised)
    :param policy: anything with SB3's ``predict(obs, state, episode_start, deterministic)`` (a GCSL model, a
        ``sb3_gcsl.envs.scripted.ScriptedGoalPolicy``), or None for uniformly random actions
    :param n_episodes: number of episodes
    :param noise: for ``Box`` actions, the standard deviation of Gaussian noise added to each action, as a fraction of
        half the action range (then clipped to the bounds); for discrete actions, the probability of a uniformly random
        action
    :param seed: seed of the first reset, of the action space and of the noise
    :param deterministic: passed to ``predict``
    :return: one dict per episode with ``observations`` (dict of arrays, T + 1 rows), ``actions``, ``rewards``,
        ``terminations`` and ``truncations`` (T rows)
    """
    if not noise >= 0:
        raise ValueError(f"noise must be >= 0, got {noise!r}.")
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    action_space = env.action_space
    episodes = []
    for episode_index in range(n_episodes):
        obs, _ = env.reset(seed=seed if episode_index == 0 else None)
        steps: dict[str, list] = {key: [] for key in ("actions", "rewards", "terminations", "truncations")}
        observations = {key: [value] for key, value in obs.items()}
        state, done = None, False
        while not done:
            if policy is None:
                action = action_space.sample()
            else:
                episode_start = np.array([not steps["actions"]])
                action, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
            action = _add_noise(np.asarray(action), action_space, noise, rng)
            obs, reward, terminated, truncated, _ = env.step(action)
            for key, value in obs.items():
                observations[key].append(value)
            for key, value in zip(steps, (action, reward, terminated, truncated), strict=True):
                steps[key].append(value)
            done = terminated or truncated
        episodes.append(
            {
                "observations": {key: np.stack(values) for key, values in observations.items()},
                "actions": np.stack(steps["actions"]).astype(action_space.dtype),
                "rewards": np.asarray(steps["rewards"], dtype=np.float64),
                "terminations": np.asarray(steps["terminations"], dtype=bool),
                "truncations": np.asarray(steps["truncations"], dtype=bool),
            }
        )
    return episodes


def _add_noise(action: np.ndarray, action_space: spaces.Space, noise: float, rng: np.random.Generator) -> np.ndarray:
    if noise == 0:
        return action
    if isinstance(action_space, spaces.Box):
        half_range = (action_space.high - action_space.low) / 2
        noisy = action + noise * half_range * rng.standard_normal(action_space.shape)
        return np.clip(noisy, action_space.low, action_space.high).astype(action_space.dtype)
    if rng.random() < noise:
        return np.asarray(action_space.sample())
    return action


def record_dataset(
    env: str | gym.Env,
    policy: Any,
    n_episodes: int,
    dataset_id: str,
    noise: float = 0.0,
    seed: int | None = None,
    deterministic: bool = True,
    algorithm_name: str | None = None,
    description: str | None = None,
    **kwargs: Any,
) -> "MinariDataset":
    """
    Record ``n_episodes`` episodes of a policy on a goal env into a new local Minari dataset (under
    ``MINARI_DATASETS_PATH``, by default ``~/.minari/datasets``). Only Minari's storage is used, not its
    ``DataCollector``, so ``minari[create]`` (JAX) is not needed.

    :param env: a goal env or its id (the paper's envs and gymnasium-robotics' are registered when needed)
    :param policy: a GCSL model, a ``sb3_gcsl.envs.scripted.ScriptedGoalPolicy``, anything with SB3's ``predict``, or
        None for uniformly random actions
    :param n_episodes: number of episodes
    :param dataset_id: Minari id of the new dataset, e.g. ``"gcsl/GoalFourRooms/expert-v0"`` (it must not exist yet)
    :param noise: action noise, see ``rollout_episodes``
    :param seed: seed of the first reset, of the action space and of the noise
    :param deterministic: passed to ``predict``
    :param algorithm_name: stored in the dataset's metadata (default: the policy's class and the noise)
    :param description: stored in the dataset's metadata
    :param kwargs: more arguments of ``minari.create_dataset_from_buffers`` (``author``, ``code_permalink``, ...)
    :return: the new dataset
    """
    minari = _import_minari()
    from minari.data_collector.episode_buffer import EpisodeBuffer

    env = _make_env(env) if isinstance(env, str) else env
    episodes = rollout_episodes(env, policy, n_episodes, noise, seed, deterministic)
    buffers = [EpisodeBuffer(id=index, infos={}, **episode) for index, episode in enumerate(episodes)]
    policy_name = "uniform random actions" if policy is None else type(policy).__name__
    if algorithm_name is None:
        algorithm_name = policy_name + (f", noise {noise}" if noise else "")
    if description is None:
        description = f"{n_episodes} episodes of {policy_name} (noise {noise}) on {env.spec.id if env.spec else env}"
    kwargs.setdefault("author", "sb3-gcsl")
    recorded_env: gym.Env | None = env
    try:
        # Minari stores the env's spec as JSON (for recover_environment); a callable entry point cannot be, and Minari
        # would fail after creating the dataset's folder. The dataset then has the spaces only
        if env.spec is not None:
            env.spec.to_json()
    except ValueError:
        recorded_env = None
    with warnings.catch_warnings():
        # Minari asks for contact and code links it recommends for published datasets; these are local ones
        warnings.filterwarnings("ignore", message=".*is set to None.*")
        return minari.create_dataset_from_buffers(
            dataset_id,
            buffers,
            env=recorded_env,
            observation_space=env.observation_space,
            action_space=env.action_space,
            algorithm_name=algorithm_name,
            description=description,
            **kwargs,
        )


def _make_env(env_id: str) -> gym.Env:
    """``gym.make``, registering gymnasium-robotics' envs (Fetch, PointMaze) first when ``env_id`` is not registered."""
    import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)

    if env_id not in gym.registry:
        try:
            import gymnasium_robotics
        except ImportError:
            pass
        else:
            gym.register_envs(gymnasium_robotics)
    return gym.make(env_id)


def _scripted_policy(env_id: str) -> Any:
    from sb3_gcsl.envs import scripted

    policies = {
        "GoalFourRooms-v0": scripted.FourRoomsScriptedPolicy,
        "GoalPusher-v0": scripted.PusherScriptedPolicy,
        "FetchReach-v4": scripted.FetchReachScriptedPolicy,
    }
    if env_id not in policies:
        raise ValueError(
            f"No scripted expert for {env_id} (there are for {list(policies)}); pass --expert MODEL.zip (a trained GCSL "
            "model), or --kinds random."
        )
    return policies[env_id]()


def main(argv: Sequence[str] | None = None) -> None:
    """
    Write expert, noisy-expert and random datasets for the paper's envs: ``gcsl/<env name>/<kind>-v0``.

    :param argv: command line arguments (default: ``sys.argv``)
    """
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--env", nargs="+", default=["GoalFourRooms-v0", "GoalPusher-v0"], help="registered goal env ids")
    parser.add_argument("--episodes", type=int, default=200, help="episodes per dataset")
    parser.add_argument("--kinds", nargs="+", default=["expert", "noisy-expert"], choices=["expert", "noisy-expert", "random"])
    parser.add_argument("--noise", type=float, default=0.3, help="action noise of noisy-expert (see rollout_episodes)")
    parser.add_argument("--expert", default=None, help="a GCSL model (.zip) as the expert instead of the scripted one")
    parser.add_argument("--prefix", default="gcsl", help="namespace of the dataset ids")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--overwrite", action="store_true", help="delete datasets of the same id first")
    parser.add_argument("--datasets-path", default=None, help="folder of the datasets (sets MINARI_DATASETS_PATH)")
    args = parser.parse_args(argv)
    if args.datasets_path is not None:
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(args.datasets_path)
    minari = _import_minari()
    for env_id in args.env:
        if args.expert is not None:
            from sb3_gcsl.gcsl import GCSL

            expert = GCSL.load(args.expert, device="cpu")
        elif set(args.kinds) - {"random"}:
            expert = _scripted_policy(env_id)
        for kind in args.kinds:
            dataset_id = f"{args.prefix}/{env_id.split('-v')[0]}/{kind}-v0"
            if args.overwrite and dataset_id in minari.list_local_datasets():
                minari.delete_dataset(dataset_id)
            noise = args.noise if kind == "noisy-expert" else 0.0
            dataset = record_dataset(
                env_id, None if kind == "random" else expert, args.episodes, dataset_id, noise=noise, seed=args.seed
            )
            print(f"{dataset_id}: {dataset.total_episodes} episodes, {dataset.total_steps} steps")


if __name__ == "__main__":
    main()
