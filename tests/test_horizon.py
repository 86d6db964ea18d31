"""Time-varying (horizon-conditioned) policies: the remaining horizon in training and acting."""

import json
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
import onnxruntime as ort
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy

from sb3_gcsl import GCSL, export_onnx
from tests.goal_envs import PointGoalEnv, small_gcsl_kwargs

HORIZON_KWARGS = small_gcsl_kwargs(policy_kwargs=dict(horizon_conditioned=True))


def test_max_horizon_from_time_limit():
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **HORIZON_KWARGS)
    assert model.policy.max_horizon == 20
    # the horizon is an input: the same observation with other horizons gives other logits
    obs, _ = model.policy.obs_to_tensor(gym.make("PointGoal-v0").reset(seed=0)[0])
    logits = [model.policy(obs, th.tensor([h])) for h in (1, 20)]
    assert not th.allclose(*logits)


def test_no_time_limit_needs_max_horizon():
    with pytest.raises(ValueError, match="max_horizon"):
        GCSL("MultiInputPolicy", PointGoalEnv(), **HORIZON_KWARGS)
    model = GCSL(
        "MultiInputPolicy",
        PointGoalEnv(),
        **small_gcsl_kwargs(policy_kwargs=dict(horizon_conditioned=True, max_horizon=9)),
    )
    assert model.policy.max_horizon == 9


def test_predict_counts_steps_in_state(monkeypatch):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **HORIZON_KWARGS)
    seen = []
    act = model.policy.act
    monkeypatch.setattr(
        model.policy,
        "act",
        lambda obs, horizons, *args: seen.append(horizons.tolist()) or act(obs, horizons, *args),
    )
    vec_env = make_vec_env("PointGoal-v0", n_envs=2)
    obs = vec_env.reset()
    _, state = model.predict(obs)
    assert state.tolist() == [1, 1]
    _, state = model.predict(obs, state=np.array([5, 19]))
    _, state = model.predict(obs, state=state, episode_start=np.array([True, False]))
    assert state.tolist() == [1, 21]
    assert seen == [[20, 20], [15, 1], [20, 1]]


def test_training_uses_relabeled_horizons_and_rollouts_remaining_steps(monkeypatch):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **HORIZON_KWARGS)
    rollout_horizons, train_horizons = [], []
    act, forward = model.policy.act, model.policy.forward
    monkeypatch.setattr(model.policy, "act", lambda obs, h, *args: rollout_horizons.append(int(h[0])) or act(obs, h, *args))
    monkeypatch.setattr(model.policy, "forward", lambda obs, h=None: train_horizons.append(h) or forward(obs, h))
    model.learn(100)
    # after the 40 random steps the rollouts command 20, 19, ..., 1 steps left in each episode
    assert rollout_horizons == list(range(20, 0, -1)) * 3
    horizons = th.cat([h for h in train_horizons if h is not None and len(h) == 32])
    assert horizons.min() >= 1 and horizons.max() <= 20 and len(horizons.unique()) > 5


def test_evaluate_after_load(tmp_path):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **HORIZON_KWARGS).learn(100)
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")
    env = make_vec_env("PointGoal-v0", n_envs=2, seed=1)
    assert evaluate_policy(loaded, env, n_eval_episodes=4) == evaluate_policy(
        model, make_vec_env("PointGoal-v0", n_envs=2, seed=1), n_eval_episodes=4
    )


def test_predict_without_state_counts_steps_itself(monkeypatch):
    """``predict(obs)`` with no state: the policy counts steps, restarting at a new goal or after max_horizon."""
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **HORIZON_KWARGS)
    seen = []
    act = model.policy.act
    monkeypatch.setattr(
        model.policy, "act", lambda obs, horizons, *args: seen.append(int(horizons[0])) or act(obs, horizons, *args)
    )
    env = gym.make("PointGoal-v0")
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        model.predict(obs)
    obs, _ = env.reset()  # a new goal: a new episode
    for _ in range(22):  # more than max_horizon = 20 calls with the same goal: the count wraps
        model.predict(obs)
    model.predict(obs, episode_start=np.array([True]))
    assert seen == [20, 19, 18, *range(20, 0, -1), 20, 19, 20]


def test_readme_loop_matches_evaluate_goal_policy():
    """The README's loop (``predict(obs)``, no state) acts exactly as ``evaluate_goal_policy``, which feeds back state."""
    from sb3_gcsl.common.evaluation import evaluate_goal_policy

    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **HORIZON_KWARGS).learn(600)
    expected = evaluate_goal_policy(model, make_vec_env("PointGoal-v0", n_envs=1, seed=3), n_eval_episodes=10)
    env = gym.make("PointGoal-v0")
    obs, _ = env.reset(seed=3)
    successes, distances = [], []
    while len(successes) < 10:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            successes.append(info["is_success"])
            distances.append(info["distance"])
            obs, _ = env.reset()
    assert successes == expected["successes"].tolist()
    assert np.allclose(distances, expected["final_distances"])


def test_thermometer_horizon_encoding(tmp_path):
    """The authors' "reverse temperature" encoding: entry i of a max_horizon-long 0/1 vector is 1[i >= h]."""
    kwargs = {**HORIZON_KWARGS, "policy_kwargs": dict(horizon_conditioned=True, horizon_encoding="thermometer", net_arch=[32])}
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **kwargs).learn(100)
    encoded = model.policy.encode_horizons(th.tensor([1, 5, 20]))
    assert encoded.shape == (3, 20)
    assert encoded.sum(dim=1).tolist() == [19, 15, 0]
    assert encoded[1, :5].sum() == 0 and encoded[1, 5:].all()
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")
    assert loaded.policy.horizon_encoding == "thermometer"
    obs = gym.make("PointGoal-v0").reset(seed=0)[0]
    assert np.array_equal(model.predict(obs, deterministic=True)[0], loaded.predict(obs, deterministic=True)[0])
    with pytest.raises(ValueError, match="horizon_encoding must be one of"):
        GCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(horizon_conditioned=True, horizon_encoding="onehot"))


@pytest.mark.parametrize("time_limit, conditioned", [(True, True), (False, False)])
def test_the_horizon_input_is_decided_at_construction_and_saved(time_limit, conditioned, tmp_path, capsys):
    env = gym.make("PointGoal-v0") if time_limit else PointGoalEnv()
    model = GCSL("MultiInputPolicy", env, verbose=1, **small_gcsl_kwargs())
    assert model.policy.horizon_conditioned is conditioned and model.horizon == (20 if time_limit else None)
    assert ("Time-varying policy" if conditioned else "Time-invariant policy") in capsys.readouterr().out
    model.save(tmp_path / "model")
    with zipfile.ZipFile(tmp_path / "model.zip") as archive:
        saved = json.loads(archive.read("data"))["policy_kwargs"]
    assert f'"horizon_conditioned": {str(conditioned).lower()}' in json.dumps(saved)
    # Loaded with the other kind of env (a time limit added or taken away), the model keeps its inputs
    other = PointGoalEnv() if time_limit else gym.make("PointGoal-v0")
    assert GCSL.load(tmp_path / "model", env=other).policy.horizon_conditioned is conditioned


def test_the_time_limit_is_read_in_one_place():
    # GCSL.horizon resolves T; every other use (the buffer, WGCSL, predict, the offline loop) reads that property
    root = Path(__file__).resolve().parents[1] / "sb3_gcsl"
    calls = {str(path.relative_to(root)): path.read_text().count("time_limit(") for path in root.rglob("*.py")}
    assert {path: count for path, count in calls.items() if count} == {"common/horizon.py": 1, "gcsl/gcsl.py": 1}


def test_acting_commands_at_most_max_command_horizon(tmp_path):
    """Episodes shorter than the time limit (offline data) teach no longer horizon: acting caps the command there."""
    kwargs = small_gcsl_kwargs(policy_kwargs=dict(max_command_horizon=8))
    model = GCSL("MultiInputPolicy", gym.make("PointGoal-v0"), **kwargs)
    policy = model.policy
    assert policy.max_horizon == 20 and policy.command_cap == 8
    assert policy.remaining_horizons(np.array([0, 11, 12, 19, 30])).tolist() == [8, 8, 8, 1, 1]
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")
    assert loaded.policy.max_command_horizon == 8
    # The ONNX graph caps the remaining horizon it is given as predict does
    export_onnx(model, tmp_path / "policy.onnx")
    env = gym.make("PointGoal-v0")
    observations = [env.reset(seed=seed)[0] for seed in range(30)]
    batch = {key: np.stack([obs[key] for obs in observations]) for key in observations[0]}
    session = ort.InferenceSession(str(tmp_path / "policy.onnx"), providers=["CPUExecutionProvider"])
    at_start = np.full(len(observations), 20, dtype=np.float32)
    capped = np.full(len(observations), 8, dtype=np.float32)
    (uncapped_actions,) = session.run(["action"], {**batch, "remaining_horizon": at_start})
    (capped_actions,) = session.run(["action"], {**batch, "remaining_horizon": capped})
    np.testing.assert_array_equal(uncapped_actions, capped_actions)
    np.testing.assert_array_equal(uncapped_actions, model.predict(batch, deterministic=True)[0])


@pytest.mark.parametrize("value, error", [(0, ValueError), (2.5, TypeError)])
def test_max_command_horizon_is_checked(value, error):
    with pytest.raises(error, match="max_command_horizon"):
        GCSL("MultiInputPolicy", gym.make("PointGoal-v0"), policy_kwargs=dict(max_command_horizon=value))


def test_relabel_discount_auto_is_wgcsls_gamma():
    """``relabel_discount="auto"``: 1 - 1/T from the env's time limit (PointGoal-v0: 20 steps), saved resolved."""
    model = GCSL("MultiInputPolicy", "PointGoal-v0", replay_buffer_kwargs=dict(relabel_discount="auto"))
    assert model.replay_buffer.relabel_discount == pytest.approx(0.95)
    assert model.replay_buffer_kwargs["relabel_discount"] == pytest.approx(0.95)
    assert GCSL("MultiInputPolicy", "PointGoal-v0").replay_buffer.relabel_discount is None
