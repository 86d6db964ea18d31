import gymnasium as gym
import numpy as np
import pytest

from sb3_gcsl.envs import pusher
from sb3_gcsl.envs.pusher import GoalPusherEnv
from sb3_gcsl.envs.scripted import PusherScriptedPolicy
from tests.gl_backend import NO_GL_REASON
from tests.goal_env_checks import check_goal_env_api, check_seeding

ENV_ID = "GoalPusher-v0"


def rollout(env: gym.Env, seed: int) -> tuple[list[float], list[dict], list[np.ndarray]]:
    policy = PusherScriptedPolicy()
    obs, _ = env.reset(seed=seed)
    rewards, infos, states, done = [], [], [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        assert not terminated
        rewards.append(reward)
        infos.append(info)
        states.append(obs["observation"])
        done = truncated
    return rewards, infos, states


def test_check_env_and_spaces():
    check_goal_env_api(ENV_ID, state_dim=4)


def test_start_and_seeding():
    check_seeding(ENV_ID)
    # Both in the bottom-left corner, not touching.
    starts = np.array([GoalPusherEnv().reset(seed=seed)[0]["observation"] for seed in range(100)])
    assert np.all(np.linalg.norm(starts[:, :2] - starts[:, 2:], axis=1) > pusher.CONTACT_DISTANCE)
    assert np.all(starts[:, [0, 2]] < -0.1) and np.all(starts[:, [1, 3]] < 0.59)


def test_goals_cover_the_area():
    env = GoalPusherEnv()
    goals = np.array([env.reset(seed=seed)[0]["desired_goal"] for seed in range(400)])
    low, high = np.tile(pusher.AREA_LOW, 2), np.tile(pusher.AREA_HIGH, 2)
    assert np.all((goals >= low) & (goals <= high))
    # Uniform: every cell of a 4 x 2 grid over the 40 x 20 cm box gets its share, for the puck and the hand.
    for xy in (goals[:, :2], goals[:, 2:]):
        cells = np.floor((xy - pusher.AREA_LOW) / (pusher.AREA_HIGH - pusher.AREA_LOW) * [4, 2]).astype(int)
        counts = np.bincount(cells[:, 0] * 2 + cells[:, 1], minlength=8)
        assert np.all(counts > 25)
    # Free space: the hand goal never overlaps the puck goal.
    assert np.all(np.linalg.norm(goals[:, :2] - goals[:, 2:], axis=1) >= pusher.CONTACT_DISTANCE)


def test_scripted_pusher_reaches_goals():
    env = gym.make(ENV_ID)
    # Measured: 1000 of 1000 goals (corners included); 50 goals here with margin.
    successes = [rollout(env, seed)[1][-1]["is_success"] for seed in range(50)]
    assert np.mean(successes) >= 0.95


def test_compute_reward_uses_the_puck_only():
    env = GoalPusherEnv()
    rng = np.random.default_rng(0)
    achieved = rng.uniform(np.tile(pusher.AREA_LOW, 2), np.tile(pusher.AREA_HIGH, 2), (100, 4)).astype(np.float32)
    desired = rng.uniform(np.tile(pusher.AREA_LOW, 2), np.tile(pusher.AREA_HIGH, 2), (100, 4)).astype(np.float32)
    desired[:30, 2:] = achieved[:30, 2:] + 0.03  # puck distance 0.042 < 0.05
    rewards = env.compute_reward(achieved, desired, None)
    assert rewards.shape == (100,) and rewards.dtype == np.float32
    assert np.all(rewards[:30] == 0.0) and rewards[30:].mean() < -0.8
    puck_distance = np.linalg.norm(achieved[:, 2:] - desired[:, 2:], axis=1)
    np.testing.assert_allclose(env.compute_distance(achieved, desired), puck_distance, rtol=1e-6)
    # The hand coordinates do not matter.
    moved_hand = desired.copy()
    moved_hand[:, :2] = rng.uniform(pusher.AREA_LOW, pusher.AREA_HIGH, (100, 2))
    np.testing.assert_array_equal(env.compute_reward(achieved, moved_hand, None), rewards)
    assert env.compute_reward(achieved[0], desired[0], {}) == rewards[0]
    # Along an episode: step reward, is_success and distance agree.
    step_rewards, infos, _ = rollout(gym.make(ENV_ID), seed=2)
    assert infos[-1]["is_success"]
    for reward, info in zip(step_rewards, infos, strict=True):
        assert reward == (0.0 if info["is_success"] else -1.0)
        assert info["is_success"] == (info["distance"] < 0.05)


@pytest.mark.parametrize("puck_goal", [(0.4, 0.6), (-0.4, 0.62), (0.0, 0.9), (0.05, 0.3)])
def test_walls_hold_the_puck(puck_goal):
    # The scripted pusher pushes the puck towards a goal beyond a wall: it stops at the wall instead.
    env = GoalPusherEnv()
    obs, _ = env.reset(seed=0)
    env.goal[2:] = obs["desired_goal"][2:] = puck_goal
    policy, states = PusherScriptedPolicy(), []
    for _ in range(50):
        obs, *_ = env.step(policy.predict(obs)[0])
        states.append(obs["observation"])
    states = np.array(states)
    assert all(env.observation_space["observation"].contains(state) for state in states)
    # The hand's target is clipped to the box; the walls hold the puck's centre in it (a few mm of contact).
    assert np.all((states[:, :2] >= pusher.AREA_LOW - 0.002) & (states[:, :2] <= pusher.AREA_HIGH + 0.002))
    assert np.all((states[:, 2:] >= pusher.AREA_LOW - 0.008) & (states[:, 2:] <= pusher.AREA_HIGH + 0.008))
    # It did get pushed all the way to that wall.
    wall = np.clip(puck_goal, pusher.AREA_LOW, pusher.AREA_HIGH)
    axis = int(np.argmax(np.abs(np.asarray(puck_goal) - wall)))
    assert abs(states[-1, 2 + axis] - wall[axis]) < 0.01


def test_bad_arguments():
    with pytest.raises(ValueError, match="render_mode"):
        GoalPusherEnv(render_mode="human")
    with pytest.raises(ValueError, match="distance_threshold"):
        GoalPusherEnv(distance_threshold=-1.0)
    with pytest.raises(ValueError, match="width and height"):
        GoalPusherEnv(height=0)


@pytest.mark.skipif(NO_GL_REASON is not None, reason=str(NO_GL_REASON))
def test_render():
    env = gym.make(ENV_ID, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (84, 84, 3) and frame.dtype == np.uint8
    assert frame.std() > 10
    env.close()
