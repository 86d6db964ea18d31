"""``policy_kwargs=dict(deterministic_action="mean")``: greedy actions are the categorical's expected action."""

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from gymnasium import spaces

import sb3_gcsl.envs  # noqa: F401  (registers the paper's env ids)
from sb3_gcsl import GCSL, export_onnx
from sb3_gcsl.common.discretization import ActionDiscretizer
from tests.test_export_onnx import N_OBSERVATIONS, _model, _observations, _onnx_actions


@pytest.mark.parametrize("discretization", ["joint", "factorized"])
def test_the_mean_weighs_each_action_by_its_probability(discretization):
    discretizer = ActionDiscretizer(spaces.Box(-1.0, 1.0, (2,)), [3, 5], discretization)
    logits = th.randn(4, discretizer.n_logits, generator=th.Generator().manual_seed(0))
    if discretization == "joint":  # every (bin, bin) pair's action times its probability
        labels = th.tensor([[i, j] for i in range(3) for j in range(5)])
        expected = th.softmax(logits, dim=1) @ discretizer.labels_to_actions(labels)
    else:  # per dimension: the bins' values times their probabilities
        first, second = th.softmax(logits[:, :3], dim=1), th.softmax(logits[:, 3:], dim=1)
        expected = th.stack([first @ th.tensor([-1.0, 0.0, 1.0]), second @ th.linspace(-1, 1, 5)], dim=1)
    assert th.allclose(discretizer.mean(logits), expected, atol=1e-6)
    # a certain categorical's mean is its mode
    certain = th.full_like(logits, -1e4)
    certain[:, 0] = 1e4
    if discretization == "factorized":
        certain[:, 3] = 1e4
    assert th.equal(discretizer.mean(certain), discretizer.labels_to_actions(discretizer.mode(certain)))


@pytest.mark.parametrize("discretization", ["joint", "factorized"])
def test_predict_save_load_and_onnx_act_with_the_mean(discretization, tmp_path):
    env = gym.make("GoalPusher-v0")
    observations = _observations(env)
    model = _model(env, observations, deterministic_action="mean", discretization=discretization, n_bins=5)
    policy = model.policy
    obs_tensor, _ = policy.obs_to_tensor(observations)
    horizons = th.full((N_OBSERVATIONS,), float(policy.max_horizon))
    with th.no_grad():
        mean = policy.discretizer.mean(policy(obs_tensor, horizons)).numpy()
    actions, _ = model.predict(observations, deterministic=True)
    np.testing.assert_allclose(actions, policy.to_env_actions(mean), atol=1e-6)
    assert len(np.unique(actions.round(3), axis=0)) > N_OBSERVATIONS // 2  # the mean is not on the bins
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model", env=env)
    assert loaded.policy.deterministic_action == "mean"
    np.testing.assert_array_equal(loaded.predict(observations, deterministic=True)[0], actions)
    export_onnx(model, tmp_path / "policy.onnx")
    inputs = {**observations, "remaining_horizon": horizons.numpy()}
    np.testing.assert_allclose(_onnx_actions(tmp_path / "policy.onnx", inputs), actions, atol=1e-5)


def test_the_mean_needs_a_categorical_head_over_box_actions():
    for env_id, policy_kwargs in (
        ("GoalLunarLander-v0", {}),  # Discrete actions
        ("GoalPusher-v0", dict(action_head="gaussian")),  # the Gaussian's greedy action is already its mean
    ):
        with pytest.raises(ValueError, match='deterministic_action="mean"'):
            GCSL("MultiInputPolicy", env_id, policy_kwargs=dict(deterministic_action="mean", **policy_kwargs))
    with pytest.raises(ValueError, match="deterministic_action must be one of"):
        GCSL("MultiInputPolicy", "GoalPusher-v0", policy_kwargs=dict(deterministic_action="median"))
