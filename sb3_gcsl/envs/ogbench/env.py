"""OGBench's state-based envs as goal envs (see the package docstring), registered as ``OGBench-<env id>``."""

import copy
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import register

from sb3_gcsl.envs.ogbench.ids import INSTALL_HINT, OGBENCH_ENV_STEPS, REGISTERED_PREFIX, import_ogbench, ogbench_env_id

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
    import_ogbench()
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
    import_ogbench()
    spec = copy.deepcopy(gym.spec(env_id))
    spec.max_episode_steps = None
    return OGBenchGoalEnv(gym.make(spec, **kwargs))


for _env_id, _max_episode_steps in OGBENCH_ENV_STEPS.items():
    register(
        id=REGISTERED_PREFIX + _env_id,
        entry_point="sb3_gcsl.envs.ogbench.env:_make_registered_env",
        max_episode_steps=_max_episode_steps,
        kwargs={"name": _env_id},
    )
