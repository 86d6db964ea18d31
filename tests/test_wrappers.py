import gymnasium as gym
import gymnasium_robotics
import numpy as np
import pytest

from sb3_gcsl.envs.wrappers import IsSuccessWrapper, make_goal_env

gym.register_envs(gymnasium_robotics)


def test_point_maze_gets_is_success_and_distance():
    env = make_goal_env("PointMaze_UMaze-v3")
    assert isinstance(env, IsSuccessWrapper)
    obs, info = env.reset(seed=0)
    assert info["is_success"] == info["success"]
    for _ in range(3):
        obs, _, _, _, info = env.step(env.action_space.sample())
        assert info["is_success"] == info["success"]
        assert info["distance"] == pytest.approx(np.linalg.norm(obs["achieved_goal"] - obs["desired_goal"]))
    # Put the goal on the ball: the maze's own success (radius 0.45 m) must come through
    env.unwrapped.goal = obs["achieved_goal"].copy()
    _, _, _, _, info = env.step(np.zeros(2))
    assert info["success"] and info["is_success"]


def test_fetch_reach_unchanged():
    env = make_goal_env("FetchReach-v4")
    assert not isinstance(env, IsSuccessWrapper)
    env.reset(seed=0)
    _, _, _, _, info = env.step(env.action_space.sample())
    assert "is_success" in info and "distance" not in info


def test_rejects_non_goal_env():
    with pytest.raises(ValueError, match="achieved_goal"):
        IsSuccessWrapper(gym.make("CartPole-v1"))
