"""
Saving without losing the previous file (write beside it, then rename over it), and checking model and replay buffer
files before they are loaded.
"""

import contextlib
import io
import json
import os
import pathlib
import pickle
import tempfile
import zipfile
from collections.abc import Iterator

from gymnasium import spaces
from stable_baselines3.common.save_util import load_from_pkl

from sb3_gcsl.buffers import GCSLReplayBuffer


@contextlib.contextmanager
def atomic_destination(
    path: str | pathlib.Path | io.BufferedIOBase, suffix: str
) -> Iterator[str | pathlib.Path | io.BufferedIOBase]:
    """
    Where to write a file that must replace ``path`` all at once: a temporary file in the same folder, renamed over
    ``path`` when the ``with`` block ends without an error (``os.replace`` is atomic on POSIX and Windows), deleted when
    it raises. An interrupted save (a kill, a full disk) thus leaves the previous file intact, at worst with a hidden
    ``.<name>.*.tmp.<suffix>`` file beside it. File-like objects, and a path that is a folder (SB3 then saves beside
    it), are passed through as they are.

    :param path: the destination, as given to SB3's ``save`` / ``save_replay_buffer``
    :param suffix: the suffix SB3 adds to a path without one (``"zip"``, ``"pkl"``)
    :return: the path to write to (its name ends in ``.<suffix>``, so SB3 adds nothing)
    """
    if not isinstance(path, (str, os.PathLike)) or pathlib.Path(path).is_dir():
        yield path
        return
    final = pathlib.Path(path)
    if final.suffix == "":
        final = final.with_name(f"{final.name}.{suffix}")
    final.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{final.name}.", suffix=f".tmp.{suffix}", dir=final.parent)
    os.close(descriptor)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(temporary, 0o666 & ~umask)  # the permissions of a file opened for writing, not mkstemp's 0o600
    try:
        yield pathlib.Path(temporary)
        os.replace(temporary, final)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temporary)
        raise


def check_model_file(path: str | pathlib.Path | io.BufferedIOBase) -> None:
    """
    Raise a ``FileNotFoundError`` / ``ValueError`` unless ``path`` (or ``path`` + ".zip", as SB3 tries) is an intact
    zip archive written by ``GCSL.save``. Only the JSON of the ``data`` entry is parsed: nothing is unpickled.

    :param path: path or file-like object given to ``GCSL.load`` (a file-like object is read, then rewound)
    """
    source: pathlib.Path | io.BufferedIOBase = path if isinstance(path, io.BufferedIOBase) else pathlib.Path(path)
    if isinstance(source, pathlib.Path) and not source.exists():
        source = pathlib.Path(f"{path}.zip")
        if not source.is_file():
            raise FileNotFoundError(f"No GCSL model file at {path} (nor at {source}).")
    start = source.tell() if isinstance(source, io.BufferedIOBase) else 0
    try:
        with zipfile.ZipFile(source) as archive:
            damaged = archive.testzip()
            names = archive.namelist()
            data = json.loads(archive.read("data")) if "data" in names else {}
    except (zipfile.BadZipFile, EOFError, ValueError) as error:  # ValueError: also invalid JSON or text
        raise ValueError(
            f"{path} is not a model saved by GCSL.save: not a valid zip archive ({error}). It may be truncated "
            "(an interrupted save or copy) or another kind of file."
        ) from error
    finally:
        if isinstance(source, io.BufferedIOBase):
            source.seek(start)
    if damaged is not None or "data" not in names or "policy.pth" not in names:
        raise ValueError(
            f"{path} is a damaged model archive (bad or missing entry: {damaged or 'data / policy.pth'}); it may be "
            "truncated. Load an intact copy, or an earlier checkpoint."
        )
    if "random_exploration_steps" not in data:
        policy_module = data.get("policy_class", {}).get("__module__", "an unknown module")
        raise ValueError(
            f"{path} was not saved by GCSL: its policy comes from {policy_module}. Load it with the algorithm "
            "that saved it (e.g. stable_baselines3.TD3.load or PPO.load)."
        )


def load_gcsl_replay_buffer(
    path: str | pathlib.Path | io.BufferedIOBase,
    n_envs: int,
    observation_space: spaces.Space,
    action_space: spaces.Space,
    verbose: int = 0,
) -> GCSLReplayBuffer:
    """
    Read a replay buffer saved by ``GCSL.save_replay_buffer``, checking that it is one and that it fits the model.

    :param path: path (``.pkl`` may be left out) or file-like object to load from
    :param n_envs: the model's number of envs
    :param observation_space: the model's observation space
    :param action_space: the model's action space
    :param verbose: SB3's verbosity of ``load_from_pkl``
    :return: the replay buffer, its env and device not set yet
    """
    try:
        replay_buffer = load_from_pkl(path, verbose)
    except (pickle.UnpicklingError, EOFError) as error:
        raise ValueError(
            f"{path} is not a replay buffer saved by save_replay_buffer (it may be truncated): {error}"
        ) from error
    if not isinstance(replay_buffer, GCSLReplayBuffer):
        raise TypeError(f"{path} holds a {type(replay_buffer).__name__}, not a GCSLReplayBuffer saved by GCSL.")
    if replay_buffer.n_envs != n_envs:
        raise ValueError(
            f"The replay buffer in {path} holds episodes of {replay_buffer.n_envs} env(s), but the model runs "
            f"{n_envs}: load it into a model with {replay_buffer.n_envs} env(s)."
        )
    if (replay_buffer.observation_space, replay_buffer.action_space) != (observation_space, action_space):
        raise ValueError(
            f"The replay buffer in {path} was saved with observation space {replay_buffer.observation_space} and "
            f"action space {replay_buffer.action_space}, but the model has {observation_space} and {action_space}."
        )
    return replay_buffer
