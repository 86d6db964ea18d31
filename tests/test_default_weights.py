"""GCSL's ``advantage_weights``: WGCSL's weights by default on long time limits, their schedule, and who pins them."""

import inspect

import gymnasium as gym
import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_gcsl import GCSL, HGCSL, WGCSL
from sb3_gcsl.common.advantage_weights import LONG_HORIZON, AdvantageWeighting
from sb3_gcsl.demonstrations import rollout_episodes
from sb3_gcsl.presets import PRESETS, get_preset
from tests.goal_envs import LONG_HORIZON_ENV, small_gcsl_kwargs
from tests.parameter_digest import digest

SMALL = small_gcsl_kwargs()


def test_the_time_limit_decides():
    short, long = (GCSL("MultiInputPolicy", env, seed=0, **SMALL) for env in ("PointGoal-v0", LONG_HORIZON_ENV))
    assert long.horizon > LONG_HORIZON >= short.horizon
    assert not short.advantage_weights and not hasattr(short.policy, "value_net")
    assert (short.train_freq.frequency, short.train_freq.unit.value, short.gradient_steps) == (1, "episode", -1)
    assert long.advantage_weights and long.policy.value_function and hasattr(long.policy, "value_net")
    assert (long.train_freq.frequency, long.train_freq.unit.value, long.gradient_steps) == (2, "step", 1)
    assert long.gamma == pytest.approx(1 - 1 / 120) and long.replay_buffer.relabel_discount == pytest.approx(1 - 1 / 120)
    assert (long.advantage_beta, long.best_advantage_percentile) == (1.0, 80.0)  # WGCSL's defaults
    assert long.policy_kwargs["value_function"] is True  # saved, so that a load keeps it


def test_the_choice_can_be_made_and_the_schedule_given():
    off = GCSL("MultiInputPolicy", LONG_HORIZON_ENV, advantage_weights=False, **SMALL)
    assert not off.advantage_weights and off.gradient_steps == -1
    on = GCSL("MultiInputPolicy", "PointGoal-v0", advantage_weights=True, **SMALL)
    assert on.advantage_weights and on.gradient_steps == 1
    every_step = GCSL("MultiInputPolicy", LONG_HORIZON_ENV, gradient_steps=-1, **SMALL)
    assert every_step.advantage_weights and every_step.train_freq.unit.value == "episode"
    # Several envs: one gradient step per 2 env steps still (n_envs per 2 steps of the VecEnv)
    model = GCSL("MultiInputPolicy", make_vec_env(LONG_HORIZON_ENV, n_envs=2), **SMALL)
    assert (model.train_freq.frequency, model.gradient_steps) == (2, 2)


def test_the_defaults_on_a_long_time_limit_train_as_wgcsl_does():
    """GCSL's defaults there are WGCSL's with one gradient step per 2 env steps, bit for bit (the benchmark's rows)."""
    models = [
        algorithm("MultiInputPolicy", LONG_HORIZON_ENV, seed=0, **small_gcsl_kwargs(**kwargs)).learn(300)
        for algorithm, kwargs in ((GCSL, {}), (WGCSL, dict(train_freq=2, gradient_steps=1)))
    ]
    # one per 2 env steps once the first 120-step episode has ended
    assert models[0]._n_updates == models[1]._n_updates == (300 - 120) // 2 + 1
    assert digest(models[0]) == digest(models[1])


def test_save_and_load_keep_the_weights(tmp_path):
    model = GCSL("MultiInputPolicy", LONG_HORIZON_ENV, seed=0, **SMALL).learn(200)
    model.save(tmp_path / "model")
    for env in (None, model.get_env()):
        loaded = GCSL.load(tmp_path / "model", env=env)
        assert loaded.advantage_weights and loaded.gradient_steps == 1
        assert all(
            th.equal(a, b)
            for a, b in zip(model.policy.state_dict().values(), loaded.policy.state_dict().values(), strict=True)
        )
    loaded.learn(100, reset_num_timesteps=False)
    # A model without them stays without them on a long time limit (the choice is saved, not derived again)
    GCSL("MultiInputPolicy", "PointGoal-v0", seed=0, **SMALL).save(tmp_path / "short")
    assert not GCSL.load(tmp_path / "short", env=make_vec_env(LONG_HORIZON_ENV)).advantage_weights


def test_offline_defaults_and_presets_weigh_nothing():
    """As measured offline (docs/recipe.md): no WGCSL weights, whatever the time limit; WGCSL keeps its own."""
    assert all(get_preset(name)["advantage_weights"] is False for name in PRESETS)
    data = rollout_episodes(gym.make(LONG_HORIZON_ENV), None, 2, seed=0)
    assert not GCSL.from_demonstrations("MultiInputPolicy", LONG_HORIZON_ENV, data, **SMALL).advantage_weights
    assert WGCSL.from_demonstrations("MultiInputPolicy", LONG_HORIZON_ENV, data, **SMALL).advantage_weights
    assert not HGCSL.from_demonstrations("MultiInputPolicy", LONG_HORIZON_ENV, data, **SMALL).advantage_weights


@pytest.mark.parametrize(
    "build, error, match",
    [
        (lambda: WGCSL("MultiInputPolicy", "PointGoal-v0", advantage_weights=False), ValueError, "use GCSL"),
        (lambda: HGCSL("MultiInputPolicy", "PointGoal-v0", advantage_weights=True), ValueError, "use WGCSL"),
        (lambda: GCSL("MultiInputPolicy", "PointGoal-v0", advantage_weights="yes"), TypeError, "True, False or None"),
        (
            lambda: GCSL(
                "MultiInputPolicy", LONG_HORIZON_ENV, advantage_weights=False, policy_kwargs=dict(value_function=True)
            ),
            ValueError,
            "set advantage_weights instead",
        ),
    ],
)
def test_bad_choices_are_refused(build, error, match):
    with pytest.raises(error, match=match):
        build()


def test_wgcsl_exposes_the_settings_gcsl_uses():
    """WGCSL's arguments are the weights' settings, with the same defaults as GCSL's ``advantage_weights=True``."""
    settings = inspect.signature(AdvantageWeighting._set_advantage_settings).parameters
    exposed = inspect.signature(WGCSL.__init__).parameters
    assert [name for name in settings if name != "self"] == [name for name in exposed if name in settings and name != "self"]
    assert all(exposed[name].default == settings[name].default for name in settings if name != "self")
