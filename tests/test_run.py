"""GCSL runs end to end: action spaces, image observations, several envs, early termination, logging."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import configure

from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs

SMALL = small_gcsl_kwargs()


@pytest.mark.parametrize("env_id", ["PointGoal-v0", "PointGoalDiscrete-v0", "PointGoalMultiDiscrete-v0", "PointGoalImage-v0"])
def test_learn_and_predict_in_action_space(env_id):
    env = gym.make(env_id)
    model = GCSL("MultiInputPolicy", env, seed=0, **SMALL).learn(200)
    assert model.num_timesteps == 200 and model._n_updates > 0
    obs, _ = env.reset(seed=0)
    for deterministic in (True, False):
        action, _ = model.predict(obs, deterministic=deterministic)
        assert env.action_space.contains(action)


def test_asymmetric_box_bounds():
    env = gym.wrappers.RescaleAction(gym.make("PointGoal-v0"), np.float32(0.0), np.float32(2.0))
    model = GCSL("MultiInputPolicy", env, seed=0, **SMALL).learn(100)
    actions = np.array([model.predict(env.reset(seed=i)[0], deterministic=False)[0] for i in range(50)])
    assert set(np.unique(actions)) <= {0.0, 1.0, 2.0}
    # stored actions are the executed bins, scaled to [-1, 1]
    stored = model.replay_buffer.actions[: model.replay_buffer.pos]
    assert set(np.unique(stored)) <= {-1.0, 0.0, 1.0}


def test_two_envs_default_train_freq():
    vec_env = make_vec_env("PointGoal-v0", n_envs=2, seed=0)
    model = GCSL("MultiInputPolicy", vec_env, seed=0, **SMALL)
    assert model.train_freq.frequency == 20 and model.train_freq.unit.value == "step"  # one episode per env
    model.learn(400)
    assert model.num_timesteps == 400
    # one gradient step per env step after learning_starts
    assert model._n_updates == 400 - 40
    actions, _ = model.predict(vec_env.reset(), deterministic=True)
    assert actions.shape == (2, 2)


def test_episodic_train_freq_with_two_envs_is_refused():
    with pytest.raises(ValueError, match="one env only"):
        GCSL("MultiInputPolicy", make_vec_env("PointGoal-v0", n_envs=2), train_freq=(1, "episode"))


def test_load_with_more_envs_trains_in_episode_length_blocks(tmp_path):
    GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).learn(100).save(tmp_path / "one_env")
    model = GCSL.load(tmp_path / "one_env", env=make_vec_env("PointGoal-v0", n_envs=2, seed=0))
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (20, "step")  # as built with 2 envs
    model.learn(200, reset_num_timesteps=False)  # SB3 asserted "You must use only one env when doing episodic training."
    assert model.num_timesteps == 300
    # and back to one env: one episode again
    model.save(tmp_path / "two_envs")
    model = GCSL.load(tmp_path / "two_envs", env=make_vec_env("PointGoal-v0", n_envs=1, seed=0))
    assert model.train_freq.unit.value == "episode"
    model.learn(40, reset_num_timesteps=False)


def test_load_with_more_envs_keeps_an_explicit_train_freq(tmp_path):
    GCSL("MultiInputPolicy", "PointGoal-v0", train_freq=(1, "episode"), **SMALL).save(tmp_path / "episodic")
    with pytest.raises(ValueError, match=r"train_freq=\(1, 'episode'\) counts episodes.*one env only.*train_freq=None"):
        GCSL.load(tmp_path / "episodic", env=make_vec_env("PointGoal-v0", n_envs=2))
    model = GCSL.load(tmp_path / "episodic", env=make_vec_env("PointGoal-v0", n_envs=2), train_freq=None)
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (20, "step")
    model = GCSL.load(tmp_path / "episodic", env=make_vec_env("PointGoal-v0", n_envs=2), train_freq=(7, "step"))
    assert (model.train_freq.frequency, model.train_freq.unit.value) == (7, "step")
    GCSL("MultiInputPolicy", "PointGoal-v0", train_freq=(10, "step"), **SMALL).save(tmp_path / "steps")
    assert GCSL.load(tmp_path / "steps", env=make_vec_env("PointGoal-v0", n_envs=2)).train_freq.frequency == 10


def test_set_env_with_other_number_of_envs_is_a_value_error(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    with pytest.raises(ValueError, match=r"as many envs as the model has \(1\), got 2.*GCSL.load\(path, env=env\)"):
        model.set_env(make_vec_env("PointGoal-v0", n_envs=2))
    model.set_env(make_vec_env("PointGoal-v0", n_envs=1))
    model.learn(40)


def test_replay_buffer_of_other_number_of_envs_is_refused(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL).learn(40)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    two_envs = GCSL("MultiInputPolicy", make_vec_env("PointGoal-v0", n_envs=2), **SMALL)
    with pytest.raises(ValueError, match=r"episodes of 1 env\(s\), but the model runs 2"):
        two_envs.load_replay_buffer(tmp_path / "buffer.pkl")


def test_early_termination():
    model = GCSL("MultiInputPolicy", "PointGoalTerminating-v0", seed=0, **SMALL).learn(300)
    buffer = model.replay_buffer
    # no sampled goal lies beyond its episode's end: every stored transition's future fits in it
    assert buffer.steps_to_end[: buffer.pos].max() <= 20
    assert model._episode_num >= 15


def test_one_gradient_step_per_env_step_after_each_episode():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).learn(200)
    # episodes of 20 steps; training blocks start once more than 40 steps were collected
    assert model.train_freq.unit.value == "episode"
    assert model._n_updates == 200 - 40


def test_logged_keys():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL)
    model.set_logger(configure(None, []))
    model.learn(100, log_interval=1)
    model.train(gradient_steps=3, batch_size=16)
    logged = model.logger.name_to_value
    for key in ("train/loss", "train/accuracy", "train/entropy", "train/n_updates"):
        assert key in logged
    assert 0.0 <= logged["train/accuracy"] <= 1.0
    assert logged["train/entropy"] <= np.log(9) + 1e-5
    # is_success of finished episodes feeds rollout/success_rate
    assert len(model.ep_success_buffer) == 5


@pytest.mark.usefixtures("robotics_envs")
def test_fetch_reach_with_defaults():
    env = gym.make("FetchReach-v4")
    model = GCSL("MultiInputPolicy", env, seed=0)
    assert model.policy.net_arch == [400, 300] and model.policy.discretizer.n_logits == 81
    model.learn(1050)  # learning starts after 1000 steps
    assert model._n_updates == 50
    action, _ = model.predict(env.reset(seed=0)[0], deterministic=True)
    assert env.action_space.contains(action)


@pytest.mark.usefixtures("robotics_envs")
def test_point_maze_with_defaults():
    # 300-step episodes: WGCSL's weights, one gradient step per 2 env steps
    env = gym.make("PointMaze_UMaze-v3")
    model = GCSL("MultiInputPolicy", env, seed=0, learning_starts=300, batch_size=64).learn(600)
    assert model.advantage_weights and model._n_updates == 150


@pytest.mark.parametrize("n_envs", [1, 2])
def test_learn_stops_at_the_budget(n_envs):
    # 20-step episodes: an episodic train_freq would run to 40 steps for learn(30)
    env = make_vec_env("PointGoal-v0", n_envs=n_envs, seed=0)
    model = GCSL("MultiInputPolicy", env, policy_kwargs=dict(net_arch=[16]), learning_starts=10, seed=0)
    model.learn(30)
    assert model.num_timesteps == 30
    model.learn(25, reset_num_timesteps=False)
    assert model.num_timesteps == 56 if n_envs == 2 else 55  # n_envs steps at a time
