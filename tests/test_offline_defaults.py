"""The offline path: GCSL.from_demonstrations and its defaults (OFFLINE_DEFAULTS), and train_offline's hint."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch as th

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import GCSL, WGCSL
from sb3_gcsl.common.offline import OFFLINE_DEFAULTS, with_offline_defaults
from sb3_gcsl.demonstrations import rollout_episodes
from sb3_gcsl.presets import get_preset
from tests.ogbench_runs import medium_maze_success

SMALL = dict(policy_kwargs=dict(net_arch=[16]), batch_size=16)
pytestmark = pytest.mark.filterwarnings("ignore:add_demonstrations mapped")


@pytest.fixture(scope="module")
def episodes() -> list[dict]:
    """5 episodes of uniformly random actions on PointGoal-v0 (20-step episodes: 100 transitions)."""
    return rollout_episodes(gym.make("PointGoal-v0"), None, 5, seed=0)


def test_the_model_has_the_offline_defaults_and_holds_the_data(episodes):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        model = GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=0)
    assert not [str(w.message) for w in caught if "mapped" in str(w.message)]  # the bins are the measured choice
    assert model.policy.discretizer.sizes == [9, 9]
    assert model.replay_buffer.goal_sampling == "future"
    assert model.ema_decay == 0.999 and model.ema_policy is not None
    assert model.policy.horizon_conditioned  # the env has a time limit: as online
    assert model.buffer_size == 100 and model.replay_buffer.size() == 100
    assert model.num_timesteps == 0
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message="train_offline")  # no hint towards the offline path: this is it
        model.train_offline(3, log_interval=0)


def test_arguments_take_precedence_over_the_offline_defaults(episodes):
    model = GCSL.from_demonstrations(
        "MultiInputPolicy", gym.make("PointGoal-v0"), iter(episodes), buffer_size=500, ema_decay=0.0,
        policy_kwargs=dict(n_bins=5, net_arch=[16]), replay_buffer_kwargs=dict(goal_sampling="pairs"),
    )  # fmt: skip
    assert model.policy.discretizer.sizes == [5, 5] and model.policy.net_arch == [16]
    assert model.replay_buffer.goal_sampling == "pairs" and model.ema_policy is None
    assert model.buffer_size == 500 and model.replay_buffer.size() == 100  # a generator is read once, into a list
    gaussian_head = dict(action_head="gaussian")
    gaussian = GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, policy_kwargs=gaussian_head)
    assert gaussian.policy.discretizer is None and "n_bins" not in gaussian.policy_kwargs
    assert gaussian.replay_buffer.goal_sampling == "future"


def test_the_buffer_holds_at_least_one_episode_per_env(episodes):
    model = GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", [episodes[0]], **SMALL)
    assert model.buffer_size == 20  # one 20-step episode: the time limit's size
    observations = {key: value[:4] for key, value in episodes[0]["observations"].items()}
    short = [dict(observations=observations, actions=episodes[0]["actions"][:3])]
    assert GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", short, **SMALL).buffer_size == 20


def test_the_same_model_as_the_explicit_arguments(episodes):
    """from_demonstrations builds, seeds and fills the model that the explicit offline arguments build."""
    by_path = GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, seed=3, **SMALL)
    explicit = GCSL("MultiInputPolicy", "PointGoal-v0", seed=3, buffer_size=100, **with_offline_defaults(SMALL))
    explicit.add_demonstrations(episodes)
    for model in (by_path, explicit):
        model.set_random_seed(3)
        model.train_offline(20, log_interval=0)
    for name in ("policy", "ema_policy"):
        for left, right in zip(getattr(by_path, name).parameters(), getattr(explicit, name).parameters(), strict=True):
            assert th.equal(left, right)


def test_with_offline_defaults_copies_and_the_benchmark_variant_is_them():
    from benchmarks.offline.ogbench_offline import VARIANTS

    kwargs = dict(policy_kwargs=dict(net_arch=[8]))
    merged = with_offline_defaults(kwargs)
    assert merged["policy_kwargs"] == dict(n_bins=9, net_arch=[8]) and kwargs == dict(policy_kwargs=dict(net_arch=[8]))
    merged["policy_kwargs"]["n_bins"] = 3
    assert OFFLINE_DEFAULTS["policy_kwargs"] == dict(n_bins=9)
    # The OGBench rows of the offline defaults and of the Gaussian configuration are these variants': the same arguments
    assert VARIANTS["time-varying-9bins-future-ema"] == (GCSL, with_offline_defaults({}))
    assert VARIANTS["gaussian-512"] == (GCSL, get_preset("gaussian-512"))


def test_episodes_far_from_the_time_limit_point_to_the_gaussian_configuration(episodes):
    def cut(episode: dict, steps: int) -> dict:
        observations = {key: value[: steps + 1] for key, value in episode["observations"].items()}
        return dict(observations=observations, actions=episode["actions"][:steps])

    for steps, far in ((9, True), (10, False), (20, False)):  # PointGoal-v0's time limit: 20 steps
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", [cut(e, steps) for e in episodes], **SMALL)
        advice = [str(w.message) for w in caught if "gaussian-512" in str(w.message)]
        assert len(advice) == far, steps
        if far:
            assert "(9 steps on average) are far from the env's time limit (20)" in advice[0]
    gaussian = dict(policy_kwargs=dict(action_head="gaussian"))
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message="The data's episodes")
        GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", [cut(e, 9) for e in episodes], **gaussian)
        GCSL.from_demonstrations(
            "MultiInputPolicy", "PointGoal-v0", [cut(e, 9) for e in episodes], **get_preset("gaussian-512")
        )


def test_wgcsl_has_the_path_too(episodes):
    model = WGCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes, **SMALL)
    assert isinstance(model, WGCSL) and model.policy.discretizer.sizes == [9, 9]
    model.train_offline(3, log_interval=0)


def test_train_offline_with_the_online_defaults_points_to_the_offline_path(episodes):
    model = GCSL("MultiInputPolicy", "PointGoal-v0", **SMALL)
    model.add_demonstrations(episodes)
    with pytest.warns(UserWarning, match=r"GCSL\.from_demonstrations"):
        model.train_offline(2, log_interval=0)
    # Demonstrations before online training (the paper's Section 5.4) are not the offline case
    online = GCSL("MultiInputPolicy", "PointGoal-v0", learning_starts=0, **SMALL)
    online.learn(40)
    online.add_demonstrations(episodes)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message="train_offline")
        online.train_offline(2, log_interval=0)


def test_bad_sources_get_the_add_demonstrations_errors(episodes):
    with pytest.raises(TypeError, match="wrap it in a list"):
        GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", episodes[0])
    with pytest.raises(TypeError, match="iterable of episodes"):
        GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", 3)
    with pytest.raises(ValueError, match="holds no episode"):
        GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", [])
    bad = [dict(observations=episodes[0]["observations"], actions=np.full((20, 2), np.nan, dtype=np.float32))]
    with pytest.raises(ValueError, match="Episode 0"):
        GCSL.from_demonstrations("MultiInputPolicy", "PointGoal-v0", bad)


@pytest.mark.slow
def test_the_offline_defaults_learn_an_ogbench_maze(tmp_path):
    """
    docs/ogbench.md's snippet, seeded (``tests/ogbench_runs.py``): the offline defaults, 100 episodes of
    pointmaze-medium-navigate, 5,000 gradient steps. Measured with this test's code, seeds 0-2: 0.40, 0.56, 0.60;
    3 bins without weights (the online head) on the same data and budget: 0.12, 0.00, 0.08. The zero action reaches
    none of the 5 tasks' goals. The threshold 0.25 keeps a margin under the worst seed.
    """
    assert medium_maze_success(GCSL, tmp_path) >= 0.25
