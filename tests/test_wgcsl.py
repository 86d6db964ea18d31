"""WGCSL (sb3_gcsl.WGCSL): the buffer's next states, the value targets, the weights, save / load and short runs."""

import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.vec_env import VecEnv, VecNormalize

import sb3_gcsl.envs  # noqa: F401  (registers GoalFourRooms-v0)
from sb3_gcsl import GCSL, WGCSL, GCSLReplayBuffer, WGCSLPolicy
from sb3_gcsl.common.advantage_weights import AdvantageQueue
from tests.goal_envs import small_gcsl_kwargs
from tests.zoo_runs import train_and_enjoy

CONF = Path(__file__).resolve().parents[1] / "zoo_hyperparams" / "wgcsl.yml"

STEP = np.array([1.0, 0.0], dtype=np.float32)  # from a state to the next one
GOAL_SPACE = spaces.Box(-100.0, 100.0, (2,), np.float32)
OBS_SPACE = spaces.Dict({"observation": GOAL_SPACE, "achieved_goal": GOAL_SPACE, "desired_goal": GOAL_SPACE})


def fill(buffer: GCSLReplayBuffer, lengths: list[list[int]]) -> None:
    """
    Store episodes of the given lengths, one list per env column (the same number of steps in each): the state of step t
    of episode e in column c is (t, 10 c + e), as observation and as achieved goal.
    """
    schedules = [
        [(t, 10 * c + e, t == n - 1) for e, n in enumerate(column) for t in range(n)] for c, column in enumerate(lengths)
    ]
    for step in range(len(schedules[0])):
        state = np.array([column[step][:2] for column in schedules], dtype=np.float32)
        obs = {"observation": state, "achieved_goal": state, "desired_goal": np.zeros_like(state)}
        next_obs = {key: value + STEP for key, value in obs.items()}
        done = np.array([column[step][2] for column in schedules])
        buffer.add(obs, next_obs, np.zeros((len(lengths), 2)), np.zeros(len(lengths)), done, [{}] * len(lengths))


def test_sample_with_next():
    # 2 columns of 9 rows for 11 steps: rows wrap around and the first episodes are partly overwritten
    buffer = GCSLReplayBuffer(18, OBS_SPACE, spaces.Box(-1.0, 1.0, (2,)), n_envs=2, relabel_discount=0.9)
    lengths = [[4, 3, 4], [1, 5, 5]]
    fill(buffer, lengths)
    batch, following = buffer.sample_with_next(2000)
    states = batch.observations["observation"].numpy()
    horizons = batch.horizons.numpy()
    has_next = following.has_next.numpy()
    last_step = np.array([t == lengths[int(code) // 10][int(code) % 10] - 1 for t, code in states])
    assert has_next.dtype == np.bool_
    np.testing.assert_array_equal(has_next, ~last_step)
    assert last_step.any() and (horizons[last_step] == 1).all()  # a last step relabels only with its next state
    # s_{t+1} is the next step of the same episode, wherever the rows wrapped, with the same goal
    np.testing.assert_array_equal(following.observations["observation"].numpy()[has_next], states[has_next] + STEP)
    np.testing.assert_array_equal(following.observations["desired_goal"].numpy(), batch.observations["desired_goal"].numpy())
    # unnormalized goals: the relabeled goal h steps after s_t, and the achieved goal of s_{t+1}
    np.testing.assert_array_equal(following.goals, states + np.stack([horizons, 0 * horizons], axis=1))
    np.testing.assert_array_equal(following.achieved_goals, states + STEP)
    np.testing.assert_allclose(batch.weights.numpy(), 0.9**horizons, rtol=1e-6)


def small_wgcsl(env: str | gym.Env | VecEnv = "PointGoal-v0", **overrides: Any) -> WGCSL:
    return WGCSL("MultiInputPolicy", env, seed=0, **small_gcsl_kwargs(**overrides))


def test_defaults_and_checks():
    model = small_wgcsl()  # 20-step episodes
    assert model.gamma == pytest.approx(0.95) and model.replay_buffer.relabel_discount == pytest.approx(0.95)
    assert isinstance(model.policy, WGCSLPolicy) and model.policy.value_net_arch == [32]
    model = small_wgcsl(gamma=0.9, replay_buffer_kwargs=dict(relabel_discount=None))
    assert model.gamma == 0.9 and model.replay_buffer.relabel_discount is None
    for name, value in (("best_advantage_percentile", 120.0), ("gamma", 1.0), ("tau", 0.0), ("advantage_clip", math.nan)):
        with pytest.raises(ValueError, match=name):
            small_wgcsl(**{name: value})


def test_advantage_queue_is_a_fifo():
    queue = AdvantageQueue(4)
    queue.add(th.tensor([1.0, 2.0, 3.0]))
    queue.add(th.tensor([10.0, 20.0]))  # 1.0 drops out
    assert [queue.percentile(q).item() for q in (0, 25, 50, 75, 100)] == [2.0, 2.0, 3.0, 10.0, 20.0]
    queue.add(th.arange(6.0))  # more than the capacity: the last 4 stay
    assert sorted(queue.values.tolist()) == [2.0, 3.0, 4.0, 5.0]


def test_sample_weights():
    # The percentile jumps to its final 50 at the first step; the threshold is then the 3rd of the 6 sorted advantages
    model = small_wgcsl(best_advantage_percentile=50.0, best_advantage_percentile_step=100.0)
    advantages = th.tensor([-3.0, -1.0, 0.0, 0.5, 3.0, 5.0])
    relabel_weights = 0.9 ** th.arange(1.0, 7.0)  # gamma^h
    weights, threshold = model._sample_weights(relabel_weights, advantages)
    assert threshold.item() == 0.0 and model.advantage_percentile == 50.0
    exp_clipped = th.tensor([math.exp(-3), math.exp(-1), 1.0, math.exp(0.5), 10.0, 10.0])  # exp(3), exp(5) > 10
    kept = th.tensor([0.05, 0.05, 1.0, 1.0, 1.0, 1.0])
    th.testing.assert_close(weights, relabel_weights * exp_clipped * kept)

    # Temperature, clip and filter weight are read at every step; the queue now holds both batches
    model.advantage_beta, model.advantage_clip, model.filtered_weight = 0.5, 2.0, 0.0
    weights, threshold = model._sample_weights(th.ones(6), advantages + 1.0)
    assert threshold.item() == 0.5  # 6th of the 12 sorted values -3, -2, -1, 0, 0, 0.5, 1, ...
    exp_clipped = th.tensor([math.exp(-1), 1.0, math.exp(0.5), 2.0, 2.0, 2.0])  # exp(0.75) > 2
    th.testing.assert_close(weights, exp_clipped * th.tensor([0.0, 0.0, 1.0, 1.0, 1.0, 1.0]))


@pytest.mark.parametrize("distance_threshold", [None, 1.5])
def test_td_targets(monkeypatch, distance_threshold):
    model = small_wgcsl(gamma=0.5, distance_threshold=distance_threshold)

    # A known target value: V_target(s, g) = t + g_t / 100 for the state (t, code) of fill(), goal (g_t, code)
    def target_value(obs: dict[str, th.Tensor], target: bool = False) -> th.Tensor:
        assert target
        return obs["observation"][:, 0] + obs["desired_goal"][:, 0] / 100

    monkeypatch.setattr(model.policy, "value", target_value)
    buffer = GCSLReplayBuffer(18, OBS_SPACE, spaces.Box(-1.0, 1.0, (2,)), n_envs=2)
    fill(buffer, [[4, 3, 4], [1, 5, 5]])
    batch, following = buffer.sample_with_next(2000)
    states, horizons = batch.observations["observation"].numpy(), batch.horizons.numpy()
    has_next = following.has_next.numpy()

    # s_{t+1} is one step from s_t and the goal h steps: distance h - 1; the env's compute_reward has radius 0.1
    rewards = (horizons - 1 <= (distance_threshold or 0.0)).astype(np.float32)
    next_values = np.where(has_next, states[:, 0] + 1 + (states[:, 0] + horizons) / 100, 0.0)
    expected = np.clip(rewards + 0.5 * next_values, 0.0, 2.0)  # 1 / (1 - gamma) = 2
    assert (expected == 2.0).any() and (expected < 2.0).any() and (rewards == 0).any()
    np.testing.assert_allclose(model._td_targets(following).numpy(), expected, rtol=1e-6)

    if distance_threshold is None:
        # An env without compute_reward: exact equality, with a warning for continuous goals
        monkeypatch.setattr(model.env, "has_attr", lambda name: False)
        with pytest.warns(UserWarning, match="equals it exactly"):
            np.testing.assert_allclose(model._td_targets(following).numpy(), expected, rtol=1e-6)


def test_save_load(tmp_path):
    env = gym.make("PointGoal-v0")
    # every env step's gradient step after each episode, so that the count below is exact
    model = small_wgcsl(policy_kwargs=dict(value_net_arch=[16, 8]), gradient_steps=-1).learn(150)
    model.save(tmp_path / "model")
    loaded = WGCSL.load(tmp_path / "model")  # no env needed, as rl_zoo3's enjoy does
    assert loaded.policy.value_net_arch == [16, 8]
    assert (loaded.gamma, loaded.tau, loaded.advantage_percentile) == (model.gamma, model.tau, model.advantage_percentile)
    saved, restored = model.policy.state_dict(), loaded.policy.state_dict()
    assert any(key.startswith("value_net_target.") for key in saved) and saved.keys() == restored.keys()
    for key, value in saved.items():
        assert th.equal(value, restored[key]), key
    optimizer = loaded.policy.optimizer.state_dict()
    assert (
        len(optimizer["param_groups"]) == 2
        and optimizer["state"].keys() == model.policy.optimizer.state_dict()["state"].keys()
    )

    # predict is GCSL's: a GCSL policy with the same actor weights acts the same
    gcsl = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **small_gcsl_kwargs())
    gcsl.policy.load_state_dict(saved, strict=False)
    observations = [env.reset(seed=seed)[0] for seed in range(20)]
    for obs in observations:
        action = model.predict(obs, deterministic=True)[0]
        assert np.array_equal(action, loaded.predict(obs, deterministic=True)[0])
        assert np.array_equal(action, gcsl.predict(obs, deterministic=True)[0])

    with pytest.raises(ValueError, match="no env"):
        loaded._goal_rewards(np.zeros((2, 2)), np.ones((2, 2)))
    loaded = WGCSL.load(tmp_path / "model", env=env)
    updates = loaded._n_updates
    loaded.learn(100, reset_num_timesteps=False)
    assert loaded._n_updates == updates + 100


@pytest.mark.parametrize(
    "make_env",
    [
        lambda: "GoalFourRooms-v0",
        lambda: "PointGoalDiscrete-v0",
        lambda: VecNormalize(make_vec_env("PointGoal-v0", n_envs=2, seed=0)),
    ],
    ids=["GoalFourRooms-v0", "PointGoalDiscrete-v0", "PointGoal-v0-2envs-VecNormalize"],
)
def test_runs(make_env):
    model = small_wgcsl(make_env(), learning_starts=100, random_exploration_steps=150).learn(300)
    assert model._n_updates > 0 and model.advantage_percentile > 0
    model.train(gradient_steps=5, batch_size=32)
    logged = model.logger.name_to_value
    for key in ("loss", "value_loss", "mean_weight", "advantage_threshold"):
        assert np.isfinite(logged[f"train/{key}"]), key
    assert 0.0 < logged["train/mean_weight"] <= 10.0


@pytest.mark.slow
def test_rl_zoo3_train_and_enjoy(tmp_path):
    assert train_and_enjoy("wgcsl", tmp_path).is_file()


def test_the_point_maze_entry_takes_a_gradient_step_every_2_env_steps(tmp_path):
    # wgcsl.yml's PointMaze_UMaze-v3 entry (docs/robotics.md): train_freq 2, gradient_steps 1, from the first finished
    # episode (300 steps) on
    command = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "wgcsl", "--env", "PointMaze_UMaze-v3", "--gym-packages",
        "sb3_gcsl.envs", "gymnasium_robotics", "--num-threads", "1", "-conf", str(CONF), "-n", "700", "--seed", "0",
        "--eval-freq", "-1", "-params", "learning_starts:100",
    ]  # fmt: skip
    result = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    model = WGCSL.load(tmp_path / "logs" / "wgcsl" / "PointMaze_UMaze-v3_1" / "PointMaze_UMaze-v3.zip")
    assert (model.train_freq.frequency, model.train_freq.unit.value, model.gradient_steps) == (2, "step", 1)
    assert model._n_updates == len(range(300, 701, 2))  # after env steps 300, 302, ..., 700
