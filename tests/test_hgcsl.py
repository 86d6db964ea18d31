"""HGCSL: subgoal sampling (exact), landmarks, training, acting, save/load and ONNX of both levels."""

import warnings

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.logger import configure
from torch.nn import functional as F

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import HGCSL, GCSLReplayBuffer, HGCSLPolicy
from sb3_gcsl.demonstrations import rollout_episodes
from sb3_gcsl.hgcsl.subgoal_heads import GridHead, MixtureHead, farthest_points
from tests.ogbench_runs import medium_maze_success
from tests.zoo_runs import train_and_enjoy

pytestmark = pytest.mark.filterwarnings("ignore:add_demonstrations mapped")
SMALL = dict(policy_kwargs=dict(net_arch=[16], subgoal_head="landmarks", n_landmarks=8), batch_size=16, subgoal_steps=3)


def labeled(episode_id: int, length: int) -> dict[str, np.ndarray]:
    """Observations (episode id, step index) of an episode of ``length`` steps, its achieved goal the same."""
    label = np.stack([np.full(length + 1, episode_id), np.arange(length + 1)], axis=1).astype(np.float32)
    return {"observation": label, "achieved_goal": label, "desired_goal": np.full_like(label, -7.0)}


@pytest.mark.parametrize("goal_sampling", ["pairs", "future"])
def test_subgoals_are_k_steps_ahead_never_past_the_goal_or_the_end(goal_sampling):
    box = spaces.Box(-1e6, 1e6, (2,), np.float32)
    space = spaces.Dict(observation=box, achieved_goal=box, desired_goal=box)
    buffer = GCSLReplayBuffer(200, space, spaces.Box(-1, 1, (1,)), device="cpu", goal_sampling=goal_sampling)
    lengths = {0: 9, 1: 2, 2: 30, 3: 1}
    buffer.add_episodes([(labeled(i, n), np.full((n, 1), i / 10)) for i, n in lengths.items()])
    k = 4
    low, high, subgoals = buffer.sample_subgoals(20_000, k)
    high_obs = high.observations
    state = low.observations["observation"].numpy()
    ends = np.array([lengths[int(i)] for i in state[:, 0]])
    # The low level: the state k steps later, or the episode's last one; its horizon is that many steps
    low_goal = low.observations["desired_goal"].numpy()
    assert np.all(low_goal[:, 0] == state[:, 0])
    assert np.array_equal(low_goal[:, 1], np.minimum(state[:, 1] + k, ends))
    assert np.array_equal(low.horizons.numpy(), low_goal[:, 1] - state[:, 1])
    assert np.allclose(low.actions.numpy()[:, 0], state[:, 0] / 10)  # the action taken at t
    # The high level: the same states, the pair's goal, and its target min(k, h) steps ahead
    assert np.array_equal(high_obs["observation"].numpy(), state)
    goal = high_obs["desired_goal"].numpy()
    horizons = goal[:, 1] - state[:, 1]
    assert np.array_equal(high.horizons.numpy(), horizons)  # the high level's input h
    assert np.all(goal[:, 0] == state[:, 0]) and np.all(goal[:, 1] <= ends)
    assert np.array_equal(subgoals.numpy()[:, 1], state[:, 1] + np.minimum(k, horizons))
    assert np.all(subgoals.numpy()[:, 0] == state[:, 0])
    # Every case is drawn: a subgoal before the goal, at the goal (h <= k), and cut by the episode's end (low level)
    assert (horizons > k).any() and ((horizons <= k) & (horizons > 0)).any()
    assert (low.horizons.numpy() < k).any()


def test_farthest_points_spread_over_the_points_and_nearest_landmarks():
    rng = np.random.default_rng(0)
    grid = np.stack(np.meshgrid(np.arange(10.0), np.arange(10.0)), axis=-1).reshape(-1, 2)
    chosen = farthest_points(grid, 4, rng)
    # Greedy k-center: every point within twice the best covering radius of 4 centers (about 3.18 here)
    assert np.linalg.norm(grid[:, None] - chosen[None], axis=2).min(axis=1).max() <= 2 * 3.19
    chosen = farthest_points(grid, 100, rng)
    assert len(np.unique(chosen, axis=0)) == 100  # all of them, each once
    assert len(farthest_points(grid[:3], 10, rng)) == 3

    head = HGCSL("MultiInputPolicy", "PointGoal-v0", **SMALL).policy.subgoal_head
    points = rng.uniform(-1, 1, size=(500, 2))
    head.set_landmarks(points, rng)
    assert head.has_landmarks and head.landmarks.shape == (8, 2)
    goals = th.as_tensor(rng.uniform(-1, 1, size=(50, 2)), dtype=th.float32)
    assert th.equal(head.labels(goals), th.cdist(goals, head.landmarks).argmin(dim=1))
    with pytest.raises(ValueError, match="n_landmarks=8"):
        head.set_landmarks(points[:5], rng)


@pytest.fixture(scope="module")
def episodes() -> list[dict]:
    """20 episodes of uniformly random actions on PointGoal-v0 (20 steps each)."""
    return rollout_episodes(gym.make("PointGoal-v0"), None, 20, seed=0)


def test_offline_training_places_landmarks_and_acts_towards_them(episodes, tmp_path):
    model = HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0, **SMALL)
    model.set_logger(configure(str(tmp_path), ["csv"]))
    assert isinstance(model.policy, HGCSLPolicy) and model.policy.horizon_conditioned  # the high level's input
    obs, _ = gym.make("PointGoal-v0").reset(seed=1)
    with pytest.raises(RuntimeError, match="train before acting"):
        model.predict(obs)
    model.train_offline(20, log_interval=0)
    landmarks = model.policy.subgoal_head.landmarks.clone()
    reached = np.concatenate([episode["observations"]["achieved_goal"] for episode in episodes])
    assert all(np.isclose(reached, landmark.numpy(), atol=1e-6).all(axis=1).any() for landmark in landmarks)
    assert th.equal(model.ema_policy.subgoal_head.landmarks, landmarks)  # the moving average's are the same
    model.train_offline(5, log_interval=0)
    assert th.equal(model.policy.subgoal_head.landmarks, landmarks)  # placed once
    logged = pd.read_csv(tmp_path / "progress.csv")
    assert {"train/loss", "train/subgoal_loss", "train/subgoal_accuracy"} <= set(logged.columns)
    action, state = model.predict(obs, deterministic=True)
    assert action.shape == (2,) and state.shape == (1,)  # the steps counted, for the horizon
    # The low level acts towards the most likely landmark at the remaining horizon
    obs_tensor, _ = model.acting_policy.obs_to_tensor(obs)
    horizons = th.tensor([7.0])
    low_obs = model.acting_policy.towards_subgoals(obs_tensor, horizons, deterministic=True)
    best = model.acting_policy.subgoal_logits(obs_tensor, horizons).argmax(dim=1)
    assert th.equal(low_obs["desired_goal"], landmarks[best])
    with pytest.raises(ValueError, match="pass the remaining horizons"):
        model.acting_policy.subgoal_logits(obs_tensor)


def test_online_learning_and_the_horizon_input():
    model = HGCSL("MultiInputPolicy", "PointGoal-v0", learning_starts=60, random_exploration_steps=100, **SMALL)
    policy = model.policy
    # The high level takes h <= T (the env's time limit); the low level's network takes no horizon
    assert policy.horizon_conditioned and policy.max_horizon == 20
    features = policy.features_extractor.features_dim
    assert policy.subgoal_net["mlp"][0].in_features == features + 1 and policy.logits_net[0].in_features == features
    model.learn(200)
    assert policy.ready and model.num_timesteps == 200
    time_invariant = HGCSL("MultiInputPolicy", "PointGoal-v0", **{**SMALL, "policy_kwargs": dict(
        SMALL["policy_kwargs"], horizon_conditioned=False)})  # fmt: skip
    assert time_invariant.policy.subgoal_net["mlp"][0].in_features == features


def check_saved_and_exported_actions(model: HGCSL, folder) -> HGCSL:
    """
    Save, load and export ``model``: the loaded model and the ONNX graph (its inputs the observation keys alone) give
    its greedy actions on a batch of 6 observations.

    :return: the loaded model
    """
    ort = pytest.importorskip("onnxruntime")
    from sb3_gcsl import export_onnx

    model.save(folder / "model.zip")
    loaded = HGCSL.load(folder / "model.zip")
    env = gym.make("PointGoal-v0")
    batch = [env.reset(seed=seed)[0] for seed in range(6)]
    stacked = {key: np.stack([obs[key] for obs in batch]) for key in batch[0]}
    actions = model.predict(stacked, deterministic=True)[0]
    assert np.array_equal(loaded.predict(stacked, deterministic=True)[0], actions)
    export_onnx(model, folder / "model.onnx")
    session = ort.InferenceSession(str(folder / "model.onnx"))
    keys = list(model.observation_space.spaces)
    assert [node.name for node in session.get_inputs()] == [*keys, "remaining_horizon"]  # the high level's
    inputs = {key: stacked[key] for key in keys}
    horizons = np.full(6, model.policy.max_horizon, dtype=np.float32)  # the episodes' first step, as predict's
    assert np.allclose(session.run(None, {**inputs, "remaining_horizon": horizons})[0], actions, atol=1e-6)
    return loaded


def test_save_load_and_onnx_give_the_same_actions(episodes, tmp_path):
    from sb3_gcsl import export_onnx

    model = HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0, **SMALL)
    with pytest.raises(RuntimeError, match="only after training"):
        export_onnx(model, tmp_path / "untrained.onnx")
    model.train_offline(30, log_interval=0)
    loaded = check_saved_and_exported_actions(model, tmp_path)
    assert loaded.subgoal_steps == 3
    assert th.equal(loaded.policy.subgoal_head.landmarks, model.policy.subgoal_head.landmarks)


def test_no_pointer_to_the_flat_gaussian_configuration(episodes):
    short = [dict(observations={k: v[:6] for k, v in e["observations"].items()}, actions=e["actions"][:5]) for e in episodes]
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message="The data's episodes")
        HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", short, **SMALL)


def test_a_gaussian_low_level(episodes, tmp_path):
    settings = {**SMALL, "policy_kwargs": dict(net_arch=[16], action_head="gaussian")}
    model = HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0, **settings)
    assert model.policy.discretizer is None
    model.train_offline(20, log_interval=0)
    check_saved_and_exported_actions(model, tmp_path)


def test_bad_arguments():
    for bad, error in ((0, ValueError), (2.5, TypeError)):
        with pytest.raises(error, match="subgoal_steps"):
            HGCSL("MultiInputPolicy", "PointGoal-v0", subgoal_steps=bad)
    with pytest.raises(ValueError, match="n_landmarks"):
        HGCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(n_landmarks=1))


def test_the_mixture_head_density_and_greedy_subgoal():
    head = MixtureHead(goal_dim=2, n_components=2)
    achieved = th.tensor([[1.0, 1.0]])
    # Two components around offsets (+1, 0) and (0, -1) of the achieved goal, the second more likely, std e^0 = 1
    outputs = th.tensor([[0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0]])
    subgoal = th.tensor([[2.0, 0.5]])
    weights = th.softmax(th.tensor([0.0, 2.0]), dim=0)
    normal = th.distributions.Normal
    densities = th.stack(
        [
            normal(th.tensor([2.0, 1.0]), 1.0).log_prob(subgoal[0]).sum(),
            normal(th.tensor([1.0, 0.0]), 1.0).log_prob(subgoal[0]).sum(),
        ]
    )
    expected = -th.logsumexp(weights.log() + densities, dim=0)
    assert th.allclose(head.negative_log_likelihood(outputs, subgoal, achieved), expected.reshape(1))
    assert th.equal(head.choose(outputs, achieved, deterministic=True), th.tensor([[1.0, 0.0]]))
    th.manual_seed(0)
    samples = th.cat([head.choose(outputs, achieved, deterministic=False) for _ in range(4000)])
    near_first = (th.linalg.vector_norm(samples - th.tensor([2.0, 1.0]), dim=1) < 0.5).float().mean()
    assert 0.02 < near_first < 0.2  # both modes drawn: the first has weight 0.12, not averaged away


def test_the_grid_head_labels_greedy_subgoal_and_placement():
    head = GridHead(goal_dim=2, n_bins=5)
    assert head.n_outputs == 25 and not head.placed
    # Offsets up to 2 along x and 4 along y (the 0.99 quantile of their magnitude): grid values -2, -1, 0, 1, 2 on x
    offsets = th.stack([th.linspace(-2, 2, 101), th.linspace(-4, 4, 101)], dim=1)
    head.set_grid(offsets)
    assert head.placed and th.allclose(head.half_widths, th.quantile(offsets.abs(), 0.99, dim=0))
    head.half_widths.copy_(th.tensor([2.0, 4.0]))
    achieved = th.tensor([[10.0, 10.0], [10.0, 10.0], [0.0, 0.0]])
    subgoals = th.tensor([[11.1, 5.0], [10.0, 10.0], [-9.0, 1.9]])  # bins (3, 0), (2, 2), clipped (0, 3)
    # A categorical sure of the joint class x_bin * 5 + y_bin: the nearest grid point's
    outputs = F.one_hot(th.tensor([3 * 5 + 0, 2 * 5 + 2, 0 * 5 + 3]), 25).float() * 50
    assert th.all(head.negative_log_likelihood(outputs, subgoals, achieved) < 1e-6)
    assert head.fit_statistic(outputs, subgoals, achieved) == 1.0
    expected = th.tensor([[11.0, 6.0], [10.0, 10.0], [-2.0, 2.0]])
    assert th.equal(head.choose(outputs, achieved, deterministic=True), expected)
    th.manual_seed(0)
    sampled = head.choose(th.zeros(4000, 25), th.zeros(4000, 2), deterministic=False)
    assert len(th.unique(sampled, dim=0)) == 25  # every grid point drawn
    head.set_grid(th.tensor([[1.0, 0.0], [-3.0, 0.0]]))  # no move along y: a grid of any width there
    assert head.half_widths[1] == 1.0
    assert GridHead(goal_dim=5, n_bins=9).n_outputs == 45  # 9 ** 5 > 4096 grid points: a categorical per dimension


def test_the_grid_head_is_placed_from_the_data_trains_and_exports(episodes, tmp_path):
    settings = {**SMALL, "policy_kwargs": dict(net_arch=[16], subgoal_head="grid", subgoal_bins=3)}
    model = HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0, **settings)
    assert not model.policy.ready
    model.train_offline(20, log_interval=0)
    head = model.policy.subgoal_head
    reached = np.concatenate([e["observations"]["achieved_goal"] for e in episodes])
    assert head.placed and th.all(head.half_widths <= th.as_tensor(reached.max(0) - reached.min(0)))
    assert th.equal(model.ema_policy.subgoal_head.half_widths, head.half_widths)
    loaded = check_saved_and_exported_actions(model, tmp_path)
    assert th.equal(loaded.policy.subgoal_head.half_widths, head.half_widths) and loaded.policy.subgoal_bins == 3


def test_the_mixture_head_trains_acts_and_exports(episodes, tmp_path):
    settings = {**SMALL, "policy_kwargs": dict(net_arch=[16], n_components=3)}  # the default head: a mixture
    model = HGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0, **settings)
    assert isinstance(model.policy.subgoal_head, MixtureHead) and model.policy.ready  # no landmarks to place
    model.set_logger(configure(str(tmp_path), ["csv"]))
    model.train_offline(20, log_interval=10)
    assert "train/subgoal_error" in pd.read_csv(tmp_path / "progress.csv").columns
    loaded = check_saved_and_exported_actions(model, tmp_path)
    assert loaded.policy.subgoal_head_name == "mixture" and loaded.policy.n_components == 3
    with pytest.raises(ValueError, match="subgoal_head"):
        HGCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(subgoal_head="flow"))


@pytest.mark.slow
def test_hgcsl_learns_an_ogbench_maze(tmp_path):
    """
    ``tests/ogbench_runs.py``'s run with HGCSL (the offline defaults, subgoals 25 steps ahead from a mixture of
    Gaussians conditioned on the remaining horizon): 100 episodes of pointmaze-medium-navigate, 5,000 gradient steps.
    Measured with this test's code, seeds 0-2: 0.68, 0.40, 0.68 (a high level without the horizon: 0.40, 0.24, 0.32;
    with 512 landmarks instead of the mixture, without the horizon: 0.16, 0.04, 0.04). The zero action reaches none
    of the 5 tasks' goals. The threshold 0.25 keeps a margin under the worst seed.
    """
    assert medium_maze_success(HGCSL, tmp_path) >= 0.25


@pytest.mark.slow
def test_rl_zoo3_train_and_enjoy(tmp_path):
    model = HGCSL.load(train_and_enjoy("hgcsl", tmp_path))
    assert model.subgoal_steps == 10 and model.policy.ready  # hgcsl.yml's entry
