"""Seeded runs on the CPU are reproducible."""

import pytest
import torch as th
from stable_baselines3.common.env_util import make_vec_env

from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs


def trained_parameters(seed: int, env_id: str, n_envs: int) -> list[th.Tensor]:
    model = GCSL(
        "MultiInputPolicy",
        make_vec_env(env_id, n_envs=n_envs) if n_envs > 1 else env_id,
        seed=seed,
        device="cpu",
        **small_gcsl_kwargs(random_exploration_steps=60),
    )
    model.learn(200)
    return [p.detach().clone() for p in model.policy.parameters()]


@pytest.mark.slow
@pytest.mark.parametrize("env_id, n_envs", [("PointGoal-v0", 1), ("PointGoalDiscrete-v0", 1), ("PointGoal-v0", 2)])
def test_same_seed_same_parameters(env_id, n_envs):
    first, second = trained_parameters(3, env_id, n_envs), trained_parameters(3, env_id, n_envs)
    assert all(th.equal(a, b) for a, b in zip(first, second, strict=True))
    other = trained_parameters(4, env_id, n_envs)
    assert not all(th.equal(a, b) for a, b in zip(first, other, strict=True))
