"""
OGBench (Park et al., ICLR 2025, "OGBench: Benchmarking Offline Goal-Conditioned RL") for GCSL: its state-based tasks as
goal envs, its ``.npz`` datasets as episodes for ``GCSL.add_demonstrations``, its evaluation protocol, and a generator
that rebuilds its datasets offline with the package's own oracles, following its ``data_gen_scripts``.

The ``ogbench`` package is optional (``pip install "sb3-gcsl[ogbench]"``): this module imports it only when a function
needs it.

Goals. OGBench conditions its agents (e.g. GCBC) on a goal *observation*: ``info["goal"]`` of ``reset``, a full
observation of the goal state. ``OGBenchGoalEnv`` keeps that choice for every family: ``observation`` and
``achieved_goal`` are both OGBench's observation and ``desired_goal`` is the goal observation, so GCSL's relabeled goals
(future observations) are what the evaluation commands. ``compute_reward`` reads, out of the two full observations,
what OGBench's success test looks at:

- maze families (``pointmaze``, ``antmaze``, ``humanoidmaze``): the agent's x-y (the first two entries) within the
  env's goal tolerance (``env.unwrapped._goal_tol``: 1.0 for the point mass, 0.5 for the ant and the humanoid);
  ``antsoccer``: the ball's x-y within the same tolerance
- ``cube-*``: every cube within 0.04 m of its goal position (positions decoded from the observation)
- ``scene``: the cube as above, every button in its goal state, the drawer and the window within 0.04 of their goal
  positions
- ``puzzle-*``: every button in its goal state (the one-hot button states of the observation)

For the mazes this is OGBench's test exactly (the goal observation holds the goal x-y), with OGBench's default
``success_timing="post"`` (success of the state after the step) and except on a teleport maze's step that teleports the
agent (OGBench tests success before it). For the manipulation families
OGBench compares the objects with its internal targets, while the goal observation shows them after the two (``puzzle``:
five) settling steps OGBench takes to render it: the cube, drawer and window positions of the goal observation may
differ from the targets by these steps' drift (far below the 0.04 tolerance), so ``compute_reward`` can disagree with
``info["success"]`` only at the tolerance's edge. ``info["is_success"]`` is always OGBench's ``info["success"]``.

Registered ids (on import, so that the RL Zoo can use ``--gym-packages sb3_gcsl.envs.ogbench``): ``OGBench-<env id>``
for the state-based goal-conditioned envs of ``OGBENCH_ENV_STEPS``, e.g. ``OGBench-pointmaze-medium-v0``,
``OGBench-antmaze-large-v0``, ``OGBench-cube-single-v0``, ``OGBench-scene-v0``, ``OGBench-puzzle-3x3-v0``, each with
OGBench's time limit. ``gym.make("OGBench-pointmaze-medium-v0", terminate_at_goal=False)`` passes keyword arguments to
OGBench's env.

Command line (no internet needed)::

    python -m sb3_gcsl.envs.ogbench generate pointmaze-medium-navigate-v0 --out data/pointmaze-medium-navigate-v0.npz
"""

import argparse
import contextlib
import copy
import os
import pathlib
import time
import warnings
import zipfile
from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import register

from sb3_gcsl.common.validation import non_negative_float, non_negative_int, positive_int

__all__ = [
    "OGBENCH_ENV_STEPS",
    "DatasetRecipe",
    "OGBenchGoalEnv",
    "dataset_recipe",
    "evaluate_ogbench",
    "generate_dataset",
    "load_ogbench_dataset",
    "make_ogbench_env",
    "ogbench_env_id",
]

INSTALL_HINT = 'pip install "sb3-gcsl[ogbench]"'
# ogbench.utils.DEFAULT_DATASET_DIR, where ogbench.download_datasets writes
DEFAULT_DATASET_DIR = "~/.ogbench/data"
REGISTERED_PREFIX = "OGBench-"
# The dataset kinds of OGBench's dataset names, e.g. pointmaze-medium-navigate-v0 for the env pointmaze-medium-v0
DATASET_KINDS = ("navigate", "stitch", "explore", "play", "noisy")

# OGBench 1.2's state-based goal-conditioned envs and their registered time limits (max_episode_steps)
OGBENCH_ENV_STEPS: dict[str, int] = {
    "pointmaze-medium-v0": 1000,
    "pointmaze-large-v0": 1000,
    "pointmaze-giant-v0": 1000,
    "pointmaze-teleport-v0": 1000,
    "antmaze-medium-v0": 1000,
    "antmaze-large-v0": 1000,
    "antmaze-giant-v0": 1000,
    "antmaze-teleport-v0": 1000,
    "humanoidmaze-medium-v0": 2000,
    "humanoidmaze-large-v0": 2000,
    "humanoidmaze-giant-v0": 4000,
    "humanoidmaze-teleport-v0": 2000,
    "antsoccer-arena-v0": 1000,
    "antsoccer-medium-v0": 1000,
    "cube-single-v0": 200,
    "cube-double-v0": 500,
    "cube-triple-v0": 1000,
    "cube-quadruple-v0": 1000,
    "cube-octuple-v0": 1500,
    "scene-v0": 750,
    "puzzle-3x3-v0": 500,
    "puzzle-4x4-v0": 500,
    "puzzle-4x5-v0": 1000,
    "puzzle-4x6-v0": 1000,
}

# The observation layout of OGBench's manipulation envs (ogbench/manipspace/envs/*_env.py, compute_observation):
# 19 proprioceptive entries, then 9 per cube (position, scaled about XYZ_CENTER, quaternion, cos and sin of the yaw),
# then per button its one-hot state, position and velocity, then (scene) drawer and window positions and velocities
PROPRIO_DIM = 19
CUBE_DIM = 9
XYZ_CENTER = np.array([0.425, 0.0, 0.0])
XYZ_SCALER = 10.0
DRAWER_SCALER = 18.0
WINDOW_SCALER = 15.0
# OGBench's success tolerance for cube positions (m), drawer and window positions (its _compute_successes)
OBJECT_TOLERANCE = 0.04


def _import_ogbench() -> Any:
    """
    :return: the ``ogbench`` module (importing it registers OGBench's gym ids)
    """
    try:
        import ogbench
    except ImportError as error:
        raise ImportError(f"OGBench envs and datasets need the ogbench package: {INSTALL_HINT}") from error
    return ogbench


@contextlib.contextmanager
def _seeded_global_numpy(seed: int | None) -> Iterator[None]:
    """
    Seed NumPy's global RNG for the block, then give the caller's state back. OGBench draws evaluation tasks, start and
    goal noise and its oracles' noise from ``np.random``, not from the env's seeded RNG.

    :param seed: the seed; None leaves the global RNG alone
    """
    if seed is None:
        yield
        return
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


# ----------------------------------------------------------------------------------------------------------------------
# Goal envs


def ogbench_env_id(name: str) -> str:
    """
    The OGBench env id of an env id, an ``OGBench-`` id or a dataset name (``pointmaze-medium-navigate-v0`` ->
    ``pointmaze-medium-v0``, as ``ogbench.make_env_and_datasets`` strips the dataset kind).

    :param name: an OGBench env id, dataset name, or an id registered here (``OGBench-<env id>``)
    :return: the env id, checked against ``OGBENCH_ENV_STEPS``
    """
    if not isinstance(name, str):
        raise TypeError(f"An OGBench env or dataset name must be a str, got {name!r}.")
    env_id = name.removeprefix(REGISTERED_PREFIX)
    parts = env_id.split("-")
    if "singletask" in parts or "oraclerep" in parts:
        raise ValueError(
            f"{name!r} is one of OGBench's single-task or oracle-representation variants; sb3_gcsl supports its "
            "goal-conditioned tasks only: use e.g. 'pointmaze-medium-v0' or 'pointmaze-medium-navigate-v0'."
        )
    if len(parts) >= 3 and parts[-2] in DATASET_KINDS:
        env_id = "-".join(parts[:-2] + parts[-1:])
    if env_id not in OGBENCH_ENV_STEPS:
        reason = (
            "pixel observations are not supported (state-based envs only)"
            if env_id.startswith("visual-") or env_id.startswith("powderworld")
            else "not a known state-based OGBench goal-conditioned env"
        )
        raise ValueError(f"{name!r}: {reason}. Known env ids: {', '.join(OGBENCH_ENV_STEPS)}.")
    return env_id


class _MazeGoalTest:
    """
    OGBench's maze success test on observations: the agent's (or the ball's) x-y within the goal tolerance.

    :param family: ``"pointmaze"``, ``"antmaze"``, ``"humanoidmaze"`` or ``"antsoccer"``
    :param xy_index: index of the x entry (the y entry follows)
    :param tolerance: the env's goal tolerance
    """

    def __init__(self, family: str, xy_index: int, tolerance: float) -> None:
        self.family = family
        self.xy_index = xy_index
        self.tolerance = tolerance

    def distance(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: x-y distances, shape (...)
        """
        xy = slice(self.xy_index, self.xy_index + 2)
        return np.linalg.norm(achieved[..., xy] - desired[..., xy], axis=-1)

    def success(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: successes, shape (...)
        """
        return self.distance(achieved, desired) <= self.tolerance


class _ManipSpaceGoalTest:
    """
    OGBench's manipulation success test on observations (``_compute_successes`` of its cube, scene and puzzle envs).

    :param family: ``"cube"``, ``"scene"`` or ``"puzzle"``
    :param n_cubes: number of cubes
    :param n_buttons: number of buttons
    :param n_button_states: number of states of a button
    """

    def __init__(self, family: str, n_cubes: int, n_buttons: int, n_button_states: int) -> None:
        self.family = family
        self.n_cubes = n_cubes
        self.n_buttons = n_buttons
        self.n_button_states = n_button_states
        self.cube_index = PROPRIO_DIM + CUBE_DIM * np.arange(n_cubes)[:, None] + np.arange(3)
        button_start = PROPRIO_DIM + CUBE_DIM * n_cubes
        self.button_index = button_start + (n_button_states + 2) * np.arange(n_buttons)[:, None] + np.arange(n_button_states)
        self.drawer_index = button_start + (n_button_states + 2) * n_buttons
        self.window_index = self.drawer_index + 2
        self.obs_dim = self.drawer_index + (4 if family == "scene" else 0)

    def cube_positions(self, obs: np.ndarray) -> np.ndarray:
        """
        :param obs: observations, shape (..., obs_dim)
        :return: the cubes' positions in metres, shape (..., n_cubes, 3)
        """
        return obs[..., self.cube_index] / XYZ_SCALER + XYZ_CENTER

    def button_states(self, obs: np.ndarray) -> np.ndarray:
        """
        :param obs: observations, shape (..., obs_dim)
        :return: the buttons' states, shape (..., n_buttons)
        """
        return np.argmax(obs[..., self.button_index], axis=-1)

    def cube_errors(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: the distance of each cube to its goal position (m), shape (..., n_cubes)
        """
        return np.linalg.norm(self.cube_positions(achieved) - self.cube_positions(desired), axis=-1)

    def unmet(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: the number of objects (cubes, buttons, drawer, window) not at their goal, shape (...)
        """
        unmet = (self.cube_errors(achieved, desired) > OBJECT_TOLERANCE).sum(axis=-1)
        unmet = unmet + (self.button_states(achieved) != self.button_states(desired)).sum(axis=-1)
        if self.family == "scene":
            for index, scaler in ((self.drawer_index, DRAWER_SCALER), (self.window_index, WINDOW_SCALER)):
                unmet = unmet + (np.abs(achieved[..., index] - desired[..., index]) / scaler > OBJECT_TOLERANCE)
        return unmet

    def success(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: successes, shape (...)
        """
        return self.unmet(achieved, desired) == 0

    def distance(self, achieved: np.ndarray, desired: np.ndarray) -> np.ndarray:
        """
        :param achieved: observations, shape (..., obs_dim)
        :param desired: goal observations, same shape
        :return: ``cube``: the largest cube distance to its goal (m); else the number of objects not at their goal
        """
        if self.family == "cube":
            return self.cube_errors(achieved, desired).max(axis=-1)
        return self.unmet(achieved, desired).astype(np.float64)


def _goal_test(unwrapped: gym.Env, obs_dim: int) -> _MazeGoalTest | _ManipSpaceGoalTest:
    """
    :param unwrapped: an unwrapped OGBench env (state observations)
    :param obs_dim: its observation size
    :return: its success test on observations
    """
    from ogbench.locomaze.ant import AntEnv
    from ogbench.locomaze.humanoid import HumanoidEnv
    from ogbench.manipspace.envs.cube_env import CubeEnv
    from ogbench.manipspace.envs.puzzle_env import PuzzleEnv
    from ogbench.manipspace.envs.scene_env import SceneEnv

    if getattr(unwrapped, "_ob_type", "states") != "states" or getattr(unwrapped, "_use_oracle_rep", False):
        raise ValueError(
            f"{type(unwrapped).__name__} has pixel observations or oracle goal representations: OGBenchGoalEnv takes "
            "state-based OGBench envs with goal observations (ob_type='states', use_oracle_rep=False)."
        )
    if hasattr(unwrapped, "maze_map"):
        if hasattr(unwrapped, "get_agent_ball_xy"):
            # Ant soccer: the observation is the qpos then the qvel of the ant and the ball, whose x-y are qpos[-7:-5]
            nq = unwrapped.model.nq
            if obs_dim != nq + unwrapped.model.nv:
                raise ValueError(f"Unexpected ant soccer observation size {obs_dim} (expected qpos + qvel).")
            return _MazeGoalTest("antsoccer", nq - 7, float(unwrapped._goal_tol))
        family = (
            "humanoidmaze"
            if isinstance(unwrapped, HumanoidEnv)
            else "antmaze"
            if isinstance(unwrapped, AntEnv)
            else "pointmaze"
        )
        return _MazeGoalTest(family, 0, float(unwrapped._goal_tol))
    for env_class, family in ((CubeEnv, "cube"), (SceneEnv, "scene"), (PuzzleEnv, "puzzle")):
        if isinstance(unwrapped, env_class):
            test = _ManipSpaceGoalTest(
                family,
                getattr(unwrapped, "_num_cubes", 0),
                getattr(unwrapped, "_num_buttons", 0),
                getattr(unwrapped, "_num_button_states", 2),
            )
            if test.obs_dim != obs_dim:
                raise ValueError(
                    f"{type(unwrapped).__name__} observations have {obs_dim} entries, where the layout of OGBench 1.2 "
                    f"has {test.obs_dim}: this ogbench version is not supported ({INSTALL_HINT} installs one that is)."
                )
            return test
    raise ValueError(
        f"{type(unwrapped).__name__} is not an OGBench env that OGBenchGoalEnv knows the success test of (maze, ant "
        "soccer, cube, scene or puzzle)."
    )


class OGBenchGoalEnv(gym.Wrapper[dict[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray], gym.utils.RecordConstructorArgs):
    """
    An OGBench env as a goal env: a ``Dict`` observation with ``observation`` (OGBench's observation),
    ``achieved_goal`` (the same observation) and ``desired_goal`` (the task's goal observation, ``info["goal"]`` of
    ``reset``), a vectorised ``compute_reward`` (0 where OGBench's success test holds, else -1; see the module
    docstring for the test of each family), and ``info["is_success"]`` (OGBench's ``info["success"]``) and
    ``info["distance"]`` (maze families: x-y distance; cubes: largest cube distance in metres; scene and puzzle:
    number of objects not at their goal) at every step; at reset (where OGBench reports no success) both come from
    this wrapper's success test. The step reward is 0 on OGBench's success, else -1.

    Episodes end as OGBench's do: at the goal where ``terminate_at_goal=True`` (its default) and at the time limit of
    the wrapped env (``spec.max_episode_steps`` shows through this wrapper). ``reset(options=dict(task_id=k))`` (k = 1 to
    ``env.unwrapped.num_tasks``) sets one of OGBench's evaluation tasks, ``options=dict(task_info=...)`` a custom one;
    without options OGBench samples a task. OGBench draws the task and the start and goal noise from NumPy's global RNG
    (``np.random.seed``), not from ``reset(seed=...)``.

    :param env: a state-based OGBench env in its task mode (e.g. ``gym.make("pointmaze-medium-v0")``)
    """

    def __init__(self, env: gym.Env) -> None:
        gym.utils.RecordConstructorArgs.__init__(self)
        gym.Wrapper.__init__(self, env)
        box = env.observation_space
        if not isinstance(box, spaces.Box) or len(box.shape) != 1:
            raise ValueError(f"OGBenchGoalEnv needs an OGBench env with a 1-d Box observation space, got {box}.")
        self._goal_test = _goal_test(env.unwrapped, box.shape[0])
        self.family = self._goal_test.family
        self.observation_space = spaces.Dict(
            {"observation": box, "achieved_goal": copy.deepcopy(box), "desired_goal": copy.deepcopy(box)}
        )
        self._goal_dtype = box.dtype
        self._goal: np.ndarray | None = None

    def _observation(self, obs: np.ndarray) -> dict[str, np.ndarray]:
        """
        :param obs: OGBench's observation
        :return: the goal env's observation
        """
        if self._goal is None:
            raise gym.error.ResetNeeded("Call reset before step: the goal is set at reset.")
        obs = np.asarray(obs, dtype=self._goal_dtype)
        return {"observation": obs, "achieved_goal": obs.copy(), "desired_goal": self._goal.copy()}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """
        :param seed: seed of the env's RNG
        :param options: OGBench's reset options, e.g. ``dict(task_id=k)``
        :return: the first observation and the reset info
        """
        obs, info = self.env.reset(seed=seed, options=options)
        if info.get("goal") is None:
            raise ValueError(
                "The OGBench env returned no goal observation (info['goal']) at reset: OGBenchGoalEnv needs its task mode "
                "(not mode='data_collection')."
            )
        self._goal = np.array(info["goal"], dtype=self._goal_dtype)
        dict_obs = self._observation(obs)
        info["is_success"] = bool(self.compute_success(dict_obs["achieved_goal"], self._goal))
        info["distance"] = float(self.goal_distance(dict_obs["achieved_goal"], self._goal))
        return dict_obs, info

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], SupportsFloat, bool, bool, dict[str, Any]]:
        """
        :param action: the action
        :return: observation, reward (0 on OGBench's success, else -1), terminated, truncated, info
        """
        obs, _, terminated, truncated, info = self.env.step(action)
        dict_obs = self._observation(obs)
        info["is_success"] = bool(info["success"])
        info["distance"] = float(self.goal_distance(dict_obs["achieved_goal"], dict_obs["desired_goal"]))
        return dict_obs, 0.0 if info["is_success"] else -1.0, terminated, truncated, info

    def compute_success(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """
        OGBench's success test of this family, on observations.

        :param achieved_goal: achieved goals (observations), shape (obs_dim,) or (batch, obs_dim)
        :param desired_goal: desired goals (goal observations), same shape
        :return: successes, shape () or (batch,)
        """
        return self._goal_test.success(np.asarray(achieved_goal), np.asarray(desired_goal))

    def goal_distance(self, achieved_goal: np.ndarray, desired_goal: np.ndarray) -> np.ndarray:
        """
        The distance of ``info["distance"]`` (see the class docstring).

        :param achieved_goal: achieved goals (observations), shape (obs_dim,) or (batch, obs_dim)
        :param desired_goal: desired goals (goal observations), same shape
        :return: distances, shape () or (batch,)
        """
        return self._goal_test.distance(np.asarray(achieved_goal), np.asarray(desired_goal))

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any) -> np.ndarray:
        """
        Vectorised goal reward, as SB3's ``HerReplayBuffer`` calls it.

        :param achieved_goal: achieved goals, shape (obs_dim,) or (batch, obs_dim)
        :param desired_goal: desired goals, same shape
        :param info: step infos (unused)
        :return: 0 where OGBench's success test holds, else -1 (float32), shape () or (batch,)
        """
        return self.compute_success(achieved_goal, desired_goal).astype(np.float32) - 1.0


def make_ogbench_env(name: str, **kwargs: Any) -> OGBenchGoalEnv:
    """
    Make an OGBench env (with its time limit) as a goal env.

    :param name: an OGBench env id (``pointmaze-medium-v0``), a dataset name (``pointmaze-medium-navigate-v0``) or an
        id registered here (``OGBench-pointmaze-medium-v0``)
    :param kwargs: passed to ``gym.make`` (OGBench's env arguments such as ``terminate_at_goal``, or
        ``max_episode_steps``)
    :return: the goal env
    """
    env_id = ogbench_env_id(name)
    _import_ogbench()
    return OGBenchGoalEnv(gym.make(env_id, **kwargs))


def _make_registered_env(name: str, **kwargs: Any) -> OGBenchGoalEnv:
    """
    Entry point of the ``OGBench-<env id>`` ids: the goal env without a time limit, as ``gym.make`` adds the registered
    one (or the ``max_episode_steps`` it is given) around it.

    :param name: the OGBench env id
    :param kwargs: OGBench's env arguments
    :return: the goal env
    """
    env_id = ogbench_env_id(name)
    _import_ogbench()
    spec = copy.deepcopy(gym.spec(env_id))
    spec.max_episode_steps = None
    return OGBenchGoalEnv(gym.make(spec, **kwargs))


for _env_id, _max_episode_steps in OGBENCH_ENV_STEPS.items():
    if REGISTERED_PREFIX + _env_id not in gym.registry:  # python -m runs this module a second time, as __main__
        register(
            id=REGISTERED_PREFIX + _env_id,
            entry_point="sb3_gcsl.envs.ogbench:_make_registered_env",
            max_episode_steps=_max_episode_steps,
            kwargs={"name": _env_id},
        )


# ----------------------------------------------------------------------------------------------------------------------
# Datasets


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


# ----------------------------------------------------------------------------------------------------------------------
# Evaluation


def _run_episode(model: Any, env: OGBenchGoalEnv, obs: dict[str, np.ndarray]) -> bool:
    """
    One greedy episode from ``obs``, as OGBench's ``evaluate``: ``predict`` gets the recurrent ``state`` back and
    ``episode_start`` True on the first step (a horizon-conditioned GCSL policy counts its steps there).

    :param model: anything with SB3's ``predict``
    :param env: the env, just reset
    :param obs: the first observation
    :return: ``info["success"]`` of the last step
    """
    clip = isinstance(env.action_space, spaces.Box)
    state, episode_start, done, info = None, np.ones(1, dtype=bool), False, {}
    while not done:
        action, state = model.predict(obs, state=state, episode_start=episode_start, deterministic=True)
        if clip:
            action = np.clip(action, -1, 1)  # as OGBench's evaluate
        obs, _, terminated, truncated, info = env.step(action)
        episode_start = np.zeros(1, dtype=bool)
        done = terminated or truncated
    return bool(info["success"])


def evaluate_ogbench(
    model: Any,
    name: str,
    episodes_per_task: int = 50,
    task_ids: Sequence[int] | None = None,
    seed: int | None = 0,
) -> dict[str, float]:
    """
    OGBench's evaluation protocol (its ``impls/main.py`` and ``utils/evaluation.py``): for each evaluation task k,
    ``episodes_per_task`` episodes that start with ``reset(options=dict(task_id=k))`` and take greedy actions
    (``model.predict(obs, state, episode_start, deterministic=True)``, clipped to [-1, 1]); an episode ends at the goal
    (``terminate_at_goal=True``) or at the time limit, and succeeds where ``info["success"]`` of its last step is true.
    The overall success rate is the mean of the tasks' rates.

    The env is ``make_ogbench_env(name)``; its first reset gets ``seed``, and NumPy's global RNG, which OGBench draws
    start and goal noise from, is seeded with it for the evaluation (then restored).

    :param model: anything with SB3's ``predict(obs, state=None, episode_start=None, deterministic=True)``, e.g. a
        ``GCSL`` model trained on ``make_ogbench_env(name)``
    :param name: an OGBench env id or dataset name
    :param episodes_per_task: episodes per task (OGBench: 50)
    :param task_ids: the tasks to evaluate (None: all of them, 1 to 5)
    :param seed: seed of the env and of NumPy's global RNG (None: neither is seeded)
    :return: the success rate of each task (``"task1"``, ...) and their mean (``"overall"``)
    """
    if not isinstance(episodes_per_task, (int, np.integer)) or episodes_per_task < 1:
        raise ValueError(f"episodes_per_task must be an int >= 1, got {episodes_per_task!r}.")
    env = make_ogbench_env(name)
    try:
        num_tasks = env.unwrapped.num_tasks
        task_ids = list(range(1, num_tasks + 1)) if task_ids is None else list(task_ids)
        bad = [task_id for task_id in task_ids if not isinstance(task_id, (int, np.integer)) or not 1 <= task_id <= num_tasks]
        if not task_ids or bad:
            raise ValueError(f"task_ids must be task numbers from 1 to {num_tasks} for {name!r}, got {task_ids!r}.")
        results: dict[str, float] = {}
        with _seeded_global_numpy(seed):
            reset_seed = seed
            for task_id in task_ids:
                successes = []
                for _ in range(episodes_per_task):
                    obs, _ = env.reset(seed=reset_seed, options=dict(task_id=int(task_id)))
                    reset_seed = None
                    successes.append(_run_episode(model, env, obs))
                results[f"task{task_id}"] = float(np.mean(successes))
    finally:
        env.close()
    results["overall"] = float(np.mean([results[f"task{task_id}"] for task_id in task_ids]))
    return results


# ----------------------------------------------------------------------------------------------------------------------
# Dataset generation (OGBench's data_gen_scripts/generate_locomaze.py and generate_manipspace.py)

# Episodes of OGBench's published manipulation datasets (data_gen_scripts/commands.sh), for the play and noisy kinds
_MANIPSPACE_EPISODES = {
    "cube-single-v0": 1000,
    "cube-double-v0": 1000,
    "cube-triple-v0": 3000,
    "cube-quadruple-v0": 5000,
    "scene-v0": 1000,
    "puzzle-3x3-v0": 1000,
    "puzzle-4x4-v0": 1000,
    "puzzle-4x5-v0": 3000,
    "puzzle-4x6-v0": 5000,
}


@dataclass(frozen=True)
class DatasetRecipe:
    """
    How OGBench collected one of its datasets (``data_gen_scripts/commands.sh``).

    :param env_id: the env
    :param kind: ``"navigate"`` or ``"stitch"`` (point mazes), ``"play"`` or ``"noisy"`` (manipulation)
    :param num_episodes: number of episodes
    :param max_episode_steps: rows per episode (an episode of T rows has T - 1 transitions)
    :param noise: point mazes: standard deviation of the Gaussian action noise; ``play``: the plan oracles' noise;
        ``noisy``: the largest per-episode noise level of the Markov oracles
    :param p_random_action: probability of a uniformly random action at each step
    """

    env_id: str
    kind: str
    num_episodes: int
    max_episode_steps: int
    noise: float
    p_random_action: float = 0.0


def dataset_recipe(name: str) -> DatasetRecipe:
    """
    :param name: an OGBench dataset name, e.g. ``pointmaze-medium-navigate-v0`` or ``cube-single-play-v0``
    :return: how OGBench collected it
    """
    parts = name.split("-")
    kind = parts[-2] if len(parts) >= 3 else ""
    env_id = ogbench_env_id(name)
    if kind not in DATASET_KINDS:
        raise ValueError(
            f"{name!r} is not a dataset name: add the kind, e.g. {env_id[:-3]}-navigate-v0 or {env_id[:-3]}-play-v0."
        )
    if env_id.startswith("pointmaze-") and kind in ("navigate", "stitch"):
        if kind == "stitch":
            return DatasetRecipe(env_id, kind, 5000, 201, 0.5)
        giant = env_id == "pointmaze-giant-v0"
        return DatasetRecipe(env_id, kind, 500 if giant else 1000, 2001 if giant else 1001, 0.5)
    if env_id in _MANIPSPACE_EPISODES and kind in ("play", "noisy"):
        p_random_action = 0.0 if kind == "play" else 0.2 if env_id.startswith("puzzle") else 0.1
        return DatasetRecipe(env_id, kind, _MANIPSPACE_EPISODES[env_id], 1001, 0.1, p_random_action)
    if env_id.split("-")[0] in ("antmaze", "humanoidmaze", "antsoccer"):
        raise ValueError(
            f"{name!r}: OGBench collected it with its trained SAC locomotion experts, which the ogbench package does not "
            "ship, so it cannot be regenerated here. Point-maze (navigate, stitch) and manipulation (play, noisy) "
            "datasets can."
        )
    raise ValueError(
        f"{name!r} is not one of OGBench's published datasets that can be regenerated: pointmaze-*-navigate-v0, "
        f"pointmaze-*-stitch-v0, or play / noisy of {', '.join(_MANIPSPACE_EPISODES)}."
    )


def _maze_cells(maze_map: np.ndarray) -> tuple[list[tuple[int, int]], list[tuple[int, int]]]:
    """
    :param maze_map: OGBench's maze map (1: wall)
    :return: all free cells, and the free cells that are not corridor cells (OGBench's goal cells)
    """
    all_cells, vertex_cells = [], []
    for i in range(maze_map.shape[0]):
        for j in range(maze_map.shape[1]):
            if maze_map[i, j] != 0:
                continue
            all_cells.append((i, j))
            vertical = (
                maze_map[i - 1, j] == 0 and maze_map[i + 1, j] == 0 and maze_map[i, j - 1] == 1 and maze_map[i, j + 1] == 1
            )
            horizontal = (
                maze_map[i, j - 1] == 0 and maze_map[i, j + 1] == 0 and maze_map[i - 1, j] == 1 and maze_map[i + 1, j] == 1
            )
            if not (vertical or horizontal):
                vertex_cells.append((i, j))
    return all_cells, vertex_cells


def _cells_at_distance(maze_map: np.ndarray, start: tuple[int, int], steps: int) -> list[tuple[int, int]]:
    """
    :param maze_map: OGBench's maze map (1: wall)
    :param start: a free cell
    :param steps: the distance in moves between neighbouring free cells
    :return: the free cells exactly ``steps`` moves from ``start`` (breadth-first order)
    """
    distance = np.full(maze_map.shape, -1)
    distance[start] = 0
    queue, found = [start], []
    while queue:
        i, j = queue.pop(0)
        for di, dj in ((-1, 0), (0, -1), (1, 0), (0, 1)):
            ni, nj = i + di, j + dj
            if (
                0 <= ni < maze_map.shape[0]
                and 0 <= nj < maze_map.shape[1]
                and maze_map[ni, nj] == 0
                and distance[ni, nj] == -1
            ):
                distance[ni, nj] = distance[i, j] + 1
                queue.append((ni, nj))
                if distance[ni, nj] == steps:
                    found.append((ni, nj))
    return found


def _collect_maze(
    recipe: DatasetRecipe, num_episodes: int, max_episode_steps: int, noise: float, seed: int, verbose: int
) -> list[dict[str, list]]:
    """
    OGBench's point-maze collection (``generate_locomaze.py``): the agent starts in a uniformly random free cell, its
    goal is a random non-corridor cell (``stitch``: a cell 4 moves away); the action is the unit vector toward the BFS
    oracle's subgoal plus N(0, noise) noise, clipped to [-1, 1]; ``navigate`` sets a new random goal at each success.

    :return: the episodes' rows
    """
    env = gym.make(recipe.env_id, terminate_at_goal=False, max_episode_steps=max_episode_steps)
    unwrapped = env.unwrapped
    all_cells, vertex_cells = _maze_cells(unwrapped.maze_map)
    episodes = []
    for index in range(num_episodes):
        init_ij = all_cells[np.random.randint(len(all_cells))]
        if recipe.kind == "navigate":
            goal_ij = vertex_cells[np.random.randint(len(vertex_cells))]
        else:
            near = _cells_at_distance(unwrapped.maze_map, init_ij, 4)
            goal_ij = near[np.random.randint(len(near))] if near else init_ij
        ob, _ = env.reset(seed=seed if index == 0 else None, options=dict(task_info=dict(init_ij=init_ij, goal_ij=goal_ij)))
        rows, done = defaultdict(list), False
        while not done:
            xy = unwrapped.get_xy()
            subgoal_xy, _ = unwrapped.get_oracle_subgoal(xy, unwrapped.cur_goal_xy)
            direction = subgoal_xy - xy
            direction = direction / (np.linalg.norm(direction) + 1e-6)
            action = np.clip(direction + np.random.normal(0, noise, direction.shape), -1, 1)
            next_ob, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            if info["success"] and recipe.kind == "navigate":
                unwrapped.set_goal(vertex_cells[np.random.randint(len(vertex_cells))])
            _append_row(rows, ob, action, done, info)
            ob = next_ob
        episodes.append(rows)
        _report_progress(index, num_episodes, verbose)
    env.close()
    return episodes


def _manipspace_oracles(env: gym.Env, recipe: DatasetRecipe, noise: float) -> dict[str, Any]:
    """
    :param env: the manipulation env in its data-collection mode
    :param recipe: the dataset
    :param noise: the oracles' noise level
    :return: OGBench's oracle for each target task of the env (``generate_manipspace.py``)
    """
    from ogbench.manipspace.oracles.markov.button_markov import ButtonMarkovOracle
    from ogbench.manipspace.oracles.markov.cube_markov import CubeMarkovOracle
    from ogbench.manipspace.oracles.markov.drawer_markov import DrawerMarkovOracle
    from ogbench.manipspace.oracles.markov.window_markov import WindowMarkovOracle
    from ogbench.manipspace.oracles.plan.button_plan import ButtonPlanOracle
    from ogbench.manipspace.oracles.plan.cube_plan import CubePlanOracle
    from ogbench.manipspace.oracles.plan.drawer_plan import DrawerPlanOracle
    from ogbench.manipspace.oracles.plan.window_plan import WindowPlanOracle

    min_norm = 0.4  # OGBench's minimum action norm of the Markov oracles
    plan = dict(noise=noise, noise_smoothing=0.5)
    if recipe.env_id.startswith("cube"):
        if recipe.kind == "noisy":
            return {"cube": CubeMarkovOracle(env=env, min_norm=min_norm)}
        return {"cube": CubePlanOracle(env=env, **plan)}
    if recipe.env_id.startswith("scene"):
        if recipe.kind == "noisy":
            return {
                "cube": CubeMarkovOracle(env=env, min_norm=min_norm, max_step=100),
                "button": ButtonMarkovOracle(env=env, min_norm=min_norm),
                "drawer": DrawerMarkovOracle(env=env, min_norm=min_norm),
                "window": WindowMarkovOracle(env=env, min_norm=min_norm),
            }
        return {
            "cube": CubePlanOracle(env=env, **plan),
            "button": ButtonPlanOracle(env=env, **plan),
            "drawer": DrawerPlanOracle(env=env, **plan),
            "window": WindowPlanOracle(env=env, **plan),
        }
    if recipe.kind == "noisy":
        return {"button": ButtonMarkovOracle(env=env, min_norm=min_norm, gripper_always_closed=True)}
    return {"button": ButtonPlanOracle(env=env, gripper_always_closed=True, **plan)}


def _stacking_probability(env_id: str) -> float:
    """
    :param env_id: a manipulation env
    :return: OGBench's per-episode probability of a stacking target (drawn from np.random for several cubes)
    """
    ranges = {"cube-double-v0": (0.0, 0.25), "cube-triple-v0": (0.05, 0.35), "cube-quadruple-v0": (0.1, 0.5)}
    if env_id == "cube-single-v0":
        return 0.0
    if env_id in ranges:
        return np.random.uniform(*ranges[env_id])
    return 0.5


def _healthy_scene_episode(qpos: list[np.ndarray]) -> bool:
    """
    OGBench's health check of a scene episode: the cube stays visible unless it is in the drawer.

    :param qpos: the episode's ``qpos`` rows
    :return: whether to keep the episode
    """
    block = np.array(qpos)[:, 14:17]
    too_far_right = (block[:, 1] >= 0.29).any()
    too_far_left = ((block[:, 1] <= -0.3) & ((block[:, 2] < 0.06) | (block[:, 2] > 0.08))).any()
    return not (too_far_right or too_far_left)


def _collect_manipspace(
    recipe: DatasetRecipe, num_episodes: int, max_episode_steps: int, noise: float, seed: int, verbose: int
) -> list[dict[str, list]]:
    """
    OGBench's manipulation collection (``generate_manipspace.py``): the env in its data-collection mode sets random
    targets; an oracle (``play``: plan oracles with temporally correlated noise; ``noisy``: Markov oracles with
    Gaussian noise of a per-episode level) acts toward the current one and a new target follows each finished one.

    :return: the episodes' rows
    """
    env = gym.make(recipe.env_id, terminate_at_goal=False, mode="data_collection", max_episode_steps=max_episode_steps)
    env.action_space.seed(seed)
    agents = _manipspace_oracles(env, recipe, noise)
    episodes, first_reset = [], True
    for index in range(num_episodes):
        while True:  # OGBench retries the rare unhealthy scene episodes
            ob, info = env.reset(seed=seed if first_reset else None)
            first_reset = False
            p_stack = _stacking_probability(recipe.env_id)
            xi = np.random.uniform(0, noise) if recipe.kind == "noisy" else 0.0
            agent = agents[info["privileged/target_task"]]
            agent.reset(ob, info)
            rows, done = defaultdict(list), False
            while not done:
                if np.random.rand() < recipe.p_random_action:
                    action = env.action_space.sample()
                else:
                    action = np.array(agent.select_action(ob, info))
                    if recipe.kind == "noisy":
                        action = action + np.random.normal(0, [xi, xi, xi, xi * 3, xi * 10], action.shape)
                action = np.clip(action, -1, 1)
                next_ob, _, terminated, truncated, info = env.step(action)
                done = terminated or truncated
                if agent.done:
                    agent_ob, agent_info = env.unwrapped.set_new_target(p_stack=p_stack)
                    agent = agents[agent_info["privileged/target_task"]]
                    agent.reset(agent_ob, agent_info)
                _append_row(rows, ob, action, done, info)
                ob = next_ob
            if not recipe.env_id.startswith("scene") or _healthy_scene_episode(rows["qpos"]):
                break
        episodes.append(rows)
        _report_progress(index, num_episodes, verbose)
    env.close()
    return episodes


def _append_row(rows: dict[str, list], ob: np.ndarray, action: np.ndarray, done: bool, info: dict[str, Any]) -> None:
    """Append one row in OGBench's layout: the observation before the step, its action, and the physics state."""
    rows["observations"].append(ob)
    rows["actions"].append(action)
    rows["terminals"].append(done)
    rows["qpos"].append(info["prev_qpos"])
    rows["qvel"].append(info["prev_qvel"])
    if "prev_button_states" in info:
        rows["button_states"].append(info["prev_button_states"])


def _report_progress(index: int, num_episodes: int, verbose: int) -> None:
    """Print the number of episodes collected, every tenth of them, when ``verbose >= 1``."""
    if verbose >= 1 and ((index + 1) % max(1, num_episodes // 10) == 0 or index + 1 == num_episodes):
        print(f"{index + 1}/{num_episodes} episodes", flush=True)


def _save_episodes(path: pathlib.Path, episodes: list[dict[str, list]]) -> None:
    """Write episodes in OGBench's non-compact layout (its dtypes), compressed like OGBench's files."""
    dtypes = {"terminals": bool, "button_states": np.int64}
    arrays = {
        key: np.array([row for episode in episodes for row in episode[key]], dtype=dtypes.get(key, np.float32))
        for key in episodes[0]
    }
    np.savez_compressed(path, **arrays)


def generate_dataset(
    name: str,
    out_path: str | os.PathLike,
    num_episodes: int | None = None,
    max_episode_steps: int | None = None,
    seed: int = 0,
    noise: float | None = None,
    validation: bool = False,
    verbose: int = 0,
) -> pathlib.Path:
    """
    Regenerate an OGBench dataset without internet, with OGBench's published procedure (``data_gen_scripts/``
    ``generate_locomaze.py`` and ``generate_manipspace.py`` with the settings of ``commands.sh``, see
    ``dataset_recipe``): point-maze ``navigate`` and ``stitch``, and the manipulation ``play`` and ``noisy`` datasets.
    The file has OGBench's non-compact layout: ``observations``, ``actions`` (float32), ``terminals`` (bool, True on
    each episode's last row), ``qpos`` and ``qvel`` (and ``button_states`` where the env has buttons) before each step.

    OGBench's scripts draw from NumPy's global RNG: it is seeded with ``seed`` for the collection (then restored), as are
    the env's first reset and action space. The episodes follow OGBench's procedure, not its files' random draws.

    :param name: the dataset name, e.g. ``pointmaze-medium-navigate-v0``, ``pointmaze-large-stitch-v0``,
        ``cube-single-play-v0``
    :param out_path: the ``.npz`` file to write (its folder is created)
    :param num_episodes: number of episodes (None: OGBench's, e.g. 1,000)
    :param max_episode_steps: rows per episode (None: OGBench's, e.g. 1,001)
    :param seed: random seed
    :param noise: the action noise level (None: OGBench's, 0.5 for point mazes, 0.1 for manipulation)
    :param validation: also write OGBench's validation file ``<out>-val.npz`` with ``num_episodes // 10`` more episodes
    :param verbose: 1 prints the progress
    :return: the path of the dataset written
    """
    recipe = dataset_recipe(name)
    num_episodes = recipe.num_episodes if num_episodes is None else num_episodes
    max_episode_steps = recipe.max_episode_steps if max_episode_steps is None else max_episode_steps
    noise = recipe.noise if noise is None else noise
    for label, value, low in (("num_episodes", num_episodes, 1), ("max_episode_steps", max_episode_steps, 2)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ValueError(f"{label} must be an int >= {low}, got {value!r}.")
    if not np.isfinite(noise) or noise < 0:
        raise ValueError(f"noise must be a finite number >= 0, got {noise!r}.")
    path = pathlib.Path(out_path).expanduser()
    if path.suffix != ".npz":
        raise ValueError(f"out_path must name an .npz file, got {os.fspath(out_path)!r}.")
    _import_ogbench()
    total = num_episodes + (num_episodes // 10 if validation else 0)
    collect = _collect_maze if recipe.env_id.startswith("pointmaze") else _collect_manipspace
    with _seeded_global_numpy(seed):
        episodes = collect(recipe, total, max_episode_steps, float(noise), seed, verbose)
    path.parent.mkdir(parents=True, exist_ok=True)
    _save_episodes(path, episodes[:num_episodes])
    if validation and total > num_episodes:
        _save_episodes(path.with_name(path.stem + "-val.npz"), episodes[num_episodes:])
    return path


def main(argv: Sequence[str] | None = None) -> None:
    """
    Command line: ``python -m sb3_gcsl.envs.ogbench generate <dataset-name> --out <path> [--episodes N] [--steps T]
    [--seed S] [--noise X] [--val] [--overwrite]`` regenerates an OGBench dataset offline (``generate_dataset``); an
    existing file is replaced only with ``--overwrite``.

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(
        prog="python -m sb3_gcsl.envs.ogbench",
        description="OGBench datasets for sb3_gcsl: regenerate them offline with OGBench's own procedure.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    generate = commands.add_parser(
        "generate",
        help="write an OGBench dataset (.npz) with OGBench's collection procedure",
        description="Regenerate an OGBench dataset offline with OGBench's published collection procedure "
        "(its data_gen_scripts and their settings); see sb3_gcsl.envs.ogbench.generate_dataset.",
    )
    generate.add_argument("dataset", help="dataset name, e.g. pointmaze-medium-navigate-v0 or cube-single-play-v0")
    generate.add_argument("--out", required=True, help="the .npz file to write (required)")
    generate.add_argument("--episodes", type=positive_int, help="number of episodes (default: OGBench's, e.g. 1000)")
    generate.add_argument("--steps", type=positive_int, help="rows per episode (default: OGBench's, e.g. 1001)")
    generate.add_argument("--seed", type=non_negative_int, default=0, help="random seed (default: %(default)s)")
    generate.add_argument("--noise", type=non_negative_float, help="action noise level (default: OGBench's, 0.5 or 0.1)")
    generate.add_argument("--val", action="store_true", help="also write <out>-val.npz with episodes // 10 episodes")
    generate.add_argument("--overwrite", action="store_true", help="replace the files if they exist (default: refuse)")
    args = parser.parse_args(argv)
    out = pathlib.Path(args.out).expanduser()
    existing = [path for path in (out, out.with_name(out.stem + "-val.npz"))[: 1 + args.val] if path.exists()]
    if existing and not args.overwrite:
        generate.error(f"{existing[0]} exists; pass --overwrite to replace it, or choose another --out.")
    start = time.perf_counter()
    try:
        path = generate_dataset(args.dataset, out, args.episodes, args.steps, args.seed, args.noise, args.val, verbose=1)
    except ValueError as error:
        generate.error(str(error))
    print(f"Wrote {path} in {time.perf_counter() - start:.1f} s")


if __name__ == "__main__":
    main()
