"""Discretized action spaces: label round trips, joint vs factorized heads, exploration, errors."""

import itertools

import numpy as np
import pytest
import torch as th
from gymnasium import spaces

from sb3_gcsl.common.discretization import ActionDiscretizer


def all_labels(sizes: list[int]) -> th.Tensor:
    return th.tensor(list(itertools.product(*(range(size) for size in sizes))))


@pytest.mark.parametrize(
    ("space", "kwargs", "joint", "n_logits"),
    [
        (spaces.Box(-1, 1, (2,), np.float32), {}, True, 9),
        (spaces.Box(-1, 1, (5,), np.float32), {}, False, 15),  # 3**5 = 243 > 100 combinations
        (spaces.Box(-1, 1, (5,), np.float32), {"discretization": "joint"}, True, 243),
        (spaces.Box(-1, 1, (2,), np.float32), {"discretization": "factorized"}, False, 6),
        (spaces.Box(0, 4, (2,), np.float32), {"n_bins": [2, 5]}, True, 10),
        (spaces.Box(-1, 1, (2, 2), np.float32), {"n_bins": 2}, True, 16),
        (spaces.Discrete(5, start=-2), {}, True, 5),
        (spaces.MultiDiscrete([3, 4]), {}, True, 12),
        (spaces.MultiDiscrete([3, 4], start=[1, -1]), {"discretization": "factorized"}, False, 7),
    ],
)
def test_round_trip(space, kwargs, joint, n_logits):
    discretizer = ActionDiscretizer(space, **kwargs)
    assert discretizer.joint == joint and discretizer.n_logits == n_logits
    labels = all_labels(discretizer.sizes)
    actions = discretizer.labels_to_actions(labels)
    assert actions.shape == (len(labels), *space.shape)
    assert th.equal(discretizer.actions_to_labels(actions.reshape(len(labels), -1)), labels)
    if discretizer.joint:
        assert th.equal(discretizer._from_joint(discretizer._to_joint(labels)), labels)
    # every label is a valid env action
    if isinstance(space, spaces.Box):
        assert th.all(actions >= -1) and th.all(actions <= 1)
    else:
        assert all(space.contains(action) for action in actions.numpy().astype(space.dtype))


def test_box_labels_are_nearest_bin():
    discretizer = ActionDiscretizer(spaces.Box(-1, 1, (1,), np.float32), n_bins=3)
    actions = th.tensor([[-1.0], [-0.6], [-0.2], [0.2], [0.7], [1.0], [3.0]])
    assert discretizer.actions_to_labels(actions).flatten().tolist() == [0, 0, 1, 1, 2, 2, 2]


def test_nll_mode_entropy():
    logits = th.randn(64, 9)
    labels = th.randint(0, 3, (64, 2))
    joint = ActionDiscretizer(spaces.Box(-1, 1, (2,), np.float32))
    expected = -th.log_softmax(logits, dim=1)[th.arange(64), labels[:, 0] * 3 + labels[:, 1]]
    assert th.allclose(joint.negative_log_likelihood(logits, labels), expected)
    assert th.equal(joint._to_joint(joint.mode(logits)), logits.argmax(dim=1))

    factorized = ActionDiscretizer(spaces.Box(-1, 1, (2,), np.float32), discretization="factorized")
    logits = th.randn(64, 6)
    log_p = (
        th.log_softmax(logits[:, :3], dim=1)[th.arange(64), labels[:, 0]]
        + th.log_softmax(logits[:, 3:], dim=1)[th.arange(64), labels[:, 1]]
    )
    assert th.allclose(factorized.negative_log_likelihood(logits, labels), -log_p)
    uniform = factorized.entropy(th.zeros(1, 6))
    assert th.allclose(uniform, th.tensor([2 * np.log(3)], dtype=th.float32))


def test_exploration_temperature_and_epsilon():
    discretizer = ActionDiscretizer(spaces.Discrete(4))
    peaked = th.tensor([[20.0, 0.0, 0.0, 0.0]]).repeat(4000, 1)
    assert th.all(discretizer.sample(peaked) == 0)
    # alpha = 0: pi^0 is uniform; epsilon = 1: always uniform
    for labels in (discretizer.sample(peaked, alpha=0.0), discretizer.sample(peaked, epsilon=1.0)):
        counts = th.bincount(labels.flatten(), minlength=4).float() / 4000
        assert th.all((counts - 0.25).abs() < 0.04)


@pytest.mark.parametrize(
    ("space", "kwargs", "error", "match"),
    [
        (spaces.Box(-np.inf, np.inf, (2,), np.float32), {}, ValueError, "infinite bounds"),
        (spaces.MultiBinary(3), {}, TypeError, "MultiBinary"),
        (spaces.Box(-1, 1, (2,), np.float32), {"n_bins": 1}, ValueError, "at least 2 bins"),
        (spaces.Box(-1, 1, (2,), np.float32), {"n_bins": [3, 3, 3]}, ValueError, "3 entries"),
        (spaces.Box(-1, 1, (2,), np.float32), {"n_bins": 2.5}, TypeError, "n_bins"),
        (spaces.Box(-1, 1, (2,), np.float32), {"discretization": "grid"}, ValueError, "discretization"),
        (spaces.Box(-1, 1, (2,), np.float32), {"max_joint_actions": 0}, ValueError, "max_joint_actions"),
        (spaces.Box(-1, 1, (2,), np.int64), {}, TypeError, "floating-point"),
    ],
)
def test_bad_input(space, kwargs, error, match):
    with pytest.raises(error, match=match):
        ActionDiscretizer(space, **kwargs)
