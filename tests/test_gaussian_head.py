"""The Gaussian action head (``policy_kwargs=dict(action_head="gaussian")``): likelihood, greedy action, exploration,
save/load, ONNX, online and offline learning, and imitation of a continuous controller that 3 bins cannot imitate."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_gcsl.envs  # noqa: F401  (registers the paper's env ids)
from sb3_gcsl import GCSL, WGCSL, export_onnx
from sb3_gcsl.common.action_heads import GaussianHead
from sb3_gcsl.common.evaluation import evaluate_goal_policy
from sb3_gcsl.demonstrations import rollout_episodes
from tests.test_export_onnx import _observations, _onnx_actions, _spread_greedy_actions

GAUSSIAN = {"action_head": "gaussian", "net_arch": [64, 64]}


def test_negative_log_likelihood_is_the_normal_log_density_and_trains_the_std():
    head = GaussianHead(gym.spaces.Box(-1.0, 1.0, (3,), np.float32), log_std_init=-0.5)
    means = th.randn(8, 3, requires_grad=True)
    actions = th.rand(8, 3) * 2 - 1
    nll = head.negative_log_likelihood(means, actions)
    expected = -th.distributions.Normal(means, head.log_std.exp()).log_prob(actions).sum(dim=1)
    th.testing.assert_close(nll, expected)
    nll.mean().backward()
    assert means.grad is not None and head.log_std.grad is not None and head.log_std.grad.abs().sum() > 0
    entropy = th.distributions.Normal(th.zeros(3), head.log_std.exp()).entropy().sum()
    th.testing.assert_close(head.entropy(means), entropy.expand(8))


def test_greedy_action_is_the_mean_and_samples_stay_in_bounds():
    env = gym.make("GoalFourRooms-v0")
    model = GCSL("MultiInputPolicy", env, policy_kwargs=GAUSSIAN, seed=0)
    policy = model.policy
    assert policy.discretizer is None and isinstance(policy.head, GaussianHead)
    observations = _observations(env, 20)
    obs_tensor, _ = policy.obs_to_tensor(observations)
    steps = np.zeros(20, dtype=np.int64)
    with th.no_grad():
        means = policy(obs_tensor, policy.remaining_horizons(steps))
    actions, _ = model.predict(observations, state=steps, deterministic=True)
    np.testing.assert_allclose(actions, policy.to_env_actions(means.clamp(-1, 1).numpy()), rtol=1e-6)
    with th.no_grad():
        samples = policy.act(obs_tensor, policy.remaining_horizons(steps), False, exploration_alpha=0.5)
        uniform = policy.head.sample_uniform(1000)
    assert samples.abs().max() <= 1.0 and not th.allclose(samples, means.clamp(-1, 1))
    assert uniform.min() < -0.9 and uniform.max() > 0.9  # the random phase covers the action space
    with th.no_grad():
        greedy = policy.act(obs_tensor, policy.remaining_horizons(steps), False, exploration_alpha=float("inf"))
    th.testing.assert_close(greedy, means.clamp(-1, 1))


def test_discrete_action_space_is_refused():
    env = gym.make("GoalLunarLander-v0")
    with pytest.raises(ValueError, match="action_head='gaussian' needs a Box action space"):
        GCSL("MultiInputPolicy", env, policy_kwargs=dict(action_head="gaussian"))
    with pytest.raises(ValueError, match="action_head must be one of"):
        GCSL("MultiInputPolicy", env, policy_kwargs=dict(action_head="beta"))


@pytest.mark.parametrize("algo", [GCSL, WGCSL])
def test_learns_online_saves_and_loads(algo, tmp_path):
    env = gym.make("GoalFourRooms-v0")
    model = algo("MultiInputPolicy", env, policy_kwargs=GAUSSIAN, learning_starts=100, random_exploration_steps=200, seed=0)
    model.learn(400)
    assert "train/action_error" in model.logger.name_to_value
    assert model.policy.head.log_std.detach().abs().sum() > 0  # the std is trained
    observations = _observations(env, 10)
    steps = np.arange(10)
    expected, _ = model.predict(observations, state=steps, deterministic=True)
    model.save(tmp_path / "model")
    loaded = algo.load(tmp_path / "model", env=env)
    assert loaded.policy.action_head == "gaussian"
    th.testing.assert_close(loaded.policy.head.log_std, model.policy.head.log_std)
    np.testing.assert_array_equal(loaded.predict(observations, state=steps, deterministic=True)[0], expected)
    loaded.learn(100, reset_num_timesteps=False)


@pytest.mark.parametrize("horizon_conditioned", [False, True])
def test_onnx_actions_equal_predict(horizon_conditioned, tmp_path):
    env = gym.make("GoalPusher-v0")
    observations = _observations(env)
    model = GCSL("MultiInputPolicy", env, policy_kwargs={**GAUSSIAN, "horizon_conditioned": horizon_conditioned}, seed=0)
    _spread_greedy_actions(model.policy, observations)
    path = tmp_path / "policy.onnx"
    export_onnx(model, path)
    steps = np.random.default_rng(0).integers(0, 50, len(observations["observation"]))
    expected, _ = model.predict(observations, state=steps if horizon_conditioned else None, deterministic=True)
    inputs = dict(observations)
    if horizon_conditioned:
        inputs["remaining_horizon"] = model.policy.remaining_horizons(steps).numpy()
    actions = _onnx_actions(path, inputs)
    assert actions.dtype == expected.dtype
    np.testing.assert_allclose(actions, expected, atol=1e-6)
    assert len(np.unique(expected.round(3), axis=0)) > 10  # the greedy actions vary: the comparison means something


class ProportionalController:
    """Moves the point of ``PointGoal-v0`` straight to the goal: the action is the remaining offset in step units."""

    def __init__(self, step_size: float):
        self.step_size = step_size

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        offset = (obs["desired_goal"] - obs["achieved_goal"]) / self.step_size
        return np.clip(offset, -1.0, 1.0).astype(np.float32), state


# Moves of 0.5 per unit action: the 3 bins per axis (-1, 0, 1) step on a grid of 0.5, which a goal is rarely within
# 0.1 of, while the controller's actions shrink as it nears the goal
COARSE_STEP = 0.5


def _offline_success(action_head: str, seed: int = 0) -> float:
    """Success of greedy episodes after offline training on 100 noisy episodes of the controller (seeded)."""
    env = gym.make("PointGoal-v0", step_size=COARSE_STEP, max_episode_steps=10)
    episodes = rollout_episodes(env, ProportionalController(COARSE_STEP), 100, noise=0.2, seed=seed)
    policy_kwargs = dict(action_head=action_head, net_arch=[64, 64], horizon_conditioned=False)
    model = GCSL("MultiInputPolicy", env, policy_kwargs=policy_kwargs, seed=seed)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model.add_demonstrations(episodes)
    # The bin-mapping warning says what to do, and the Gaussian head needs no mapping
    advice = [str(warning.message) for warning in caught if "action_head='gaussian'" in str(warning.message)]
    assert len(advice) == (action_head == "categorical")
    model.train_offline(2_000, log_interval=0)
    env.reset(seed=1000 + seed)
    return evaluate_goal_policy(model, env, n_eval_episodes=100)["success_rate"]


@pytest.mark.slow
def test_offline_imitation_of_a_continuous_controller():
    # Measured (seeds 0, 1, 2): Gaussian head 0.98, 0.97, 0.97; 3 bins 0.07, 0.11, 0.11; a random policy almost 0
    assert _offline_success("gaussian") >= 0.85
    assert _offline_success("categorical") <= 0.3
