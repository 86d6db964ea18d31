"""ema_decay: an exponential moving average of the policy's weights, which predicts, saves and exports; training unchanged."""

import gymnasium as gym
import numpy as np
import onnxruntime as ort
import pytest
import torch as th
from stable_baselines3.common.callbacks import ConvertCallback

from sb3_gcsl import GCSL, WGCSL, export_onnx
from tests.goal_envs import small_gcsl_kwargs


def _weights(policy: th.nn.Module) -> list[th.Tensor]:
    return [parameter.detach().clone() for parameter in policy.parameters()]


def _trained(algorithm: type[GCSL] = GCSL, steps: int = 120, **kwargs) -> GCSL:
    model = algorithm("MultiInputPolicy", gym.make("PointGoal-v0"), seed=0, **small_gcsl_kwargs(**kwargs))
    model.learn(steps)
    return model


def test_the_average_moves_by_one_minus_the_decay_after_every_gradient_step():
    model = _trained(ema_decay=0.75)
    expected = _weights(model.ema_policy)
    trained_after_each_step = []

    def record(locals_, _globals):
        trained_after_each_step.append(_weights(locals_["model"].policy))
        return True

    model.train_offline(3, callback=ConvertCallback(record), log_interval=0)
    for trained in trained_after_each_step:
        expected = [0.75 * average + 0.25 * weight for average, weight in zip(expected, trained, strict=True)]
    assert len(trained_after_each_step) == 3
    for average, value in zip(expected, _weights(model.ema_policy), strict=True):
        th.testing.assert_close(value, average)
    # The average lags the trained weights: it is not a second name for them
    assert any(not th.equal(a, b) for a, b in zip(_weights(model.policy), _weights(model.ema_policy), strict=True))


@pytest.mark.parametrize("algorithm", [GCSL, WGCSL])
def test_keeping_an_average_leaves_the_trained_weights_bit_identical(algorithm):
    plain, averaged = _trained(algorithm), _trained(algorithm, ema_decay=0.9)
    assert plain.ema_policy is None and plain.acting_policy is plain.policy
    assert averaged.acting_policy is averaged.ema_policy
    for a, b in zip(_weights(plain.policy), _weights(averaged.policy), strict=True):
        assert th.equal(a, b)
    assert not any(parameter.requires_grad for parameter in averaged.ema_policy.parameters())


def test_predict_save_load_and_export_act_with_the_average(tmp_path):
    model = _trained(ema_decay=0.9, policy_kwargs=dict(horizon_conditioned=False))
    env = gym.make("PointGoal-v0")
    observations = [env.reset(seed=seed)[0] for seed in range(50)]
    batch = {key: np.stack([obs[key] for obs in observations]) for key in observations[0]}
    actions, _ = model.predict(batch, deterministic=True)
    np.testing.assert_array_equal(actions, model.ema_policy.predict(batch, deterministic=True)[0])
    assert len(np.unique(actions, axis=0)) > 1  # the greedy action varies: the comparisons below mean something

    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")
    assert loaded.ema_decay == 0.9
    for saved, restored in zip(_weights(model.ema_policy), _weights(loaded.ema_policy), strict=True):
        assert th.equal(saved, restored)
    np.testing.assert_array_equal(loaded.predict(batch, deterministic=True)[0], actions)

    export_onnx(model, tmp_path / "policy.onnx")
    session = ort.InferenceSession(str(tmp_path / "policy.onnx"), providers=["CPUExecutionProvider"])
    (onnx_actions,) = session.run(["action"], batch)
    np.testing.assert_array_equal(onnx_actions, actions)


def test_a_model_without_an_average_saves_none(tmp_path):
    model = _trained(steps=60)
    model.save(tmp_path / "model")
    assert GCSL.load(tmp_path / "model").ema_policy is None


@pytest.mark.parametrize(
    "value, error, message",
    [(1.0, ValueError, r"ema_decay must be in \[0, 1\)"), (-0.1, ValueError, "ema_decay"), ("0.9", TypeError, "ema_decay")],
)
def test_ema_decay_out_of_range_is_refused_at_construction(value, error, message):
    with pytest.raises(error, match=message):
        GCSL("MultiInputPolicy", "PointGoal-v0", ema_decay=value)
