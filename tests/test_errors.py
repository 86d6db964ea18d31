"""Invalid envs, hyperparameters and files fail early with a ValueError / TypeError / FileNotFoundError that says why."""

import re

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO, TD3
from stable_baselines3.common.buffers import ReplayBuffer

import sb3_gcsl.envs.wrappers
from sb3_gcsl import GCSL
from tests.goal_envs import HORIZON, PointGoalEnv, small_gcsl_kwargs

GOAL_BOX = spaces.Box(-1.0, 1.0, (2,), np.float32)
SMALL = small_gcsl_kwargs()


class SpacesEnv(PointGoalEnv):
    """``PointGoalEnv`` with other observation / action spaces (only the spaces matter: GCSL refuses it first)."""

    def __init__(self, observation_space: spaces.Space | None = None, action_space: spaces.Space | None = None):
        super().__init__()
        self.observation_space = observation_space or self.observation_space
        self.action_space = action_space or self.action_space


class NonFiniteEnv(PointGoalEnv):
    """``PointGoalEnv`` whose observation entry ``key`` is NaN at its ``nan_step``-th step (0: the first reset)."""

    def __init__(self, nan_step: int, key: str):
        super().__init__()
        self.nan_step, self.key, self.n_steps = nan_step, key, 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        if self.nan_step == self.n_steps == 0:
            obs[self.key][0] = np.nan
        return obs, info

    def step(self, action):
        self.n_steps += 1
        obs, *rest = super().step(action)
        if self.n_steps == self.nan_step:
            obs[self.key][0] = np.nan
        return obs, *rest


def make_gcsl(observation_space: spaces.Space | None = None, action_space: spaces.Space | None = None) -> GCSL:
    return GCSL("MultiInputPolicy", gym.wrappers.TimeLimit(SpacesEnv(observation_space, action_space), HORIZON))


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict:
    """A saved GCSL model and replay buffer, TD3 / PPO models and a TD3 replay buffer, a text file."""
    tmp = tmp_path_factory.mktemp("files")
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).learn(40)
    model.save(tmp / "gcsl.zip")
    model.save_replay_buffer(tmp / "gcsl_buffer.pkl")
    td3 = TD3("MultiInputPolicy", "PointGoal-v0", buffer_size=100, learning_starts=100, policy_kwargs=dict(net_arch=[8]))
    td3.learn(10)
    td3.save(tmp / "td3.zip")
    td3.save_replay_buffer(tmp / "td3_buffer.pkl")
    PPO("MultiInputPolicy", "PointGoal-v0", n_steps=16, batch_size=16, policy_kwargs=dict(net_arch=[8])).save(tmp / "ppo.zip")
    (tmp / "notes.txt").write_text("not a model\n")
    return {name: tmp / name for name in ("gcsl.zip", "gcsl_buffer.pkl", "td3.zip", "td3_buffer.pkl", "ppo.zip", "notes.txt")}


def test_non_dict_observation_space():
    with pytest.raises(TypeError, match="needs a goal-conditioned env with a Dict observation space, got Box"):
        make_gcsl(observation_space=GOAL_BOX)


def test_dict_without_goal_keys():
    with pytest.raises(ValueError, match=r"lacks the key\(s\) \['desired_goal'\]"):
        make_gcsl(observation_space=spaces.Dict(observation=GOAL_BOX, achieved_goal=GOAL_BOX))


def test_goal_shapes_differ():
    desired = spaces.Box(-1.0, 1.0, (3,), np.float32)
    with pytest.raises(ValueError, match=r"achieved_goal has shape \(2,\) but desired_goal has shape \(3,\)"):
        make_gcsl(observation_space=spaces.Dict(observation=GOAL_BOX, achieved_goal=GOAL_BOX, desired_goal=desired))


@pytest.mark.parametrize("high", [np.inf, np.array([1.0, np.inf], dtype=np.float32)])
def test_unbounded_box_actions(high):
    with pytest.raises(ValueError, match=r"has infinite bounds. Give the action space finite low/high"):
        make_gcsl(action_space=spaces.Box(-1.0, high, (2,), np.float32))


@pytest.mark.parametrize("low, high", [(-np.inf, np.inf), (-1.0, np.array([1.0, np.inf], dtype=np.float32))])
def test_unbounded_box_actions_advice_makes_gcsl_construct(low, high):
    """Wrapping the env as the error message says gives a model (gymnasium's ClipAction keeps the bounds infinite)."""
    env = gym.wrappers.TimeLimit(SpacesEnv(action_space=spaces.Box(low, high, (2,), np.float32)), HORIZON)
    with pytest.raises(ValueError, match="infinite bounds") as error:
        GCSL("MultiInputPolicy", env)
    advice = re.search(r"env = (sb3_gcsl\.envs\.wrappers\.\w+\(env, [^)]*\))", str(error.value))
    assert advice, f"the message names no wrapper call: {error.value}"
    wrapped = eval(advice.group(1), {"sb3_gcsl": sb3_gcsl, "env": env})
    model = GCSL("MultiInputPolicy", wrapped, seed=0, **SMALL).learn(2 * HORIZON)
    assert np.all(np.isfinite(model.action_space.low)) and np.all(np.isfinite(model.action_space.high))


def test_bounded_actions_declares_bounds_and_clips():
    from sb3_gcsl.envs.wrappers import BoundedActions

    class RecordingEnv(SpacesEnv):
        def step(self, action):
            self.last_action = action
            return super().step(action)

    inner = RecordingEnv(action_space=spaces.Box(-np.inf, np.inf, (2,), np.float32))
    env = BoundedActions(inner, low=-0.5, high=np.array([0.5, 2.0]))
    assert env.action_space == spaces.Box(np.float32(-0.5), np.array([0.5, 2.0], np.float32), (2,), np.float32)
    env.reset(seed=0)
    env.step(np.array([3.0, -3.0], dtype=np.float32))
    assert inner.last_action.dtype == np.float32 and np.array_equal(inner.last_action, [0.5, -0.5])
    with pytest.raises(ValueError, match=r"low and high must be finite"):
        BoundedActions(inner, low=-1.0, high=np.inf)
    with pytest.raises(ValueError, match=r"low must be <= high"):
        BoundedActions(inner, low=1.0, high=-1.0)
    with pytest.raises(ValueError, match=r"outside the env's own bounds"):
        BoundedActions(SpacesEnv(action_space=spaces.Box(-1.0, np.inf, (2,), np.float32)), low=-2.0, high=2.0)
    with pytest.raises(TypeError, match=r"needs a Box action space, got Discrete"):
        BoundedActions(SpacesEnv(action_space=spaces.Discrete(5)), low=-1.0, high=1.0)


def test_unsupported_action_space():
    with pytest.raises(TypeError, match=r"got MultiBinary. Wrap the env"):
        make_gcsl(action_space=spaces.MultiBinary(2))


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        (dict(batch_size=0), ValueError, "batch_size must be at least 1, got 0"),
        (dict(buffer_size=-1), ValueError, "buffer_size must be at least 1"),
        (dict(buffer_size=HORIZON - 1), ValueError, "cannot hold one episode"),
        (dict(learning_starts=-1), ValueError, "learning_starts must be at least 0"),
        (dict(random_exploration_steps=0.5), TypeError, "random_exploration_steps must be an int"),
        (dict(gradient_steps=-2), ValueError, "gradient_steps must be at least -1"),
        (dict(learning_rate=-1e-3), ValueError, "learning_rate must be a positive finite number"),
        (dict(learning_rate=float("nan")), ValueError, "learning_rate must be a positive finite number"),
        (dict(exploration_epsilon=1.5), ValueError, r"exploration_epsilon must be a probability in \[0, 1\]"),
        (dict(exploration_epsilon=-0.1), ValueError, r"exploration_epsilon must be a probability in \[0, 1\]"),
        (dict(exploration_epsilon="0.1"), TypeError, "exploration_epsilon must be a number"),
        (dict(exploration_alpha=-1.0), ValueError, "exploration_alpha must be a number >= 0"),
        (dict(train_freq=0), ValueError, "must collect at least one step or episode"),
        (dict(train_freq=(0, "episode")), ValueError, "must collect at least one step or episode"),
        (dict(replay_buffer_class=ReplayBuffer), TypeError, "replay_buffer_class must be GCSLReplayBuffer"),
        (dict(replay_buffer_kwargs=dict(max_relabel_horizon=0)), ValueError, "max_relabel_horizon must be None or an int"),
        (dict(policy_kwargs=dict(n_bins=1)), ValueError, "needs at least 2 bins"),
        (dict(policy_kwargs=dict(n_bins=[3, 3, 3])), ValueError, "n_bins has 3 entries but the action space has 2"),
        (dict(policy_kwargs=dict(discretization="grid")), ValueError, "discretization must be one of"),
        (dict(policy_kwargs=dict(net_arch=[400, -3])), ValueError, "net_arch must be a list of positive layer sizes"),
    ],
)
def test_invalid_hyperparameters(kwargs, error, message):
    with pytest.raises(error, match=message):
        GCSL("MultiInputPolicy", "PointGoal-v0", **kwargs)


@pytest.mark.parametrize(
    "nan_step, key",
    # the first reset; mid-episode; the last state of an episode, which SB3 passes as info["terminal_observation"]
    [(0, "desired_goal"), (7, "observation"), (HORIZON, "achieved_goal")],
)
def test_non_finite_observation_fails_fast(nan_step, key):
    model = GCSL("MultiInputPolicy", gym.wrappers.TimeLimit(NonFiniteEnv(nan_step, key), HORIZON), learning_starts=100)
    with pytest.raises(ValueError, match=rf"non-finite value in observation\['{key}'\] at step {nan_step}:"):
        model.learn(3 * HORIZON)
    buffer = model.replay_buffer
    assert buffer.pos == max(nan_step - 1, 0)  # the steps before the bad one are stored, not the bad one
    for values in (*buffer.observations.values(), buffer.next_achieved_goals):
        assert np.isfinite(values).all()


def test_load_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"No GCSL model file at .*missing .nor at .*missing.zip"):
        GCSL.load(tmp_path / "missing")


@pytest.mark.parametrize("fraction", [0.3, 0.99])
def test_load_truncated_file(files, tmp_path, fraction):
    data = files["gcsl.zip"].read_bytes()
    (tmp_path / "cut.zip").write_bytes(data[: int(fraction * len(data))])
    with pytest.raises(ValueError, match=r"not a valid zip archive|damaged model archive"):
        GCSL.load(tmp_path / "cut.zip")


@pytest.mark.parametrize(
    "name, message",
    [
        ("notes.txt", "not a model saved by GCSL.save: not a valid zip archive"),
        ("td3.zip", "was not saved by GCSL: its policy comes from stable_baselines3.td3.policies"),
        ("ppo.zip", "was not saved by GCSL: its policy comes from stable_baselines3.common.policies"),
    ],
)
def test_load_foreign_file(files, name, message):
    with pytest.raises(ValueError, match=message):
        GCSL.load(files[name])


@pytest.mark.parametrize(
    "env_id, message", [("PointGoalDiscrete-v0", "Action spaces do not match"), ("PointGoalImage-v0", "Observation spaces")]
)
def test_load_with_mismatched_env(files, env_id, message):
    with pytest.raises(ValueError, match=message):
        GCSL.load(files["gcsl.zip"], env=gym.make(env_id))


def test_load_replay_buffer_without_env(files):
    model = GCSL.load(files["gcsl.zip"])  # as rl_zoo3's enjoy does: no env
    model.load_replay_buffer(files["gcsl_buffer.pkl"])
    assert model.replay_buffer.pos == 40
    assert model.replay_buffer.sample(8).actions.shape == (8, 2)


@pytest.mark.parametrize(
    "name, error, message",
    [
        ("missing.pkl", FileNotFoundError, "No such file"),
        ("notes.txt", ValueError, "is not a replay buffer saved by save_replay_buffer"),
        ("gcsl.zip", ValueError, "is not a replay buffer saved by save_replay_buffer"),
        ("td3_buffer.pkl", TypeError, "holds a DictReplayBuffer, not a GCSLReplayBuffer"),
        ("gcsl_buffer.pkl", ValueError, "was saved with observation space .* but the model has"),  # Discrete model
    ],
)
def test_load_replay_buffer_of_wrong_file(files, name, error, message):
    model = GCSL("MultiInputPolicy", "PointGoalDiscrete-v0")
    with pytest.raises(error, match=message):
        model.load_replay_buffer(files.get(name, files["notes.txt"].with_name(name)))


@pytest.mark.parametrize("total_timesteps, error", [(-5, ValueError), (2.5, TypeError)])
def test_learn_refuses_a_budget_that_is_not_an_int_at_least_0(total_timesteps, error):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(net_arch=[16]), seed=0)
    with pytest.raises(error, match="total_timesteps must be"):
        model.learn(total_timesteps)
    assert model.num_timesteps == 0


def test_learn_zero_trains_nothing_as_in_sb3():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(net_arch=[16]), learning_starts=0, seed=0)
    model.learn(0)
    assert model.num_timesteps == 0 and model._n_updates == 0
    model.learn(40)
    before = [parameter.detach().clone() for parameter in model.policy.parameters()]
    # A resumed run whose budget is spent: learn(total - num_timesteps) with nothing left
    model.learn(0, reset_num_timesteps=False)
    assert model.num_timesteps == 40
    assert all(th.equal(a, b) for a, b in zip(before, model.policy.parameters(), strict=True))


def test_mlp_policy_on_a_goal_env_names_multi_input_policy():
    with pytest.raises(ValueError, match='use GCSL\\("MultiInputPolicy", env\\)'):
        GCSL("MlpPolicy", "PointGoal-v0")
