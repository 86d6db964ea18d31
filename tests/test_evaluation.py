import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import TD3, HerReplayBuffer
from stable_baselines3.common.env_util import make_vec_env

import sb3_gcsl.envs  # noqa: F401
from sb3_gcsl.common.evaluation import GoalEvalCallback, evaluate_goal_policy
from tests.goal_envs import PointGoalEnv


class StepCountingModel:
    """Moves straight to the goal and records the recurrent state it is given, like a horizon-conditioned policy."""

    def __init__(self):
        self.states = []

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        steps = np.zeros(len(episode_start), dtype=int) if state is None else state.copy()
        steps[episode_start] = 0
        self.states.append(steps.copy())
        direction = obs["desired_goal"] - obs["achieved_goal"]
        return np.clip(direction / 0.15, -1, 1), steps + 1


@pytest.mark.parametrize("n_envs", [1, 3])
def test_evaluate_goal_policy_vec_env(n_envs):
    env = make_vec_env("PointGoal-v0", n_envs=n_envs, seed=0)
    model = StepCountingModel()
    result = evaluate_goal_policy(model, env, n_eval_episodes=7)
    assert result["successes"].shape == result["final_distances"].shape == result["episode_lengths"].shape == (7,)
    assert result["success_rate"] == 1.0
    assert result["final_distance"] < PointGoalEnv.threshold
    # The step counter restarts at each episode start (episodes last 20 steps)
    assert max(int(s.max()) for s in model.states) == 19


def test_final_distance_from_terminal_observation_and_threshold():
    class RandomModel:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.array([env.action_space.sample()]), state

    env = gym.make("PointGoal-v0")
    env.action_space.seed(0)
    result = evaluate_goal_policy(RandomModel(), env, n_eval_episodes=4, distance_threshold=10.0)
    assert result["success_rate"] == 1.0 and result["final_distance"] > 0
    with pytest.raises(ValueError, match="n_eval_episodes"):
        evaluate_goal_policy(RandomModel(), env, n_eval_episodes=0)


@pytest.mark.slow
def test_goal_eval_callback_with_td3_her(tmp_path):
    env = gym.make("GoalLunarLanderContinuous-v0")
    model = TD3(
        "MultiInputPolicy",
        env,
        replay_buffer_class=HerReplayBuffer,
        learning_starts=100,
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    callback = GoalEvalCallback(
        gym.make("GoalLunarLanderContinuous-v0"),
        n_eval_episodes=2,
        eval_freq=100,
        log_path=str(tmp_path),
        best_model_save_path=str(tmp_path),
        verbose=0,
    )
    model.learn(200, callback=callback)
    data = np.load(tmp_path / "evaluations.npz")
    np.testing.assert_array_equal(data["timesteps"], [100, 200])
    assert data["final_distances"].shape == (2, 2) and data["successes"].shape == (2, 2)
    csv = np.loadtxt(tmp_path / "evaluations.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(csv[:, 2], data["final_distance"], atol=1e-6)
    assert (tmp_path / "evaluations.csv").read_text().splitlines()[0] == "timesteps,success_rate,final_distance"
    assert (tmp_path / "best_model.zip").exists()
    assert callback.last_result["final_distances"].shape == (2,)


def test_goal_eval_callback_is_exported():
    import sb3_gcsl

    assert sb3_gcsl.GoalEvalCallback is GoalEvalCallback and "GoalEvalCallback" in sb3_gcsl.__all__
