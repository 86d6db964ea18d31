"""goal_sampling="future" against OGBench's GCDataset rule, and the pieces of OGBench's GCBC (``get_preset``)."""

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from scipy import stats
from torch import nn

import tests.goal_envs  # noqa: F401  (registers PointGoal-v0)
from sb3_gcsl import GCSL
from sb3_gcsl.common.action_heads import GaussianHead
from sb3_gcsl.common.torch_layers import KeysExtractor, TanhGELU, init_mlp
from sb3_gcsl.presets import PRESETS, get_preset
from tests.test_buffer import add_episodes, make_buffer

LENGTHS = [1, 2, 3, 6]


def ogbench_goal_indices(terminals: np.ndarray, idxs: np.ndarray, distances: np.ndarray) -> np.ndarray:
    """OGBench's ``GCDataset.sample_goals`` for actor_p_trajgoal=1, geom_sample=False (impls/utils/datasets.py)."""
    (terminal_locs,) = np.nonzero(terminals > 0)
    final_state_idxs = terminal_locs[np.searchsorted(terminal_locs, idxs)]
    return np.round(np.minimum(idxs + 1, final_state_idxs) * distances + final_state_idxs * (1 - distances)).astype(int)


def exact_probabilities(lengths: list[int]) -> dict[tuple[int, int, int], float]:
    """
    P(episode, t, h) under OGBench's rule over a flat dataset of episodes with these numbers of transitions: t
    uniform over all transitions; the goal index round(u * a + (1 - u) * b), a = min(t + 1, L), b = L, u ~ U[0, 1),
    so b - (b - a) u is uniform on (a, b]: a and b get half the weight of the indices between them.
    """
    total = sum(lengths)
    probabilities = {}
    for episode, length in enumerate(lengths):
        for t in range(length):
            last = length - 1 - t  # L - t
            if last == 0:
                probabilities[(episode, t, 0)] = 1 / total
            elif last == 1:
                probabilities[(episode, t, 1)] = 1 / total
            else:
                span = last - 1
                for h in range(1, last + 1):
                    weight = 0.5 if h in (1, last) else 1.0
                    probabilities[(episode, t, h)] = weight / span / total
    return probabilities


def test_exact_probabilities_are_ogbench_rule():
    # the closed form above against OGBench's own code on a flat dataset, by simulation
    rng = np.random.default_rng(0)
    terminals = np.concatenate([np.eye(1, length, length - 1)[0] for length in LENGTHS])
    starts = np.concatenate([[0], np.cumsum(LENGTHS)[:-1]])
    n = 400_000
    idxs = rng.integers(0, len(terminals), n)
    goals = ogbench_goal_indices(terminals, idxs, rng.random(n))
    episodes = np.searchsorted(starts, idxs, side="right") - 1
    keys = list(exact_probabilities(LENGTHS))
    index = {key: k for k, key in enumerate(keys)}
    observed = np.bincount(
        [index[(e, i - starts[e], g - i)] for e, i, g in zip(episodes, idxs, goals, strict=True)], minlength=len(keys)
    )
    expected = np.array([exact_probabilities(LENGTHS)[key] for key in keys]) * n
    assert stats.chisquare(observed, expected).pvalue > 1e-3


def test_future_sampling_matches_ogbench_probabilities():
    buffer = make_buffer(100, goal_sampling="future")
    add_episodes(buffer, [LENGTHS])
    np.random.seed(0)
    samples = buffer.sample(200_000)
    state = samples.observations["observation"].numpy().astype(int)
    goal = samples.observations["desired_goal"].numpy().astype(int)
    h = samples.horizons.numpy()
    assert np.all(goal[:, 0] == state[:, 0]), "goal from another episode"
    assert np.all(goal[:, 1] - state[:, 1] == h), "goal is not h steps after the state"
    probabilities = exact_probabilities(LENGTHS)
    keys = list(probabilities)
    index = {key: k for k, key in enumerate(keys)}
    observed = np.bincount([index[(e, t, k)] for (e, t), k in zip(state, h, strict=True)], minlength=len(keys))
    assert stats.chisquare(observed, np.array(list(probabilities.values())) * len(h)).pvalue > 1e-3
    # the state after an episode's last action is never a goal, as in OGBench (its dataset stores no action there)
    assert not np.any(goal[:, 1] == np.array(LENGTHS)[state[:, 0]])


def test_future_sampling_goal_at_the_last_step_is_the_state_itself():
    buffer = make_buffer(50, goal_sampling="future")
    add_episodes(buffer, [[1, 1, 1]])
    samples = buffer.sample(30)
    assert np.all(samples.horizons.numpy() == 0)
    assert th.equal(samples.observations["desired_goal"], samples.observations["achieved_goal"])


def test_pairs_sampling_is_unchanged_by_the_option():
    # "pairs" is the default and draws what the buffer drew before the option existed (same RNG stream)
    default, explicit = make_buffer(100), make_buffer(100, goal_sampling="pairs")
    for buffer in (default, explicit):
        add_episodes(buffer, [[4, 7]])
    np.random.seed(3)
    first = default.sample(500)
    np.random.seed(3)
    second = explicit.sample(500)
    assert th.equal(first.horizons, second.horizons)
    assert np.all(first.horizons.numpy() >= 1)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(goal_sampling="geometric"), "goal_sampling must be one of"),
        (dict(goal_sampling="future", max_relabel_horizon=5), "pass one of the two"),
    ],
)
def test_bad_goal_sampling(kwargs, message):
    with pytest.raises(ValueError, match=message):
        make_buffer(10, **kwargs)


def test_init_mlp_is_ogbench_init():
    th.manual_seed(0)
    mlp = nn.Sequential(nn.Linear(8, 512), TanhGELU(), nn.Linear(512, 512), TanhGELU(), nn.Linear(512, 2))
    init_mlp(mlp, "xavier")
    hidden, output = mlp[2], mlp[4]
    # Flax variance_scaling(scale, "fan_avg", "uniform"): U(-limit, limit), limit = sqrt(3 scale / fan_avg)
    assert hidden.weight.abs().max() <= np.sqrt(3 / 512) and hidden.weight.abs().max() > 0.95 * np.sqrt(3 / 512)
    limit = np.sqrt(3 * 0.01 / ((512 + 2) / 2))
    assert output.weight.abs().max() <= limit and output.weight.abs().max() > 0.9 * limit
    assert all(not layer.bias.detach().any() for layer in (mlp[0], hidden, output))
    with pytest.raises(ValueError, match="weight_init must be one of"):
        init_mlp(mlp, "orthogonal")


def test_tanh_gelu_is_jax_gelu():
    x = th.linspace(-4, 4, 101)
    jax_gelu = 0.5 * x * (1 + th.tanh(np.sqrt(2 / np.pi) * (x + 0.044715 * x**3)))
    assert th.allclose(TanhGELU()(x), jax_gelu, atol=1e-6)


def test_constant_std_is_a_buffer_and_the_loss_half_the_squared_error():
    head = GaussianHead(spaces.Box(-1, 1, (2,)), learn_std=False)
    assert not list(head.parameters()) and "log_std" in head.state_dict()
    means, actions = th.tensor([[0.1, -0.2]]), th.tensor([[0.5, 0.3]])
    nll = head.negative_log_likelihood(means, actions)
    assert th.allclose(nll, 0.5 * ((actions - means) ** 2).sum(1) + np.log(2 * np.pi))
    with pytest.raises(TypeError, match="learn_std must be True or False"):
        GaussianHead(spaces.Box(-1, 1, (2,)), learn_std=0)


def test_keys_extractor():
    space = spaces.Dict({k: spaces.Box(-1, 1, (3,)) for k in ("achieved_goal", "desired_goal", "observation")})
    extractor = KeysExtractor(space)
    obs = {k: th.full((1, 3), float(i)) for i, k in enumerate(space.spaces)}
    assert extractor.features_dim == 6
    assert extractor(obs).tolist() == [[2.0] * 3 + [1.0] * 3]  # observation, then the goal
    with pytest.raises(ValueError, match="must be a non-empty list of keys"):
        KeysExtractor(space, keys=("state",))


def test_ogbench_gcbc_preset_builds_ogbench_network(tmp_path):
    assert "ogbench-gcbc" in PRESETS
    preset = get_preset("ogbench-gcbc")
    assert get_preset("ogbench-gcbc") == preset and get_preset("ogbench-gcbc") is not preset
    model = GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **preset)
    policy = model.policy
    linears = [m for m in policy.logits_net if isinstance(m, nn.Linear)]
    obs_dim = policy.observation_space["observation"].shape[0] + policy.observation_space["desired_goal"].shape[0]
    assert [(m.in_features, m.out_features) for m in linears] == [(obs_dim, 512), (512, 512), (512, 512), (512, 2)]
    assert sum(isinstance(m, TanhGELU) for m in policy.logits_net) == 3
    assert not policy.horizon_conditioned and not policy.head.log_std.requires_grad
    assert model.replay_buffer.goal_sampling == "future" and model.batch_size == 1024
    assert preset["policy_kwargs"] == get_preset("ogbench-gcbc")["policy_kwargs"], "the model changed the preset"
    model.save(tmp_path / "gcbc")
    loaded = GCSL.load(tmp_path / "gcbc")
    for key, value in policy.state_dict().items():
        assert th.equal(loaded.policy.state_dict()[key], value)
    with pytest.raises(ValueError, match="Unknown preset"):
        get_preset("gcbc")
