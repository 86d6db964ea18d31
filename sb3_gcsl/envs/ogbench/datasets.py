"""OGBench's ``.npz`` datasets (its non-compact and compact layouts) as episodes for ``GCSL.add_demonstrations``."""

import os
import pathlib
import warnings
import zipfile
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

# ogbench.utils.DEFAULT_DATASET_DIR, where ogbench.download_datasets writes
DEFAULT_DATASET_DIR = "~/.ogbench/data"


def _dataset_file(name_or_path: str | os.PathLike, dataset_dir: str | os.PathLike) -> pathlib.Path:
    """
    :param name_or_path: a path to an ``.npz`` file or a dataset name
    :param dataset_dir: where dataset names are looked up
    :return: the dataset file
    """
    text = os.fspath(name_or_path)
    path = pathlib.Path(text).expanduser()
    if path.suffix == ".npz" or os.sep in text or path.exists():
        if not path.is_file():
            raise FileNotFoundError(f"No OGBench dataset file at {path}.")
        return path
    path = pathlib.Path(dataset_dir).expanduser() / f"{text}.npz"
    if not path.is_file():
        raise FileNotFoundError(
            f"The OGBench dataset {text!r} is not in {path.parent} (no {path.name}). With internet, download it with "
            f"ogbench.download_datasets([{text!r}]); without, regenerate it with OGBench's procedure: "
            f"python -m sb3_gcsl.envs.ogbench generate {text} --out {path}"
        )
    return path


def _read_npz(path: pathlib.Path) -> dict[str, np.ndarray]:
    """
    :param path: an ``.npz`` file
    :return: its arrays (nothing is unpickled)
    """
    try:
        with np.load(path, allow_pickle=False) as file:
            return {key: file[key] for key in file.files}
    except (zipfile.BadZipFile, ValueError, OSError) as error:
        raise ValueError(f"{path} is not a readable .npz file of arrays ({error}).") from error


def _episode_bounds(data: dict[str, np.ndarray], path: pathlib.Path) -> tuple[np.ndarray, np.ndarray, bool]:
    """
    Check an OGBench dataset's layout and find its episodes.

    :param data: the arrays of the file
    :param path: the file (for messages)
    :return: first and last row of each episode, and whether rows are transitions (with ``next_observations``)
    """
    missing = [key for key in ("observations", "actions") if key not in data]
    if "terminals" not in data and "valids" not in data:
        missing.append("terminals")
    if missing:
        raise ValueError(
            f"{path} is not an OGBench dataset: it lacks {missing} (it has {sorted(data)}). An OGBench .npz holds "
            "observations (N, obs_dim), actions (N, act_dim) and terminals (N,), True on each episode's last row."
        )
    observations, actions = data["observations"], data["actions"]
    if observations.ndim != 2 or actions.ndim != 2:
        raise ValueError(
            f"{path}: observations {observations.shape} and actions {actions.shape} must be 2-d arrays (rows, dim)."
        )
    rows = len(observations)
    for key in ("actions", "terminals", "valids", "next_observations"):
        if key in data and len(data[key]) != rows:
            raise ValueError(
                f"{path}: {key} has {len(data[key])} rows, observations {rows}: the arrays must have one row each."
            )
    transitions = "next_observations" in data
    if transitions and data["next_observations"].shape != observations.shape:
        raise ValueError(f"{path}: next_observations {data['next_observations'].shape}, observations {observations.shape}.")
    # Compact layout (ogbench.load_dataset(compact_dataset=True)): valids is 0 on each episode's last row
    ends = np.asarray(data["valids"]) == 0 if "valids" in data and not transitions else np.asarray(data["terminals"]) != 0
    ends = ends.reshape(-1)
    if rows == 0 or not ends.any():
        raise ValueError(
            f"{path} has no episode end: its {'valids are never 0' if 'valids' in data else 'terminals are all False'} "
            f"({rows} rows). OGBench marks each episode's last row in terminals."
        )
    if not ends[-1]:
        raise ValueError(f"{path}: the last row does not end an episode (terminals[-1] is False): is the file truncated?")
    last = np.flatnonzero(ends)
    first = np.concatenate(([0], last[:-1] + 1))
    return first, last, transitions


def _check_dataset_spaces(obs_dim: int, act_dim: int, env: gym.Env | spaces.Space | None, path: pathlib.Path) -> None:
    """
    Raise unless the dataset's observation and action sizes fit the env's (or the observation space's).

    :param obs_dim: observation size of the dataset
    :param act_dim: action size of the dataset
    :param env: an env, an observation space or None
    :param path: the dataset file (for messages)
    """
    if env is None:
        return
    if isinstance(env, (gym.Env, gym.Wrapper)):
        observation_space, action_space = env.observation_space, env.action_space
    elif isinstance(env, spaces.Space):
        observation_space, action_space = env, None
    else:
        raise TypeError(f"env must be a gymnasium env, an observation space or None, got {type(env).__name__}.")
    if isinstance(observation_space, spaces.Dict):
        boxes = {
            key: space
            for key, space in observation_space.spaces.items()
            if key in ("observation", "achieved_goal", "desired_goal")
        }
        if "observation" not in boxes:
            raise ValueError(f"The observation space {observation_space} has no 'observation' entry for the dataset's states.")
    else:
        boxes = {"observation": observation_space}
    for key, space in boxes.items():
        if space.shape != (obs_dim,):
            raise ValueError(
                f"The dataset {path.name} has {obs_dim}-d observations (and goals), but the space's {key} has shape "
                f"{space.shape}: load the dataset of this env (same OGBench env id) or make the env of this dataset."
            )
    if action_space is not None and action_space.shape != (act_dim,):
        raise ValueError(
            f"The dataset {path.name} has {act_dim}-d actions, but the env's action space is {action_space}: load the "
            "dataset of this env (same OGBench env id) or make the env of this dataset."
        )


def load_ogbench_dataset(
    name_or_path: str | os.PathLike,
    env: gym.Env | spaces.Space | None = None,
    max_episodes: int | None = None,
    dataset_dir: str | os.PathLike = DEFAULT_DATASET_DIR,
) -> list[dict[str, Any]]:
    """
    Read an OGBench ``.npz`` dataset as episodes for ``GCSL.add_demonstrations``.

    OGBench's files hold ``observations`` (N, obs_dim), ``actions`` (N, act_dim) and ``terminals`` (N,), True on each
    episode's last row, whose action has no next observation: an episode of ``rows`` rows gives ``rows - 1``
    transitions. The layouts of ``ogbench.load_dataset`` saved back are read too: compact (``valids``, 0 on each
    episode's last row) and regular (``next_observations``, one transition per row, ``terminals`` on the last one).

    Each episode is ``{"observations": {"observation": (T + 1, obs_dim), "achieved_goal": the same array,
    "desired_goal": (T + 1, obs_dim)}, "actions": (T, act_dim)}`` (the file's dtypes, float32). The datasets have no
    commanded goals: ``desired_goal`` is the episode's final observation (its final achieved goal) on every row. GCSL
    relabels goals with future observations anyway.

    :param name_or_path: a path to an ``.npz`` file, or a dataset name (``pointmaze-medium-navigate-v0``) looked up in
        ``dataset_dir``
    :param env: if given, an env (``make_ogbench_env(...)``) or an observation space whose sizes the dataset must have
    :param max_episodes: read only the first episodes (None: all)
    :param dataset_dir: where dataset names are looked up (OGBench's default download folder)
    :return: the episodes
    """
    if max_episodes is not None and (
        not isinstance(max_episodes, (int, np.integer)) or isinstance(max_episodes, bool) or max_episodes < 1
    ):
        raise ValueError(f"max_episodes must be None or an int >= 1, got {max_episodes!r}.")
    path = _dataset_file(name_or_path, dataset_dir)
    data = _read_npz(path)
    first, last, transitions = _episode_bounds(data, path)
    observations, actions = data["observations"], data["actions"]
    _check_dataset_spaces(observations.shape[1], actions.shape[1], env, path)
    episodes, skipped = [], 0
    for start, end in zip(first, last, strict=True):
        if max_episodes is not None and len(episodes) == max_episodes:
            break
        if transitions:
            states = np.concatenate((observations[start : end + 1], data["next_observations"][end : end + 1]))
            episode_actions = actions[start : end + 1]
        else:
            states, episode_actions = observations[start : end + 1], actions[start:end]
        if len(episode_actions) == 0:
            skipped += 1
            continue
        goals = np.repeat(states[-1:], len(states), axis=0)
        episodes.append(
            {
                "observations": {"observation": states, "achieved_goal": states, "desired_goal": goals},
                "actions": episode_actions,
            }
        )
    if skipped:
        warnings.warn(f"{path.name}: skipped {skipped} one-row episodes (no transition).", stacklevel=2)
    return episodes
