"""save / load of models and replay buffers."""

import gymnasium as gym
import numpy as np
import pytest

from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs

SMALL = small_gcsl_kwargs()


def observations(env_id: str, n: int = 20) -> list[dict[str, np.ndarray]]:
    env = gym.make(env_id)
    return [env.reset(seed=seed)[0] for seed in range(n)]


@pytest.mark.parametrize("env_id", ["PointGoal-v0", "PointGoalDiscrete-v0"])
def test_identical_predictions_and_settings(tmp_path, env_id):
    settings = dict(
        exploration_alpha=0.5,
        exploration_epsilon=0.1,
        replay_buffer_kwargs=dict(max_relabel_horizon=7),
        policy_kwargs=dict(net_arch=[32, 16], n_bins=[3, 5], discretization="factorized", horizon_conditioned=True),
    )
    model = GCSL("MultiInputPolicy", env_id, seed=0, **small_gcsl_kwargs(**settings)).learn(150)
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")  # no env needed, as rl_zoo3's enjoy does
    for obs in observations(env_id):
        assert np.array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    policy = loaded.policy
    assert (loaded.exploration_alpha, loaded.exploration_epsilon) == (0.5, 0.1)
    assert loaded.replay_buffer.max_relabel_horizon == 7
    assert policy.net_arch == [32, 16] and policy.horizon_conditioned and policy.max_horizon == 20
    if env_id == "PointGoal-v0":
        assert policy.discretizer.sizes == [3, 5] and not policy.discretizer.joint


def test_continue_training(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).learn(100)
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model", env=gym.make("PointGoal-v0"))
    updates = loaded._n_updates
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded.num_timesteps == 200
    assert loaded._n_updates == updates + 100


def test_replay_buffer_round_trip(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, train_freq=10, **SMALL).learn(130)  # stops mid-episode
    buffer = model.replay_buffer
    model.save_replay_buffer(tmp_path / "buffer")
    fresh = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL)
    with pytest.warns(UserWarning, match="ended early"):
        fresh.load_replay_buffer(tmp_path / "buffer")
    loaded = fresh.replay_buffer
    assert loaded.pos == buffer.pos == 130
    for key in buffer.observations:
        assert np.array_equal(loaded.observations[key], buffer.observations[key])
    assert np.array_equal(loaded.actions, buffer.actions)
    assert np.array_equal(loaded.next_achieved_goals, buffer.next_achieved_goals)
    # the 6 finished episodes keep their relabeling; the 10 steps of the running one became a short episode
    assert np.array_equal(loaded.steps_to_end[:120], buffer.steps_to_end[:120])
    assert loaded.steps_to_end[120:130, 0].tolist() == list(range(10, 0, -1))
    fresh.learn(40)
    assert fresh.replay_buffer.pos == 130 + 40


@pytest.mark.parametrize("infinite_alpha_first", [False, True])
def test_exploration_settings_are_live(tmp_path, infinite_alpha_first):
    """The model owns its exploration settings: changing them after construction or load takes effect at once."""
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).learn(100)
    model.save(tmp_path / "model")
    model = GCSL.load(tmp_path / "model", env=gym.make("PointGoal-v0"))
    model.random_exploration_steps = 0

    def collected_actions(alpha: float) -> np.ndarray:
        model.exploration_alpha = alpha
        model.learn(60, reset_num_timesteps=False)
        return model.replay_buffer.actions[model.replay_buffer.pos - 60 : model.replay_buffer.pos, 0]

    greedy_then_uniform = [float("inf"), 0.0] if infinite_alpha_first else [0.0, float("inf")]
    actions = dict(zip(greedy_then_uniform, map(collected_actions, greedy_then_uniform), strict=True))
    # alpha = 0 is uniform over the 9 bins; alpha = inf is the argmax, which a 100-step policy repeats a lot
    assert len(np.unique(actions[0.0], axis=0)) >= 7
    assert len(np.unique(actions[float("inf")], axis=0)) < len(np.unique(actions[0.0], axis=0))
