"""Demonstrations and offline GCSL: add_demonstrations, train_offline, Minari datasets, recording (paper Section 5.4)."""

import copy
import types
import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure
from stable_baselines3.common.utils import LinearSchedule

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import GCSL, GCSLReplayBuffer
from sb3_gcsl.common.datasets import OfflineEnv, map_actions_to_bins
from sb3_gcsl.common.evaluation import GoalEvalCallback, evaluate_goal_policy
from sb3_gcsl.demonstrations import main, record_dataset, rollout_episodes
from sb3_gcsl.envs.scripted import FourRoomsScriptedPolicy

minari = pytest.importorskip("minari")

SMALL = dict(policy_kwargs=dict(net_arch=[32]), batch_size=32, learning_starts=0, random_exploration_steps=0)


@pytest.fixture(autouse=True)
def minari_datasets(tmp_path, monkeypatch):
    """Every test writes its Minari datasets to its own folder."""
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "datasets"))


class PointExpert:
    """Straight at the goal at full speed: an expert for the tests' PointGoal envs (``tests/goal_envs.py``)."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        move = (np.asarray(obs["desired_goal"]) - np.asarray(obs["observation"])) / 0.15
        return np.clip(move, -1, 1).astype(np.float32), None


class CountingEnv(gym.Wrapper):
    """Counts the calls of reset and step."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.n_resets = self.n_steps = 0

    def reset(self, **kwargs):
        self.n_resets += 1
        return self.env.reset(**kwargs)

    def step(self, action):
        self.n_steps += 1
        return self.env.step(action)


def point_episodes(n: int = 3, env_id: str = "PointGoal-v0", seed: int = 0) -> list[dict]:
    policy = None if "Discrete" in env_id else PointExpert()
    return rollout_episodes(gym.make(env_id), policy, n, seed=seed)


def buffer_state(buffer: GCSLReplayBuffer) -> dict:
    return copy.deepcopy({key: value for key, value in vars(buffer).items() if key != "env"})


def assert_same_state(before: dict, after: dict) -> None:
    assert before.keys() == after.keys()
    for key, value in before.items():
        if isinstance(value, dict):
            assert all(np.array_equal(value[k], after[key][k]) for k in value), key
        elif isinstance(value, np.ndarray):
            assert np.array_equal(value, after[key]), key
        else:
            assert value == after[key], key


# --- Sources: Minari datasets and plain episodes ---


def test_minari_dataset_round_trip():
    dataset = record_dataset("GoalFourRooms-v0", FourRoomsScriptedPolicy(), 4, "test/GoalFourRooms/expert-v0", seed=0)
    dataset = minari.load_dataset("test/GoalFourRooms/expert-v0")
    assert dataset.total_episodes == 4
    model = GCSL("MultiInputPolicy", OfflineEnv.from_dataset(dataset), **SMALL)
    with pytest.warns(UserWarning, match="nearest of the policy's"):
        assert model.add_demonstrations(dataset) == dataset.total_steps
    buffer = model.replay_buffer
    episode = next(iter(dataset.iterate_episodes()))
    length = len(episode.actions)
    rows = np.arange(length)
    np.testing.assert_array_equal(buffer.observations["observation"][rows, 0], episode.observations["observation"][:-1])
    np.testing.assert_array_equal(buffer.next_achieved_goals[rows, 0], episode.observations["achieved_goal"][1:])
    np.testing.assert_array_equal(buffer.steps_to_end[rows, 0], np.arange(length, 0, -1))
    bins, _ = map_actions_to_bins(episode.actions, model.policy)
    np.testing.assert_array_equal(buffer.actions[rows, 0], bins)
    # by id too, and recover_environment gives an env the model can act in
    model.add_demonstrations("test/GoalFourRooms/expert-v0")
    env = dataset.recover_environment()
    obs, _ = env.reset(seed=0)
    assert env.action_space.contains(model.predict(obs, deterministic=True)[0])


@pytest.mark.parametrize("layout", ["dict", "object"])
def test_plain_episodes(layout):
    episodes = point_episodes(3)
    if layout == "object":  # Minari's EpisodeData is a dataclass with these attributes
        episodes = [types.SimpleNamespace(**episode) for episode in episodes]
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    assert model.add_demonstrations(episodes) == 3 * 20
    assert model.replay_buffer.pos == 60  # one env: one column, episode after episode
    np.testing.assert_array_equal(model.replay_buffer.steps_to_end[[0, 20, 40, 59], 0], [20, 20, 20, 1])
    # a generator is consumed once
    assert model.add_demonstrations(episode for episode in point_episodes(2, seed=1)) == 40


@pytest.mark.parametrize("env_id", ["PointGoalDiscrete-v0", "PointGoalMultiDiscrete-v0"])
def test_discrete_actions_are_stored_as_they_are(env_id):
    episodes = point_episodes(2, env_id)
    model = GCSL("MultiInputPolicy", env_id, **SMALL)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no bin mapping, so no warning
        model.add_demonstrations(episodes)
    stored = model.replay_buffer.actions[:20, 0]
    np.testing.assert_array_equal(stored, episodes[0]["actions"].reshape(20, -1))
    # and the labels the policy learns are these actions
    labels = model.policy.discretizer.actions_to_labels(th.as_tensor(stored))
    np.testing.assert_array_equal(model.policy.discretizer.labels_to_actions(labels).reshape(20, -1).numpy(), stored)


def test_minari_dataset_with_discrete_actions_and_no_env_spec():
    # PointGoal-v0 is registered with a class as entry point, which Minari cannot store: only the spaces are kept
    with pytest.warns(UserWarning, match="env_spec is None"):
        dataset = record_dataset("PointGoalDiscrete-v0", None, 2, "test/point/random-v0", seed=0)
    assert dataset.spec.env_spec is None
    env = OfflineEnv.from_dataset(dataset)
    assert env.spec.max_episode_steps is None
    model = GCSL("MultiInputPolicy", env, **SMALL)
    assert model.add_demonstrations(dataset) == 40


# --- Bin mapping ---


def test_continuous_actions_go_to_the_nearest_bin():
    env = OfflineEnv(gym.make("PointGoal-v0").observation_space, spaces.Box(-2.0, 2.0, (2,), np.float32))
    model = GCSL("MultiInputPolicy", env, policy_kwargs=dict(n_bins=5, net_arch=[8]))  # bins -2, -1, 0, 1, 2
    actions = np.array([[0.4, -0.6], [1.49, 2.0], [-2.0, 0.51]], dtype=np.float32)
    stored, distances = map_actions_to_bins(actions, model.policy)
    # stored scaled to [-1, 1]: bins at -1, -0.5, 0, 0.5, 1
    np.testing.assert_allclose(stored, [[0.0, -0.5], [0.5, 1.0], [-1.0, 0.5]])
    np.testing.assert_allclose(distances, np.linalg.norm([[0.4, 0.4], [0.49, 0.0], [0.0, 0.49]], axis=1), rtol=1e-5)
    obs = {key: np.zeros((4, 2), np.float32) for key in ("observation", "achieved_goal", "desired_goal")}
    with pytest.warns(UserWarning, match=r"mean 0\.5152, max 0\.5657"):
        model.add_demonstrations([{"observations": obs, "actions": actions}])
    np.testing.assert_allclose(model.replay_buffer.actions[:3, 0], stored)
    # actions that are bins map exactly, with no warning
    exact = model.policy.to_env_actions(stored)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.add_demonstrations([{"observations": obs, "actions": exact}])


def test_bins_per_dimension_and_factorized():
    env = OfflineEnv(gym.make("PointGoal-v0").observation_space, spaces.Box(-1.0, 1.0, (2,), np.float32))
    model = GCSL("MultiInputPolicy", env, policy_kwargs=dict(n_bins=[2, 3], discretization="factorized", net_arch=[8]))
    stored, _ = map_actions_to_bins(np.array([[0.1, 0.4], [-0.2, -0.6]], dtype=np.float32), model.policy)
    np.testing.assert_allclose(stored, [[1.0, 0.0], [-1.0, -1.0]])


# --- Bad input: a clear error, and nothing added ---


def _bad(field: str):
    def change(episodes: list[dict]) -> list[dict]:
        episode = episodes[-1]  # the last one: the valid ones before it must not be added either
        obs = episode["observations"]
        if field == "missing_key":
            del obs["desired_goal"]
        elif field == "extra_key":
            obs["velocity"] = obs["observation"]
        elif field == "t_vs_t_plus_1":
            obs.update({key: value[:-1] for key, value in obs.items()})
        elif field == "actions_too_long":
            episode["actions"] = np.concatenate([episode["actions"], episode["actions"][:1]])
        elif field == "nan_observation":
            obs["achieved_goal"][5, 1] = np.nan
        elif field == "inf_action":
            episode["actions"][3, 0] = np.inf
        elif field == "action_outside":
            episode["actions"][7, 1] = 1.5
        elif field == "wrong_obs_shape":
            obs["observation"] = np.zeros((len(obs["observation"]), 3), np.float32)
        elif field == "wrong_action_shape":
            episode["actions"] = episode["actions"][:, :1]
        elif field == "no_actions":
            episode["actions"] = episode["actions"][:0]
            episode["observations"] = {key: value[:1] for key, value in obs.items()}
        elif field == "obs_not_dict":
            episode["observations"] = obs["observation"]
        elif field == "not_an_episode":
            episodes[-1] = np.zeros(3)
        return episodes

    return change


BAD_INPUTS = {
    "missing_key": (ValueError, r"missing \['desired_goal'\]"),
    "extra_key": (ValueError, r"extra \['velocity'\]"),
    "t_vs_t_plus_1": (ValueError, r"T \+ 1 = 21 observations .* T = 20 actions"),
    "actions_too_long": (ValueError, r"T \+ 1 = 22 observations"),
    "nan_observation": (ValueError, r"observations\['achieved_goal'\] contains NaN or inf \(first at row 5\)"),
    "inf_action": (ValueError, r"actions contain NaN or inf \(first at step 3\)"),
    "action_outside": (ValueError, r"action at step 7.*outside the action space"),
    "wrong_obs_shape": (ValueError, r"observations\['observation'\] has shape \(21, 3\), expected \(21, 2\)"),
    "wrong_action_shape": (ValueError, r"actions have shape \(20, 1\), expected \(20, 2\)"),
    "no_actions": (ValueError, "at least one step"),
    "obs_not_dict": (TypeError, "observations must be a dict"),
    "not_an_episode": (TypeError, "an episode needs 'observations'"),
}


@pytest.mark.parametrize("field", list(BAD_INPUTS))
def test_bad_episode_is_rejected_and_nothing_is_added(field):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    model.add_demonstrations(point_episodes(1, seed=5))
    before = buffer_state(model.replay_buffer)
    error, message = BAD_INPUTS[field]
    with pytest.raises(error, match=message):
        model.add_demonstrations(_bad(field)(point_episodes(3)))
    assert_same_state(before, buffer_state(model.replay_buffer))


@pytest.mark.parametrize(
    "env_id, bad_actions, message",
    [
        ("PointGoalDiscrete-v0", lambda a: a + 0.5, "outside the action space"),  # not an integer
        ("PointGoalDiscrete-v0", lambda a: a + 5, "outside the action space"),
        ("PointGoalMultiDiscrete-v0", lambda a: a - 1, "outside the action space"),
        ("PointGoalDiscrete-v0", lambda a: a.astype(str), "actions must be numbers"),
    ],
)
def test_bad_discrete_actions(env_id, bad_actions, message):
    episodes = point_episodes(1, env_id)
    episodes[0]["actions"] = bad_actions(episodes[0]["actions"].copy())
    model = GCSL("MultiInputPolicy", env_id, **SMALL)
    with pytest.raises((ValueError, TypeError), match=message):
        model.add_demonstrations(episodes)
    assert model.replay_buffer.pos == 0


def test_empty_and_wrong_sources():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    with pytest.raises(ValueError, match="holds no episode"):
        model.add_demonstrations([])
    with pytest.raises(TypeError, match="single episode: wrap it in a list"):
        model.add_demonstrations(point_episodes(1)[0])
    with pytest.raises(TypeError, match="Minari dataset, a dataset id or an iterable"):
        model.add_demonstrations(42)
    assert model.replay_buffer.pos == 0


def test_minari_dataset_of_other_spaces():
    dataset = record_dataset("GoalFourRooms-v0", FourRoomsScriptedPolicy(), 1, "test/GoalFourRooms/expert-v0", seed=0)
    model = GCSL("MultiInputPolicy", OfflineEnv(dataset.observation_space, spaces.Box(-1, 1, (3,), np.float32)), **SMALL)
    with pytest.raises(ValueError, match=r"has the action space Box.*but the model has"):
        model.add_demonstrations(dataset)
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)  # same shapes, other bounds
    with pytest.raises(ValueError, match="has the observation space"):
        model.add_demonstrations(dataset)
    assert model.replay_buffer.pos == 0


def test_demonstrations_larger_than_the_buffer():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", buffer_size=50, **SMALL)
    with pytest.raises(ValueError, match="do not fit into buffer_size=50"):
        model.add_demonstrations(point_episodes(3))
    assert model.replay_buffer.pos == 0 and not model.replay_buffer.full


# --- Buffer layout: episodes stay whole, running online episodes are neither cut nor glued ---


def labeled(episode_id: int, steps: np.ndarray) -> dict[str, np.ndarray]:
    label = np.stack([np.full(len(steps), episode_id), steps], axis=1).astype(np.float32)
    return {"observation": label, "achieved_goal": label, "desired_goal": np.full_like(label, -7.0)}


def test_relabeled_samples_stay_within_episodes_with_running_online_episodes():
    box = spaces.Box(-1e6, 1e6, (2,), np.float32)
    buffer = GCSLReplayBuffer(
        40, spaces.Dict(observation=box, achieved_goal=box, desired_goal=box), spaces.Box(-1, 1, (1,)), device="cpu", n_envs=3
    )
    lengths = {}

    def online_steps(ids: list[int], first_steps: list[int], n: int, done_at_end: bool) -> None:
        for k in range(n):
            obs = [labeled(i, np.array([s + k])) for i, s in zip(ids, first_steps, strict=True)]
            nxt = [labeled(i, np.array([s + k + 1])) for i, s in zip(ids, first_steps, strict=True)]
            stack = {key: np.concatenate([o[key] for o in obs]) for key in obs[0]}
            next_stack = {key: np.concatenate([o[key] for o in nxt]) for key in nxt[0]}
            done = np.full(3, done_at_end and k == n - 1)
            buffer.add(stack, next_stack, np.zeros((3, 1)), np.zeros(3), done, [{}] * 3)

    # online episodes 0, 1, 2 run 6 steps, then demonstrations 10..14 of several lengths arrive
    online_steps([0, 1, 2], [0, 0, 0], 6, done_at_end=False)
    demos = []
    for episode_id, length in zip(range(10, 15), [9, 4, 13, 1, 7], strict=True):
        obs = labeled(episode_id, np.arange(length + 1))
        demos.append((obs, np.zeros((length, 1))))
        lengths[episode_id] = length
    buffer.add_episodes(demos)
    assert np.all(buffer._running_lengths == 6) and buffer.pos == 6 + 19  # columns: 6 + 9, 6 + 4 + 1 + 7, 6 + 13
    # the online episodes continue 8 more steps and end, then the buffer wraps around with more online data
    online_steps([0, 1, 2], [6, 6, 6], 8, done_at_end=True)
    lengths.update({0: 14, 1: 14, 2: 14})
    online_steps([20, 21, 22], [0, 0, 0], 10, done_at_end=True)
    lengths.update({20: 10, 21: 10, 22: 10})
    assert buffer.full and buffer.pos == 3

    samples = buffer.sample(20_000)
    state = samples.observations["observation"].numpy()
    goal = samples.observations["desired_goal"].numpy()
    horizons = samples.horizons.numpy()
    assert np.all(goal[:, 0] == state[:, 0]), "goal from another episode"
    assert np.all(goal[:, 1] - state[:, 1] == horizons), "horizon differs from the index difference"
    ends = np.array([lengths[int(i)] for i in state[:, 0]])
    assert np.all(goal[:, 1] <= ends), "goal beyond the end of its episode"
    assert set(np.unique(state[:, 0]).astype(int)) == set(lengths)
    # the online episodes are whole: a goal after the demonstrations for a state before them
    glued = (state[:, 0] < 3) & (state[:, 1] < 6) & (goal[:, 1] >= 6)
    assert glued.any()


def test_two_envs_model_with_demonstrations_learns_online():
    env = make_vec_env("PointGoal-v0", n_envs=2, seed=0)
    model = GCSL("MultiInputPolicy", env, seed=0, train_freq=5, **{**SMALL, "learning_starts": 40})
    model.learn(30)  # 15 steps of each env: both are mid-episode
    running = model.replay_buffer._running_lengths.copy()
    assert np.all(running == 15)
    model.add_demonstrations(point_episodes(3))
    np.testing.assert_array_equal(model.replay_buffer._running_lengths, running)
    # 3 episodes of 20 over 2 columns, then each running episode: a block of 15 + 20 + 20 rows from row 15
    buffer = model.replay_buffer
    assert buffer.pos == 15 + 55
    np.testing.assert_array_equal(buffer.steps_to_end[[15, 35], 0], [20, 20])
    np.testing.assert_array_equal(buffer.steps_to_end[[15, 35], 1], [20, 0])
    model.learn(60, reset_num_timesteps=False)
    # the running episodes went on after the block and ended whole (20 steps), from their moved first row
    np.testing.assert_array_equal(buffer.steps_to_end[55], [20, 20])
    assert buffer.steps_to_end[:15].max() == 0  # their old rows are never sampled


def test_demonstrations_are_saved_with_the_replay_buffer(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    model.add_demonstrations(point_episodes(3))
    model.save_replay_buffer(tmp_path / "buffer")
    loaded = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    loaded.load_replay_buffer(tmp_path / "buffer")
    assert loaded.replay_buffer.pos == 60
    np.testing.assert_array_equal(loaded.replay_buffer.steps_to_end[:60], model.replay_buffer.steps_to_end[:60])
    loaded.train_offline(5)


# --- train_offline ---


def test_train_offline_never_touches_the_env_and_learn_continues():
    env = CountingEnv(gym.make("PointGoal-v0"))
    model = GCSL("MultiInputPolicy", env, seed=0, **SMALL)
    model.add_demonstrations(point_episodes(5))
    model.train_offline(30, batch_size=16)
    assert (env.n_resets, env.n_steps, model.num_timesteps, model._n_updates) == (0, 0, 0, 30)
    # then online, with the demonstrations still in the buffer
    model.learn(40)
    assert env.n_steps == 40 and model.num_timesteps == 40
    assert np.array_equal(model.replay_buffer.steps_to_end[:100:20, 0], [20] * 5)
    assert model.replay_buffer.pos == 140


def test_wgcsl_learns_from_demonstrations_offline():
    # WGCSL's value targets read the next row of an episode's column: the demonstrations' rows are contiguous
    from sb3_gcsl import WGCSL

    env = CountingEnv(gym.make("PointGoal-v0"))
    model = WGCSL("MultiInputPolicy", env, seed=0, **SMALL)
    episodes = point_episodes(3)
    model.add_demonstrations(episodes)
    steps = {
        (*episode["observations"]["observation"][t], *episode["observations"]["observation"][t + 1])
        for episode in episodes
        for t in range(20)
    }
    samples, following = model.replay_buffer.sample_with_next(512)
    state, next_state = samples.observations["observation"].numpy(), following.observations["observation"].numpy()
    has_next = following.has_next.numpy()
    assert has_next.any() and all((*s, *n) in steps for s, n in zip(state[has_next], next_state[has_next], strict=True))
    model.train_offline(20)
    assert (env.n_steps, model._n_updates) == (0, 20)


def test_train_offline_logs_and_callbacks(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL)
    model.add_demonstrations(point_episodes(5))
    model.set_logger(configure(str(tmp_path), ["csv"]))
    eval_callback = GoalEvalCallback(gym.make("PointGoal-v0"), n_eval_episodes=2, eval_freq=10, log_path=str(tmp_path))

    class Counter(BaseCallback):
        def _on_step(self) -> bool:
            assert self.locals["model"] is self.model  # SB3's locals
            return True

    counter = Counter()
    model.train_offline(35, callback=[eval_callback, counter], log_interval=10)
    assert counter.n_calls == 35 and eval_callback.n_calls == 35
    assert len(eval_callback.evaluations["success_rate"]) == 3
    # offline, the evaluations' x-axis is the gradient steps: the env steps stay 0
    evaluations = np.load(tmp_path / "evaluations.npz")
    assert evaluations["gradient_steps"].tolist() == [10, 20, 30] and evaluations["timesteps"].tolist() == [0, 0, 0]
    progress = np.genfromtxt(tmp_path / "progress.csv", delimiter=",", names=True)
    # the means of train/* every 10 gradient steps and at the end, each followed by the evaluation of that step
    train_rows = progress[~np.isnan(progress["trainloss"])]
    assert train_rows["trainn_updates"].tolist() == [10, 20, 30, 35]
    assert train_rows["timegradient_steps"].tolist() == [10, 20, 30, 35]
    assert np.all(np.isfinite(train_rows["trainaccuracy"])) and np.all(np.isfinite(train_rows["trainentropy"]))
    assert np.sum(~np.isnan(progress["evalsuccess_rate"])) == 3
    assert model._n_updates == 35


def test_train_offline_stops_when_a_callback_says_so():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    model.add_demonstrations(point_episodes(2))

    class StopAt(BaseCallback):
        def _on_step(self) -> bool:
            return self.n_calls < 7

    model.train_offline(100, callback=StopAt())
    assert model._n_updates == 7


def test_train_offline_schedule_runs_over_the_total_in_segments(tmp_path):
    def trained(segments: tuple[int, ...], total: int | None) -> GCSL:
        model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, learning_rate=LinearSchedule(1e-3, 0.0, 1.0), **SMALL)
        model.add_demonstrations(point_episodes(3))
        for steps in segments:
            model.train_offline(steps, batch_size=16, total_gradient_steps=total)
        return model

    one_call = trained((20,), None)
    # the last step's rate: the schedule at the remaining progress 1 - 19 / 20
    assert one_call.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3 / 20)
    segments = trained((8, 12), 20)
    for ours, theirs in zip(one_call.policy.parameters(), segments.policy.parameters(), strict=True):
        assert th.equal(ours, theirs)
    # without a total each call runs the whole schedule
    restarted = trained((8, 12), None)
    assert restarted.policy.optimizer.param_groups[0]["lr"] == pytest.approx(1e-3 / 12)
    # the steps done are saved with the model, so a checkpoint goes on where the schedule stood
    segments.save(tmp_path / "model")
    assert GCSL.load(tmp_path / "model")._n_updates == 20
    with pytest.raises(ValueError, match="total_gradient_steps"):
        segments.train_offline(5, total_gradient_steps=0)


def test_train_offline_progress_bar_counts_steps_without_the_rich_warning(capsys):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", learning_starts=0, policy_kwargs=dict(net_arch=[16]), seed=0)
    model.learn(40)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")  # as after a reset of the filters (pytest, python -W default)
        model.train_offline(7, progress_bar=True)
    assert [str(warning.message) for warning in caught if "experimental" in str(warning.message)] == []
    assert "7/7" in capsys.readouterr().out


def test_train_offline_errors():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    with pytest.raises(RuntimeError, match=r"call model\.add_demonstrations"):
        model.train_offline(10)
    model.add_demonstrations(point_episodes(1))
    for bad, error in ((0, ValueError), (2.5, TypeError), (True, TypeError)):
        with pytest.raises(error, match="gradient_steps"):
            model.train_offline(bad)
    with pytest.raises(ValueError, match="batch_size"):
        model.train_offline(5, batch_size=0)


def test_offline_env_only_model_and_horizon():
    dataset = record_dataset("GoalFourRooms-v0", FourRoomsScriptedPolicy(), 2, "test/GoalFourRooms/expert-v0", seed=0)
    env = OfflineEnv.from_dataset(dataset)
    assert env.spec.max_episode_steps == 50
    with pytest.raises(RuntimeError, match="no dynamics"):
        env.reset()
    model = GCSL("MultiInputPolicy", env, policy_kwargs=dict(horizon_conditioned=True, net_arch=[16]), batch_size=16)
    assert model.policy.max_horizon == 50
    with pytest.warns(UserWarning, match="nearest"):
        model.add_demonstrations(dataset)
    model.train_offline(5, progress_bar=True)
    with pytest.raises(RuntimeError, match="no dynamics"):
        model.learn(10)
    # a real env continues online
    model.set_env(gym.make("GoalFourRooms-v0"))
    model.learn(60)
    assert model.num_timesteps == 60  # the budget: the cut second episode goes on at the next learn


# --- Recording ---


def test_record_dataset_with_noise_and_random_actions():
    clean = record_dataset("GoalFourRooms-v0", FourRoomsScriptedPolicy(), 2, "test/GoalFourRooms/expert-v0", seed=3)
    noisy = record_dataset("GoalFourRooms-v0", FourRoomsScriptedPolicy(), 2, "test/GoalFourRooms/noisy-v0", noise=0.3, seed=3)
    first_clean, first_noisy = (next(iter(d.iterate_episodes())) for d in (clean, noisy))
    np.testing.assert_array_equal(first_clean.observations["desired_goal"][0], first_noisy.observations["desired_goal"][0])
    assert not np.allclose(first_clean.actions, first_noisy.actions)
    assert np.all(np.abs(first_noisy.actions) <= 1)
    assert "noise 0.3" in noisy.storage.metadata["algorithm_name"]
    random = record_dataset("PointGoal-v0", None, 1, "test/point/random-v0", seed=0)
    assert random.total_steps == 20
    with pytest.raises(ValueError, match="noise"):
        rollout_episodes(gym.make("PointGoal-v0"), None, 1, noise=-1)


def test_record_a_gcsl_model():
    model = GCSL("MultiInputPolicy", "GoalFourRooms-v0", policy_kwargs=dict(net_arch=[8], horizon_conditioned=True))
    dataset = record_dataset("GoalFourRooms-v0", model, 2, "test/GoalFourRooms/gcsl-v0", seed=0)
    actions = np.concatenate([episode.actions for episode in dataset.iterate_episodes()])
    # a GCSL model acts with its bins: they map back with no error, and no warning
    assert np.all(map_actions_to_bins(actions, model.policy)[1] < 1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model.add_demonstrations(dataset)


def test_command_writes_the_datasets(capsys, tmp_path):
    main(["--env", "GoalFourRooms-v0", "--episodes", "2", "--kinds", "expert", "noisy-expert", "random"])
    assert set(minari.list_local_datasets()) == {
        f"gcsl/GoalFourRooms/{kind}-v0" for kind in ("expert", "noisy-expert", "random")
    }
    assert "gcsl/GoalFourRooms/expert-v0: 2 episodes, 100 steps" in capsys.readouterr().out
    with pytest.raises(SystemExit):  # the dataset exists: see test_command_rerun_names_overwrite_before_recording
        main(["--env", "GoalFourRooms-v0", "--episodes", "1", "--kinds", "random"])
    main(["--env", "GoalFourRooms-v0", "--episodes", "1", "--kinds", "random", "--overwrite"])
    assert minari.load_dataset("gcsl/GoalFourRooms/random-v0").total_episodes == 1
    with pytest.raises(ValueError, match="No scripted expert"):
        main(["--env", "GoalLunarLander-v0", "--episodes", "1"])
    main(["--datasets-path", str(tmp_path / "elsewhere"), "--env", "GoalPusher-v0", "--episodes", "1", "--kinds", "expert"])
    assert (tmp_path / "elsewhere" / "gcsl" / "GoalPusher" / "expert-v0").is_dir()


def test_command_help_describes_the_defaults(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: python -m sb3_gcsl.demonstrations") and ":param" not in out
    description = " ".join(out.split("\n\n")[1].split())  # the paragraph after the usage lines
    assert description == " ".join(main.__doc__.strip().splitlines()[0].split())
    assert "expert and noisy-expert" in description and "random datasets" not in description
    for default in ("(default: 200)", "(default: ['expert', 'noisy-expert'])", "(default: 0.3)", "(default: gcsl)"):
        assert default in " ".join(out.split())  # argparse wraps the help lines where they fit


def test_command_rerun_names_overwrite_before_recording(capsys, tmp_path):
    datasets = tmp_path / "named"
    command = ["--datasets-path", str(datasets), "--env", "GoalFourRooms-v0"]
    main([*command, "--episodes", "1", "--kinds", "random"])
    capsys.readouterr()
    # random-v0 exists, expert-v0 does not: the command refuses before recording either
    with pytest.raises(SystemExit) as exit_info:
        main([*command, "--episodes", "1", "--kinds", "expert", "random"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert "gcsl/GoalFourRooms/random-v0 already exists" in error and "--overwrite" in error
    assert "expert-v0" not in error.split("already exists")[0]
    assert not (datasets / "gcsl" / "GoalFourRooms" / "expert-v0").exists()
    main([*command, "--episodes", "2", "--kinds", "random", "--overwrite"])
    assert minari.load_dataset("gcsl/GoalFourRooms/random-v0").total_episodes == 2


@pytest.mark.parametrize(
    "option, value, message",
    [
        ("--episodes", "0", "a positive integer"),
        ("--noise", "-0.1", "a finite number >= 0"),
        ("--seed", "-1", "an integer >= 0"),
    ],
)
def test_command_refuses_invalid_numbers(option, value, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--env", "GoalFourRooms-v0", "--kinds", "random", option, value])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert f"argument {option}: must be {message}" in error and f"got {value!r}" in error
    assert minari.list_local_datasets() == {}


def test_fetch_reach_expert_dataset():
    main(["--env", "FetchReach-v4", "--episodes", "2", "--kinds", "expert"])
    dataset = minari.load_dataset("gcsl/FetchReach/expert-v0")
    episode = next(iter(dataset.iterate_episodes()))
    distance = np.linalg.norm(episode.observations["achieved_goal"][-1] - episode.observations["desired_goal"][-1])
    assert distance < 0.05  # FetchReach's success threshold
    env = dataset.recover_environment()  # gymnasium-robotics is registered
    model = GCSL("MultiInputPolicy", env, **SMALL)
    with pytest.warns(UserWarning, match="nearest"):
        assert model.add_demonstrations(dataset) == 100


# --- Demonstrations help (paper Section 5.4) ---


@pytest.mark.slow
def test_demonstrations_reach_goals_that_scratch_does_not():
    """
    Same env steps (1,000) and gradient steps (2,000 offline + 1,000 online) with and without 100 scripted expert
    episodes on GoalFourRooms-v0. Measured (seeds 0, 1, 2): success 0.64 / 0.72 / 0.66 with demonstrations, 0.22 / 0.16 /
    0.08 without; final distance about 0.07 against 0.28-0.33.
    """
    demos = rollout_episodes(gym.make("GoalFourRooms-v0"), FourRoomsScriptedPolicy(), 100, seed=123)
    results = {}
    for with_demos in (True, False):
        model = GCSL(
            "MultiInputPolicy",
            "GoalFourRooms-v0",
            seed=0,
            learning_starts=200,
            random_exploration_steps=0,
            batch_size=128,
            policy_kwargs=dict(net_arch=[128, 128]),
        )
        if with_demos:
            with pytest.warns(UserWarning, match="nearest"):
                model.add_demonstrations(demos)
            model.train_offline(2000)
            model.learn(1000)
        else:
            model.learn(1000)
            model.train_offline(2000)
        eval_env = gym.make("GoalFourRooms-v0")
        eval_env.reset(seed=999)
        results[with_demos] = evaluate_goal_policy(model, eval_env, 50)
    success, distance = ({k: r[key] for k, r in results.items()} for key in ("success_rate", "final_distance"))
    assert success[True] >= 0.45 and success[True] >= success[False] + 0.25, success
    assert distance[True] < 0.6 * distance[False], distance
