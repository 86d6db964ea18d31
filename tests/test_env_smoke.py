"""GCSL trains end to end on each of the paper's envs (a smoke test, not a learning test)."""

import gymnasium as gym
import pytest

import sb3_gcsl.envs  # noqa: F401  (registers the ids)
from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs


@pytest.mark.parametrize("env_id", ["GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0", "GoalLunarLanderContinuous-v0"])
def test_gcsl_trains_and_acts(env_id):
    env = gym.make(env_id)
    # A small network and batch: this checks the env works with GCSL, not learning speed
    model = GCSL(
        "MultiInputPolicy",
        env,
        seed=0,
        **small_gcsl_kwargs(learning_starts=100, random_exploration_steps=100, policy_kwargs={"net_arch": [32, 32]}),
    )
    model.learn(300)
    assert model._n_updates == 200
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    env.close()
