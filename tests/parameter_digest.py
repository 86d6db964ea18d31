"""
Digests of the parameters that short seeded runs end with, one line per configuration: run it at two commits to check
that a restructuring changed no computation (``python tests/parameter_digest.py`` from the repository root, one torch
thread). Each run learns online, saves, loads, learns on and trains offline on its buffer, so the digest covers
collection, relabeling, the losses, the optimizers, save/load and ``train_offline``.
"""

import hashlib
import sys
import tempfile
from pathlib import Path

import torch as th

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sb3_gcsl import GCSL, WGCSL
from tests import goal_envs  # noqa: F401  (registers PointGoal-v0 and PointGoalLong-v0)

COMMON = dict(learning_starts=50, random_exploration_steps=100, batch_size=32, seed=0)
CONFIGURATIONS = {
    "gcsl, time-varying": (GCSL, dict(policy_kwargs=dict(net_arch=[32, 32]))),
    "gcsl, time-invariant": (GCSL, dict(policy_kwargs=dict(net_arch=[32, 32], horizon_conditioned=False))),
    "gcsl, gaussian head": (GCSL, dict(policy_kwargs=dict(net_arch=[32, 32], action_head="gaussian"))),
    "gcsl, 5 bins, relabel discount": (
        GCSL,
        dict(policy_kwargs=dict(net_arch=[32, 32], n_bins=5), replay_buffer_kwargs=dict(relabel_discount=0.95)),
    ),
    "wgcsl, time-varying": (WGCSL, dict(policy_kwargs=dict(net_arch=[32, 32]))),
    "wgcsl, time-invariant": (WGCSL, dict(policy_kwargs=dict(net_arch=[32, 32], horizon_conditioned=False))),
    "wgcsl, every step": (WGCSL, dict(policy_kwargs=dict(net_arch=[32, 32]), gradient_steps=-1)),
    "gcsl, long time limit": (GCSL, dict(env="PointGoalLong-v0", policy_kwargs=dict(net_arch=[32, 32]))),
}


def digest(model: GCSL) -> str:
    """:return: the SHA-256 of the model's parameters and buffers (all its torch modules), in registration order"""
    sha = hashlib.sha256()
    for tensor in model.policy.state_dict().values():
        sha.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return sha.hexdigest()[:16]


def run(algorithm: type[GCSL], kwargs: dict) -> str:
    """:return: the digest after learning 300 steps, a save and load, 100 more steps and 50 offline gradient steps"""
    model = algorithm("MultiInputPolicy", **{"env": "PointGoal-v0", **COMMON, **kwargs})
    model.learn(300)
    with tempfile.TemporaryDirectory() as folder:
        model.save(f"{folder}/model")
        model.save_replay_buffer(f"{folder}/buffer")
        model = algorithm.load(f"{folder}/model", env=model.get_env())
        model.load_replay_buffer(f"{folder}/buffer")
    model.learn(100, reset_num_timesteps=False)
    th.manual_seed(1)
    model.train_offline(50)
    return digest(model)


if __name__ == "__main__":
    th.set_num_threads(1)
    for name, (algorithm, kwargs) in CONFIGURATIONS.items():
        print(f"{name}: {run(algorithm, kwargs)}")
