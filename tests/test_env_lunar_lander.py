import os
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sb3_gcsl.envs  # noqa: F401
from sb3_gcsl.envs.lunar_lander import GOAL_STATE_INDICES, SUCCESS_THRESHOLD, GoalLunarLanderEnv
from sb3_gcsl.envs.scripted import LunarLanderScriptedPolicy

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
ENV_IDS = ["GoalLunarLander-v0", "GoalLunarLanderContinuous-v0"]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env_and_spaces(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    with warnings.catch_warnings():
        # Position and angle bounds are infinite on purpose (see the module docstring)
        warnings.filterwarnings("ignore", message=".*infinity.*")
        check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert obs["observation"].shape == (8,) and obs["achieved_goal"].shape == obs["desired_goal"].shape == (5,)
    assert all(value.dtype == np.float32 for value in obs.values())
    np.testing.assert_array_equal(obs["achieved_goal"], obs["observation"][list(GOAL_STATE_INDICES)])
    assert set(info) >= {"is_success", "distance"}
    assert env.spec.max_episode_steps == 50
    expected_actions = gym.spaces.Box if "Continuous" in env_id else gym.spaces.Discrete
    assert isinstance(env.action_space, expected_actions)


def test_seeding_reproducible():
    def rollout(seed):
        env = gym.make("GoalLunarLander-v0")
        obs, _ = env.reset(seed=seed)
        observations = [obs["desired_goal"]]
        for action in [0, 1, 2, 3] * 5:
            observations.append(env.step(action)[0]["observation"])
        return np.array(observations[1:]), observations[0]

    (path_a, goal_a), (path_b, goal_b), (path_c, _) = rollout(3), rollout(3), rollout(4)
    np.testing.assert_array_equal(path_a, path_b)
    np.testing.assert_array_equal(goal_a, goal_b)
    assert not np.array_equal(path_a, path_c)


def test_goal_distribution():
    env = GoalLunarLanderEnv()
    goals = np.array([env.reset(seed=seed)[0]["desired_goal"] for seed in range(400)])
    x_min, x_max = env.pad_x_range
    landed = goals[:, 3] == 1.0
    assert 0.4 < landed.mean() < 0.6
    np.testing.assert_array_equal(goals[landed][:, [1, 2, 4]], np.tile([0.0, 0.0, 1.0], (landed.sum(), 1)))
    hovering = goals[~landed]
    assert np.all(hovering[:, 1] > 0) and np.all(hovering[:, 3:] == 0)
    assert np.all((goals[:, 0] >= x_min) & (goals[:, 0] <= x_max))
    # Truncated (not clipped) normal: spread over the pad, no pile-up on the flags
    assert goals[:, 0].std() > 0.08 and np.mean(np.isin(goals[:, 0], [x_min, x_max])) < 0.01


def test_no_early_termination_after_crash():
    env = gym.make("GoalLunarLander-v0")
    env.reset(seed=1)
    for _ in range(50):
        # Engines off: the lander falls and crashes well before the end
        _, _, terminated, truncated, info = env.step(0)
        assert not terminated
    assert truncated and env.unwrapped.lander_env.game_over
    assert set(info) >= {"is_success", "distance"}


def test_compute_reward_vectorised_and_consistent():
    env = gym.make("GoalLunarLanderContinuous-v0")
    obs, _ = env.reset(seed=0)
    achieved, desired, rewards, successes = [], [], [], []
    policy = LunarLanderScriptedPolicy(continuous=True)
    for _ in range(50):
        obs, reward, _, _, info = env.step(policy.predict(obs)[0])
        achieved.append(obs["achieved_goal"])
        desired.append(obs["desired_goal"])
        rewards.append(reward)
        successes.append(info["is_success"])
    batch = env.unwrapped.compute_reward(np.array(achieved), np.array(desired), [{}] * 50)
    assert batch.shape == (50,) and batch.dtype == np.float32
    np.testing.assert_array_equal(batch, rewards)
    np.testing.assert_array_equal(batch == 0, successes)
    single = env.unwrapped.compute_reward(achieved[0], achieved[0] + np.array([0.0, SUCCESS_THRESHOLD / 2, 9, 1, 1]), {})
    assert single == 0.0
    with pytest.raises(ValueError, match="5 components"):
        env.unwrapped.compute_reward(np.zeros((2, 8)), np.zeros((2, 8)), {})


@pytest.mark.parametrize("env_id, min_success", [("GoalLunarLander-v0", 0.2), ("GoalLunarLanderContinuous-v0", 0.35)])
def test_scripted_controller_reaches_goals(env_id, min_success):
    # Measured on 200 episodes: 0.35 (discrete), 0.52 (continuous); random actions: 0.04 and 0.015
    env = gym.make(env_id)
    policy = LunarLanderScriptedPolicy(env.unwrapped.continuous)
    successes = []
    for seed in range(60):
        obs, _ = env.reset(seed=seed)
        for _ in range(50):
            obs, _, _, _, info = env.step(policy.predict(obs)[0])
        successes.append(info["is_success"])
    assert np.mean(successes) > min_success


def test_render_and_layout():
    env = gym.make("GoalLunarLander-v0", render_mode="rgb_array")
    obs, _ = env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (400, 600, 3) and frame.dtype == np.uint8
    column, row = env.unwrapped.goal_to_pixels(obs["desired_goal"][:2])
    np.testing.assert_array_equal(frame[int(row), int(column)], [220, 30, 30])
    layout = env.unwrapped.layout()
    assert layout["xy_indices"] == (0, 1) and len(layout["walls"]) == 10
    with pytest.raises(ValueError, match="render_mode"):
        GoalLunarLanderEnv(render_mode="human")
