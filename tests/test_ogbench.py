"""OGBench tasks as goal envs, its datasets as GCSL demonstrations, its evaluation protocol and its dataset generator."""

import ast
import pathlib
import sys
from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest

ogbench = pytest.importorskip("ogbench")
mujoco = pytest.importorskip("mujoco")

import sb3_gcsl  # noqa: E402
from sb3_gcsl.envs import ogbench as sb3_ogbench  # noqa: E402
from sb3_gcsl.envs.ogbench import (  # noqa: E402
    OGBENCH_ENV_STEPS,
    OGBenchGoalEnv,
    dataset_recipe,
    evaluate_ogbench,
    generate_dataset,
    load_ogbench_dataset,
    make_ogbench_env,
    ogbench_env_id,
)

GOAL_KEYS = {"observation", "achieved_goal", "desired_goal"}
# OGBench's manipulation envs build their float32 action space from float64 bounds
pytestmark = pytest.mark.filterwarnings("ignore:.*precision lowered by casting to float32")


@pytest.fixture(scope="module")
def cube_env() -> OGBenchGoalEnv:
    env = make_ogbench_env("cube-single-v0")
    yield env
    env.close()


@pytest.fixture(scope="module")
def maze_dataset(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """3 episodes of 50 rows of OGBench's pointmaze-medium-navigate procedure."""
    path = tmp_path_factory.mktemp("ogbench") / "pointmaze-medium-navigate-v0.npz"
    return generate_dataset("pointmaze-medium-navigate-v0", path, num_episodes=3, max_episode_steps=50, seed=1)


def check_steps(
    env: OGBenchGoalEnv, obs: dict[str, np.ndarray], act: Callable[[dict[str, np.ndarray]], np.ndarray], max_steps: int
) -> list[bool]:
    """
    Step with ``act(obs)`` until the episode ends or for ``max_steps`` steps; at each step ``is_success`` is OGBench's
    ``success``, and ``compute_reward`` (one pair, then all of them at once, as HER buffers call it) agrees with both.

    :return: the successes
    """
    successes, achieved, desired = [], [], []
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(act(obs))
        assert set(obs) == GOAL_KEYS
        np.testing.assert_array_equal(obs["observation"], obs["achieved_goal"])
        assert info["is_success"] == bool(info["success"])
        assert reward == (0.0 if info["is_success"] else -1.0)
        assert env.compute_reward(obs["achieved_goal"], obs["desired_goal"], info) == reward
        successes.append(info["is_success"])
        achieved.append(obs["achieved_goal"])
        desired.append(obs["desired_goal"])
        if terminated or truncated:
            break
    rewards = env.compute_reward(np.array(achieved), np.array(desired), [{}] * len(achieved))
    np.testing.assert_array_equal(rewards, np.array(successes, dtype=np.float32) - 1.0)
    return successes


def oracle_action(maze: gym.Env, obs: dict[str, np.ndarray]) -> np.ndarray:
    """Toward OGBench's BFS oracle subgoal of a point maze, or toward the goal once in its cell."""
    xy, goal = obs["observation"][:2], obs["desired_goal"][:2]
    subgoal, _ = maze.get_oracle_subgoal(xy, goal)
    target = goal if maze.xy_to_ij(xy) == maze.xy_to_ij(goal) else subgoal
    return np.clip(target - xy, -1, 1).astype(np.float32)


class SpacesOnly(gym.Env):
    """An env that has only spaces."""

    def __init__(self, observation_space: gym.Space, action_space: gym.Space) -> None:
        self.observation_space = observation_space
        self.action_space = action_space


def test_module_needs_no_ogbench_to_import(monkeypatch: pytest.MonkeyPatch, maze_dataset: pathlib.Path):
    trees = [ast.parse(path.read_text()) for path in pathlib.Path(sb3_ogbench.__file__).parent.glob("*.py")]
    top_level = [node for tree in trees for node in tree.body if isinstance(node, (ast.Import, ast.ImportFrom))]
    names = [alias.name for node in top_level for alias in node.names] + [
        node.module for node in top_level if isinstance(node, ast.ImportFrom)
    ]
    assert not [name for name in names if name and name.split(".")[0] == "ogbench"]
    monkeypatch.setitem(sys.modules, "ogbench", None)  # import ogbench now raises ImportError
    with pytest.raises(ImportError, match=r'pip install "sb3-gcsl\[ogbench\]"'):
        make_ogbench_env("pointmaze-medium-v0")
    assert len(load_ogbench_dataset(maze_dataset)) == 3  # reading a file needs only NumPy


def test_env_ids_and_registration():
    assert ogbench_env_id("pointmaze-medium-v0") == "pointmaze-medium-v0"
    assert ogbench_env_id("pointmaze-medium-navigate-v0") == "pointmaze-medium-v0"
    assert ogbench_env_id("cube-single-play-v0") == "cube-single-v0"
    assert ogbench_env_id("scene-play-v0") == "scene-v0"
    assert ogbench_env_id("OGBench-puzzle-3x3-v0") == "puzzle-3x3-v0"
    for bad in ("visual-antmaze-medium-v0", "pointmaze-medium-navigate-singletask-v0", "pointmaze-huge-v0"):
        with pytest.raises(ValueError):
            ogbench_env_id(bad)
    # The table that registers OGBench-<id> holds OGBench's own time limits
    assert {env_id: gym.spec(env_id).max_episode_steps for env_id in OGBENCH_ENV_STEPS} == OGBENCH_ENV_STEPS
    for env_id, steps in OGBENCH_ENV_STEPS.items():
        assert gym.spec(f"OGBench-{env_id}").max_episode_steps == steps

    env = gym.make("OGBench-pointmaze-medium-v0")
    assert env.spec.max_episode_steps == 1000 and isinstance(env.observation_space, gym.spaces.Dict)
    obs, info = env.reset(seed=0)
    assert set(obs) == GOAL_KEYS and isinstance(info["is_success"], bool)
    assert env.get_wrapper_attr("compute_reward")(obs["desired_goal"], obs["desired_goal"], {}) == 0.0
    env = gym.make("OGBench-pointmaze-medium-v0", max_episode_steps=3, terminate_at_goal=False)
    env.reset(seed=0)
    truncations = [env.step(np.zeros(2, np.float32))[3] for _ in range(3)]
    assert truncations == [False, False, True] and env.spec.max_episode_steps == 3


@pytest.mark.parametrize(
    "name, family, obs_dim, act_dim, max_steps",
    [
        ("pointmaze-medium-navigate-v0", "pointmaze", 2, 2, 1000),
        ("antmaze-medium-v0", "antmaze", 29, 8, 1000),
        ("cube-single-v0", "cube", 28, 5, 200),
    ],
)
def test_goal_env_spaces_and_success(name: str, family: str, obs_dim: int, act_dim: int, max_steps: int, cube_env):
    env = cube_env if family == "cube" else make_ogbench_env(name)
    assert env.family == family
    assert env.spec.max_episode_steps == max_steps
    box = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float64)
    assert env.observation_space == gym.spaces.Dict({key: box for key in GOAL_KEYS})
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (act_dim,), np.float32)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    np.testing.assert_array_equal(obs["observation"], obs["achieved_goal"])
    np.testing.assert_array_equal(obs["desired_goal"], info["goal"])
    assert info["is_success"] is False and isinstance(info["distance"], float) and info["distance"] > 0
    assert env.compute_reward(obs["desired_goal"], obs["desired_goal"], info) == 0.0
    env.action_space.seed(0)
    assert not any(check_steps(env, obs, lambda _: env.action_space.sample(), 5))


def test_reset_task_id_sets_the_task_goal(cube_env: OGBenchGoalEnv):
    env = make_ogbench_env("pointmaze-medium-v0")
    maze = env.unwrapped
    for task_id in range(1, maze.num_tasks + 1):
        obs, info = env.reset(options=dict(task_id=task_id))
        np.testing.assert_array_equal(obs["desired_goal"], info["goal"])
        np.testing.assert_array_equal(obs["desired_goal"], maze.cur_goal_xy)
        task_goal = maze.ij_to_xy(maze.task_infos[task_id - 1]["goal_ij"])
        assert np.abs(obs["desired_goal"] - task_goal).max() <= maze._maze_unit / 4  # OGBench's goal noise
    cube = cube_env.unwrapped
    for task_id in (1, 4):
        obs, info = cube_env.reset(options=dict(task_id=task_id))
        np.testing.assert_array_equal(obs["desired_goal"], info["goal"])
        goal_cube = cube_env._goal_test.cube_positions(obs["desired_goal"])[0]
        np.testing.assert_allclose(goal_cube, cube.task_infos[task_id - 1]["goal_xyzs"][0], atol=1e-3)


def test_compute_reward_matches_success_on_the_way_to_the_goal():
    env = make_ogbench_env("pointmaze-medium-v0")
    maze = env.unwrapped
    obs, _ = env.reset(seed=0, options=dict(task_id=1))
    successes = check_steps(env, obs, lambda obs: oracle_action(maze, obs), 1000)
    assert successes[-1] and not any(successes[:-1])  # the episode ends at its first success (terminate_at_goal)

    ant = make_ogbench_env("antmaze-medium-v0")
    obs, _ = ant.reset(seed=0)
    ant.unwrapped.set_xy(ant.unwrapped.cur_goal_xy)
    assert check_steps(ant, obs, lambda _: np.zeros(8), 1) == [True]


def place_at_targets(env: OGBenchGoalEnv) -> None:
    """Put the objects of an OGBench manipulation env where its targets are."""
    unwrapped = env.unwrapped
    for i in range(getattr(unwrapped, "_num_cubes", 0)):
        unwrapped._data.joint(f"object_joint_{i}").qpos[:3] = unwrapped._data.mocap_pos[unwrapped._cube_target_mocap_ids[i]]
        unwrapped._data.joint(f"object_joint_{i}").qvel[:] = 0.0
    if hasattr(unwrapped, "_target_button_states"):
        unwrapped._cur_button_states = unwrapped._target_button_states.copy()
        unwrapped._apply_button_states()
    if env.family == "scene":
        unwrapped._data.joint("drawer_slide").qpos[0] = unwrapped._target_drawer_pos
        unwrapped._data.joint("window_slide").qpos[0] = unwrapped._target_window_pos
    mujoco.mj_forward(unwrapped._model, unwrapped._data)


@pytest.mark.parametrize("name", ["cube-single-v0", "scene-v0", "puzzle-3x3-v0"])
def test_manipulation_success_test_reads_the_observation(name: str, cube_env: OGBenchGoalEnv):
    env = cube_env if name == "cube-single-v0" else make_ogbench_env(name)
    for task_id in (1, 2):
        obs, _ = env.reset(seed=task_id, options=dict(task_id=task_id))
        assert not any(check_steps(env, obs, lambda _: np.zeros(5), 2))
        place_at_targets(env)
        assert check_steps(env, obs, lambda _: np.zeros(5), 1) == [True]


@pytest.mark.filterwarnings("ignore:add_demonstrations mapped")
def test_dataset_round_trip(maze_dataset: pathlib.Path):
    file = np.load(maze_dataset)
    assert set(file.files) == {"observations", "actions", "terminals", "qpos", "qvel"}
    assert file["observations"].shape == (150, 2) and file["observations"].dtype == np.float32
    assert file["terminals"].dtype == bool and np.flatnonzero(file["terminals"]).tolist() == [49, 99, 149]
    assert np.abs(file["actions"]).max() <= 1.0

    env = make_ogbench_env("pointmaze-medium-navigate-v0")
    episodes = load_ogbench_dataset(maze_dataset, env=env)
    assert len(episodes) == 3
    official = ogbench.load_dataset(str(maze_dataset))  # one row per transition, with next_observations
    states = np.concatenate([episode["observations"]["observation"][:-1] for episode in episodes])
    next_states = np.concatenate([episode["observations"]["observation"][1:] for episode in episodes])
    np.testing.assert_array_equal(states, official["observations"])
    np.testing.assert_array_equal(next_states, official["next_observations"])
    np.testing.assert_array_equal(np.concatenate([episode["actions"] for episode in episodes]), official["actions"])
    for episode in episodes:
        observations = episode["observations"]
        assert episode["actions"].shape == (49, 2) and observations["observation"].shape == (50, 2)
        np.testing.assert_array_equal(observations["achieved_goal"], observations["observation"])
        np.testing.assert_array_equal(observations["desired_goal"], np.repeat(observations["observation"][-1:], 50, axis=0))
    assert len(load_ogbench_dataset(maze_dataset, env=env.observation_space, max_episodes=2)) == 2

    model = sb3_gcsl.GCSL("MultiInputPolicy", env, buffer_size=1_000)
    assert model.add_demonstrations(episodes) == 3 * 49
    assert model.replay_buffer.size() >= 3 * 49


def test_compact_and_regular_layouts_give_the_same_episodes(maze_dataset: pathlib.Path, tmp_path: pathlib.Path):
    episodes = load_ogbench_dataset(maze_dataset)
    for compact in (True, False):
        path = tmp_path / f"compact-{compact}.npz"
        np.savez(path, **ogbench.load_dataset(str(maze_dataset), compact_dataset=compact))
        for episode, again in zip(episodes, load_ogbench_dataset(path), strict=True):
            np.testing.assert_array_equal(episode["actions"], again["actions"])
            for key in GOAL_KEYS:
                np.testing.assert_array_equal(episode["observations"][key], again["observations"][key])


def test_generation_is_seeded_and_follows_the_recipes(tmp_path: pathlib.Path):
    def rows(seed: int, name: str = "pointmaze-medium-stitch-v0") -> np.ndarray:
        path = generate_dataset(name, tmp_path / f"{seed}.npz", num_episodes=2, max_episode_steps=20, seed=seed)
        return np.load(path)["observations"]

    state = np.random.get_state()
    np.testing.assert_array_equal(rows(0), rows(0))
    assert not np.array_equal(rows(0), rows(1))
    assert np.array_equal(np.random.get_state()[1], state[1])  # the caller's global RNG is left as it was

    assert dataset_recipe("pointmaze-medium-navigate-v0") == sb3_ogbench.DatasetRecipe(
        "pointmaze-medium-v0", "navigate", 1000, 1001, 0.5
    )
    assert dataset_recipe("pointmaze-large-stitch-v0").num_episodes == 5000
    assert dataset_recipe("pointmaze-large-stitch-v0").max_episode_steps == 201
    assert dataset_recipe("cube-single-play-v0") == sb3_ogbench.DatasetRecipe("cube-single-v0", "play", 1000, 1001, 0.1)
    assert dataset_recipe("puzzle-3x3-noisy-v0").p_random_action == 0.2
    path = generate_dataset("pointmaze-medium-navigate-v0", tmp_path / "val.npz", 10, 5, validation=True)
    assert len(np.load(path)["terminals"]) == 50 and len(np.load(tmp_path / "val-val.npz")["terminals"]) == 5


def test_generate_cube_play_dataset(tmp_path: pathlib.Path, cube_env: OGBenchGoalEnv):
    path = generate_dataset("cube-single-play-v0", tmp_path / "cube.npz", num_episodes=2, max_episode_steps=40)
    file = np.load(path)
    assert file["observations"].shape == (80, 28) and file["qpos"].shape[0] == 80
    assert np.abs(file["actions"]).max() <= 1.0 and np.abs(file["actions"]).max() > 0
    episodes = load_ogbench_dataset(path, env=cube_env)
    assert [len(episode["actions"]) for episode in episodes] == [39, 39]


def test_generate_command_line(tmp_path: pathlib.Path, capsys: pytest.CaptureFixture):
    out = tmp_path / "data" / "pointmaze-large-navigate-v0.npz"
    argv = ["generate", "pointmaze-large-navigate-v0", "--out", str(out), "--episodes", "2", "--steps", "10", "--seed", "3"]
    sb3_ogbench.main(argv)
    assert "Wrote" in capsys.readouterr().out
    assert len(load_ogbench_dataset(out, env=make_ogbench_env("pointmaze-large-v0"))) == 2

    # An existing file is kept unless --overwrite says otherwise; budgets take whole floats (3e0) as everywhere
    written = out.read_bytes()
    again = ["generate", "pointmaze-large-navigate-v0", "--out", str(out), "--episodes", "3e0", "--steps", "10"]
    with pytest.raises(SystemExit) as exit_info:
        sb3_ogbench.main(again)
    assert exit_info.value.code == 2 and "exists; pass --overwrite to replace it" in capsys.readouterr().err
    assert out.read_bytes() == written
    sb3_ogbench.main([*again, "--overwrite"])
    assert len(load_ogbench_dataset(out, env=make_ogbench_env("pointmaze-large-v0"))) == 3


def test_bad_inputs(maze_dataset: pathlib.Path, tmp_path: pathlib.Path):
    with pytest.raises(FileNotFoundError, match="No OGBench dataset file"):
        load_ogbench_dataset(tmp_path / "missing.npz")
    with pytest.raises(FileNotFoundError, match=r"download_datasets.*python -m sb3_gcsl.envs.ogbench generate"):
        load_ogbench_dataset("pointmaze-medium-navigate-v0", dataset_dir=tmp_path)

    good = dict(np.load(maze_dataset))
    layouts = {
        "lacks": {key: value for key, value in good.items() if key != "terminals"},
        "one row each": {**good, "actions": good["actions"][:-1]},
        "no episode end": {**good, "terminals": np.zeros_like(good["terminals"])},
        "does not end an episode": {**good, "terminals": np.roll(good["terminals"], 1)},
        "2-d": {**good, "observations": good["observations"][:, 0]},
    }
    for message, arrays in layouts.items():
        np.savez(tmp_path / "bad.npz", **arrays)
        with pytest.raises(ValueError, match=message):
            load_ogbench_dataset(tmp_path / "bad.npz")
    (tmp_path / "text.npz").write_text("not a zip file")
    with pytest.raises(ValueError, match="not a readable"):
        load_ogbench_dataset(tmp_path / "text.npz")
    with pytest.raises(ValueError, match="max_episodes"):
        load_ogbench_dataset(maze_dataset, max_episodes=0)

    # Spaces of another env
    with pytest.raises(ValueError, match="2-d observations"):
        load_ogbench_dataset(maze_dataset, env=make_ogbench_env("antmaze-medium-v0"))
    with pytest.raises(ValueError, match="2-d actions"):
        load_ogbench_dataset(maze_dataset, env=SpacesOnly(gym.spaces.Box(-1, 1, (2,)), gym.spaces.Box(-1, 1, (3,))))
    with pytest.raises(TypeError):
        load_ogbench_dataset(maze_dataset, env="pointmaze-medium-v0")

    for name in ("antmaze-medium-navigate-v0", "pointmaze-medium-v0", "pointmaze-medium-explore-v0"):
        with pytest.raises(ValueError):
            generate_dataset(name, tmp_path / "x.npz", num_episodes=1)
    with pytest.raises(ValueError, match=r"an \.npz file"):
        generate_dataset("pointmaze-medium-navigate-v0", tmp_path / "x.h5", num_episodes=1)
    with pytest.raises(ValueError, match="num_episodes"):
        generate_dataset("pointmaze-medium-navigate-v0", tmp_path / "x.npz", num_episodes=0)


@pytest.mark.filterwarnings("ignore:add_demonstrations mapped")
def test_mismatched_dataset_leaves_the_buffer_unchanged(maze_dataset: pathlib.Path, tmp_path: pathlib.Path):
    env = make_ogbench_env("pointmaze-medium-v0")
    model = sb3_gcsl.GCSL("MultiInputPolicy", env, buffer_size=1_000)
    model.add_demonstrations(load_ogbench_dataset(maze_dataset, max_episodes=1))
    size = model.replay_buffer.size()
    terminals = np.zeros(20, dtype=bool)
    terminals[[9, 19]] = True
    wide = tmp_path / "wide.npz"
    np.savez(wide, observations=np.zeros((20, 4), np.float32), actions=np.zeros((20, 2), np.float32), terminals=terminals)
    with pytest.raises(ValueError):
        model.add_demonstrations(load_ogbench_dataset(wide))
    assert model.replay_buffer.size() == size


class SubgoalPolicy:
    """
    Moves toward OGBench's BFS oracle subgoal for the first ``max_steps`` steps of an episode, then stands still. It counts
    the steps in ``state``, so it checks that ``predict`` gets ``state`` back and ``episode_start`` at each start.
    """

    def __init__(self, maze: gym.Env, max_steps: int) -> None:
        self.maze = maze
        self.max_steps = max_steps

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        assert deterministic and episode_start is not None and episode_start.shape == (1,)
        steps = 0 if episode_start[0] else int(state)
        action = oracle_action(self.maze, observation) if steps < self.max_steps else np.zeros(2, np.float32)
        return action, steps + 1


def hand_rolled_evaluation(policy: SubgoalPolicy, task_ids: list[int], episodes: int, seed: int) -> dict[str, float]:
    env = gym.make("pointmaze-medium-v0")  # OGBench's env itself
    np.random.seed(seed)
    results, reset_seed = {}, seed
    for task_id in task_ids:
        successes = []
        for _ in range(episodes):
            ob, info = env.reset(seed=reset_seed, options=dict(task_id=task_id))
            reset_seed, state, start, done = None, None, True, False
            while not done:
                obs = {"observation": ob, "achieved_goal": ob, "desired_goal": info["goal"]}
                action, state = policy.predict(obs, state, np.array([start]), deterministic=True)
                ob, _, terminated, truncated, step_info = env.step(action)
                start, done = False, terminated or truncated
            successes.append(step_info["success"])
        results[f"task{task_id}"] = float(np.mean(successes))
    results["overall"] = float(np.mean(list(results.values())))
    return results


def test_evaluate_ogbench_follows_the_protocol():
    # The oracle needs about 85 steps for task 3 and 130 to 150 for tasks 2 and 4
    policy = SubgoalPolicy(gym.make("pointmaze-medium-v0").unwrapped, max_steps=130)
    results = evaluate_ogbench(policy, "pointmaze-medium-navigate-v0", episodes_per_task=2, task_ids=[2, 3, 4], seed=5)
    state = np.random.get_state()
    assert results == hand_rolled_evaluation(policy, [2, 3, 4], episodes=2, seed=5)
    np.random.set_state(state)
    assert results["task3"] == 1.0 and results["task4"] == 0.0
    assert results["overall"] == pytest.approx(np.mean([results["task2"], 1.0, 0.0]))

    everything = evaluate_ogbench(SubgoalPolicy(policy.maze, max_steps=1000), "pointmaze-medium-v0", episodes_per_task=1)
    assert everything == {"task1": 1.0, "task2": 1.0, "task3": 1.0, "task4": 1.0, "task5": 1.0, "overall": 1.0}

    # A horizon-conditioned GCSL policy counts its steps through state and episode_start
    model = sb3_gcsl.GCSL("MultiInputPolicy", make_ogbench_env("pointmaze-medium-v0"), buffer_size=1_000, seed=0)
    assert model.policy.horizon_conditioned
    result = evaluate_ogbench(model, "pointmaze-medium-v0", episodes_per_task=1, task_ids=[1])
    assert set(result) == {"task1", "overall"} and result["task1"] in (0.0, 1.0)

    with pytest.raises(ValueError, match="episodes_per_task"):
        evaluate_ogbench(policy, "pointmaze-medium-v0", episodes_per_task=0)
    with pytest.raises(ValueError, match="task_ids"):
        evaluate_ogbench(policy, "pointmaze-medium-v0", task_ids=[6])


def test_evaluate_ogbench_can_sample_actions():
    seen = []

    class Recorder:
        def predict(self, observation, state=None, episode_start=None, deterministic=True):
            seen.append(deterministic)
            return np.zeros(2, np.float32), None

    evaluate_ogbench(Recorder(), "pointmaze-medium-v0", episodes_per_task=1, task_ids=[1], deterministic=False)
    assert seen and not any(seen)
