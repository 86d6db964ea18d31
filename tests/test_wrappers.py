import gymnasium as gym
import numpy as np
import pytest

from sb3_gcsl.envs.wrappers import IsSuccessWrapper, make_goal_env

pytestmark = pytest.mark.usefixtures("robotics_envs")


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


class ZeroPolicy:
    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros((len(obs["observation"]), 2), dtype=np.float32), state


def test_plain_point_maze_needs_the_wrapper_for_success_rates():
    # What docs/usage.md says: plain gym.make("PointMaze_UMaze-v3") trains, but reports info["success"] only, so SB3
    # logs no rollout/success_rate and evaluate_goal_policy refuses it; make_goal_env (IsSuccessWrapper) adds is_success
    from sb3_gcsl import GCSL
    from sb3_gcsl.common.evaluation import evaluate_goal_policy

    plain = gym.make("PointMaze_UMaze-v3", max_episode_steps=20)
    plain.reset(seed=0)
    info = plain.step(np.zeros(2))[-1]
    assert "success" in info and "is_success" not in info
    with pytest.raises(ValueError, match=r"no info\['is_success'\].*make_goal_env"):
        evaluate_goal_policy(ZeroPolicy(), plain, n_eval_episodes=1)
    small = dict(learning_starts=40, policy_kwargs=dict(net_arch=[8]))
    assert len(GCSL("MultiInputPolicy", plain, **small).learn(40).ep_success_buffer) == 0

    wrapped = make_goal_env("PointMaze_UMaze-v3", max_episode_steps=20)
    assert evaluate_goal_policy(ZeroPolicy(), wrapped, n_eval_episodes=2)["successes"].shape == (2,)
    assert len(GCSL("MultiInputPolicy", wrapped, **small).learn(40).ep_success_buffer) == 2
