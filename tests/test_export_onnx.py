"""export_onnx: onnxruntime, with numpy alone, returns the actions of model.predict(..., deterministic=True)."""

import importlib.util

import gymnasium as gym
import numpy as np
import onnxruntime as ort
import pytest
import torch as th
from stable_baselines3 import TD3

import sb3_gcsl.envs  # noqa: F401  (registers the paper's env ids)
from sb3_gcsl import GCSL, GCSLPolicy, export_onnx

N_OBSERVATIONS = 100


def _make_env(env_id: str, request: pytest.FixtureRequest) -> gym.Env:
    if env_id.startswith("Fetch"):
        request.getfixturevalue("robotics_envs")  # registers gymnasium-robotics (conftest.py)
    return gym.make(env_id)


def _observations(env: gym.Env, n: int = N_OBSERVATIONS) -> dict[str, np.ndarray]:
    """A batch of ``n`` observations, each after a reset and up to 9 uniformly random steps, as a VecEnv returns them."""
    observations = []
    env.action_space.seed(0)
    for i in range(n):
        obs, _ = env.reset(seed=i)
        for _ in range(i % 10):
            obs, *_ = env.step(env.action_space.sample())
        observations.append(obs)
    return {key: np.stack([obs[key] for obs in observations]) for key in observations[0]}


def _spread_greedy_actions(policy: GCSLPolicy, observations: dict[str, np.ndarray]) -> None:
    """
    Fold a standardization of the observations' features into the first layer of an untrained policy, so that its
    greedy action varies over them (at the random init it is about constant, which would make the comparison trivial).
    """
    obs_tensor, _ = policy.obs_to_tensor(observations)
    with th.no_grad():
        features = policy.extract_features(obs_tensor, policy.features_extractor)
        mean, std = features.mean(dim=0), features.std(dim=0).clamp(min=1e-3)
        first_layer = policy.logits_net[0]
        n_features = features.shape[1]  # a horizon-conditioned policy's last input column is h / max_horizon
        first_layer.weight[:, :n_features] /= std
        first_layer.bias -= first_layer.weight[:, :n_features] @ mean


def _model(env: gym.Env, observations: dict[str, np.ndarray], **policy_kwargs) -> GCSL:
    model = GCSL("MultiInputPolicy", env, policy_kwargs={"net_arch": [64, 64], **policy_kwargs}, seed=0)
    _spread_greedy_actions(model.policy, observations)
    return model


def _onnx_actions(path, inputs: dict[str, np.ndarray]) -> np.ndarray:
    session = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    assert [node.name for node in session.get_outputs()] == ["action"]
    assert {node.name for node in session.get_inputs()} == set(inputs)
    (actions,) = session.run(["action"], inputs)
    return actions


def _assert_same_actions(onnx_actions: np.ndarray, expected: np.ndarray, action_space: gym.Space) -> None:
    assert onnx_actions.dtype == expected.dtype == action_space.dtype
    assert onnx_actions.shape == expected.shape == (N_OBSERVATIONS, *action_space.shape)
    np.testing.assert_array_equal(onnx_actions, expected)
    # The comparison means something only when the greedy action varies across the observations
    assert len(np.unique(expected.reshape(N_OBSERVATIONS, -1), axis=0)) > 1
    assert all(action_space.contains(action) for action in onnx_actions)


@pytest.mark.parametrize(
    "env_id", ["GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0", "GoalLunarLanderContinuous-v0", "FetchReach-v4"]
)
def test_onnx_actions_equal_predict(env_id, tmp_path, request):
    env = _make_env(env_id, request)
    observations = _observations(env)
    model = _model(env, observations, horizon_conditioned=False)
    path = tmp_path / "policy.onnx"
    export_onnx(model, path)
    expected, _ = model.predict(observations, deterministic=True)
    _assert_same_actions(_onnx_actions(path, observations), expected, env.action_space)
    env.close()


@pytest.mark.parametrize("env_id", ["GoalFourRooms-v0", "GoalLunarLander-v0"])
def test_onnx_horizon_conditioned(env_id, tmp_path, request):
    env = _make_env(env_id, request)
    observations = _observations(env)
    model = _model(env, observations, horizon_conditioned=True)
    policy = model.policy
    path = tmp_path / "policy.onnx"
    export_onnx(model, path)
    horizons = np.random.default_rng(0).integers(1, policy.max_horizon + 1, N_OBSERVATIONS).astype(np.float32)
    obs_tensor, _ = policy.obs_to_tensor(observations)
    with th.no_grad():
        expected = policy.act(obs_tensor, th.as_tensor(horizons), deterministic=True).numpy()
    expected = policy.to_env_actions(expected)
    onnx_actions = _onnx_actions(path, {**observations, "remaining_horizon": horizons})
    _assert_same_actions(onnx_actions, expected, env.action_space)
    env.close()


_GOAL = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
_GOAL_KEYS = {"observation": _GOAL, "achieved_goal": _GOAL, "desired_goal": _GOAL}


@pytest.mark.parametrize(
    "extra_keys, action_space",
    [
        # An extra Discrete key (one-hot), MultiDiscrete actions
        ({"mode": gym.spaces.Discrete(3)}, gym.spaces.MultiDiscrete([3, 4])),
        # A uint8 image (CNN, divided by 255); SB3 transposes channel-last images, so the policy takes channels first
        ({"image": gym.spaces.Box(0, 255, (1, 36, 36), np.uint8)}, gym.spaces.Discrete(5, start=-2)),
        # Asymmetric float64 bounds: unscaling and clipping in the space's dtype
        ({}, gym.spaces.Box(np.array([0.0, -2.0, -0.5]), np.array([3.0, 1.0, 0.5]), dtype=np.float64)),
    ],
)
def test_onnx_other_spaces(extra_keys, action_space, tmp_path):
    observation_space = gym.spaces.Dict({**_GOAL_KEYS, **extra_keys})
    policy = GCSLPolicy(
        observation_space, action_space, lambda _: 1e-3, net_arch=[64, 64], n_bins=5, discretization="factorized"
    )
    observation_space.seed(0)
    samples = [observation_space.sample() for _ in range(N_OBSERVATIONS)]
    observations = {key: np.stack([sample[key] for sample in samples]) for key in observation_space.spaces}
    _spread_greedy_actions(policy, observations)
    path = tmp_path / "policy.onnx"
    export_onnx(policy, path)
    expected, _ = policy.predict(observations, deterministic=True)
    _assert_same_actions(_onnx_actions(path, observations), expected, action_space)


def test_onnx_single_observation(tmp_path):
    env = gym.make("GoalFourRooms-v0")
    model = _model(env, _observations(env), horizon_conditioned=False)
    path = tmp_path / "policy.onnx"
    export_onnx(model, path)
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    (onnx_action,) = _onnx_actions(path, {key: value[None] for key, value in obs.items()})
    np.testing.assert_array_equal(onnx_action, action)


def test_export_onnx_errors(tmp_path, monkeypatch):
    env = gym.make("GoalFourRooms-v0")
    with pytest.raises(TypeError, match="GCSL model or a GCSLPolicy"):
        export_onnx(TD3("MultiInputPolicy", env, buffer_size=100), tmp_path / "td3.onnx")
    with pytest.raises(TypeError, match="GCSL model or a GCSLPolicy"):
        export_onnx("gcsl_model.zip", tmp_path / "x.onnx")
    model = GCSL("MultiInputPolicy", env, policy_kwargs={"net_arch": [8]})
    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *args: None if name == "onnx" else find_spec(name, *args))
    with pytest.raises(ImportError, match=r"sb3-gcsl\[onnx\]"):
        export_onnx(model, tmp_path / "gcsl.onnx")
