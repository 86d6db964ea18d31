"""Seeded runs on the CPU are reproducible."""

import torch as th

from sb3_gcsl import GCSL


def trained_parameters(seed: int) -> list[th.Tensor]:
    model = GCSL(
        "MultiInputPolicy",
        "PointGoal-v0",
        seed=seed,
        learning_starts=40,
        random_exploration_steps=60,
        batch_size=32,
        device="cpu",
    )
    model.learn(200)
    return [p.detach().clone() for p in model.policy.parameters()]


def test_same_seed_same_parameters():
    first, second = trained_parameters(3), trained_parameters(3)
    assert all(th.equal(a, b) for a, b in zip(first, second, strict=True))
    other = trained_parameters(4)
    assert not all(th.equal(a, b) for a, b in zip(first, other, strict=True))
