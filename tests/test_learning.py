"""GCSL learns to reach goals: seeded, bounded runs far above a random policy.

Measured on PointGoal-v0 (tests/goal_envs.py; 20-step episodes, success within 0.1, 100 greedy episodes) with
these tests' settings and evaluation at 4,000 steps, seeds 0-3:
- GCSL's defaults (a time-varying policy, since the env has a time limit; actions sampled from it): 0.76, 0.72,
  0.78, 0.77. The threshold 0.5 keeps a margin under the worst seed.
- The paper's method, as ``zoo_hyperparams/gcsl.yml`` runs it on the paper's tasks (time-invariant policy, actions
  sampled from it): 0.50, 0.54, 0.49, 0.54. The threshold 0.3 keeps a margin under the worst seed. (Collecting with
  the most likely action instead, as the authors' code does: 0.42, 0.38, 0.40, 0.37.)
Uniformly random actions reach 0.012 (500 episodes).
"""

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.env_util import make_vec_env

from sb3_gcsl import GCSL
from sb3_gcsl.common.evaluation import evaluate_goal_policy

ROOT = Path(__file__).resolve().parents[1]


class RandomPolicy:
    def __init__(self, action_space: gym.Space):
        self.action_space = action_space

    def predict(self, obs, state=None, episode_start=None, deterministic=False):
        return np.array([self.action_space.sample() for _ in range(len(obs["observation"]))]), state


@pytest.mark.parametrize(
    ("settings", "threshold"),
    [
        ({}, 0.5),  # GCSL's defaults
        ({"policy_kwargs": {"horizon_conditioned": False}}, 0.3),  # the paper's time-invariant policy
    ],
    ids=["defaults", "paper"],
)
def test_gcsl_reaches_goals(settings, threshold):
    model = GCSL(
        "MultiInputPolicy",
        "PointGoal-v0",
        seed=0,
        learning_starts=200,
        random_exploration_steps=1000,
        batch_size=128,
        **{**settings, "policy_kwargs": dict(net_arch=[64, 64], **settings.get("policy_kwargs", {}))},
    )
    assert model.policy.horizon_conditioned == ("policy_kwargs" not in settings)
    model.learn(4000)
    result = evaluate_goal_policy(model, make_vec_env("PointGoal-v0", n_envs=4, seed=10_000), n_eval_episodes=100)
    assert result["success_rate"] >= threshold

    env = make_vec_env("PointGoal-v0", n_envs=4, seed=10_000)
    env.action_space.seed(0)
    random_result = evaluate_goal_policy(RandomPolicy(env.action_space), env, n_eval_episodes=400)
    assert random_result["success_rate"] < 0.05 < result["success_rate"] / 6


def test_gcsl_reaches_goals_from_images():
    """
    Image observations and image goals only (PointImageGoal-v0: 32x32x1 images, success within 0.2; the default
    GoalImageExtractor and one-copy storage, a time-varying policy). Measured with these settings, 100 greedy
    episodes at 3,000 steps: seeds 0-2 reached 0.32, 0.30, 0.33; uniformly random actions reach 0.0325 (400
    episodes). About 50-60 s of CPU on a loaded 2-core machine. The threshold 0.15 keeps a margin under the worst seed
    and is 4.6x random.
    """
    model = GCSL(
        "MultiInputPolicy",
        "PointImageGoal-v0",
        seed=0,
        learning_starts=200,
        random_exploration_steps=1000,
        batch_size=64,
        buffer_size=3000,
        policy_kwargs=dict(net_arch=[64], horizon_conditioned=True),
    )
    assert model.replay_buffer.achieved_goal_key == "observation"
    model.learn(3000)
    result = evaluate_goal_policy(model, make_vec_env("PointImageGoal-v0", n_envs=4, seed=10_000), n_eval_episodes=100)
    assert result["success_rate"] >= 0.15

    env = make_vec_env("PointImageGoal-v0", n_envs=4, seed=10_000)
    env.action_space.seed(0)
    random_result = evaluate_goal_policy(RandomPolicy(env.action_space), env, n_eval_episodes=400)
    assert random_result["success_rate"] < 0.06 < result["success_rate"] / 2.5


def test_the_defaults_reach_point_maze_goals(tmp_path, robotics_envs):
    """
    ``zoo_hyperparams/gcsl.yml``'s PointMaze_UMaze-v3 entry, the library's defaults (there WGCSL's weights, one gradient
    step per 2 env steps: 300-step episodes), trained with the zoo for 10,000 env steps (a tenth of its budget) and
    evaluated with the benchmark's protocol (``benchmarks/common.py``'s ``evaluate_model``: 50 greedy episodes on the
    seed's fixed goals). Measured with this test's command (--seed 0, 1, 2) and evaluation (seed 0's goals): 0.78,
    0.76, 0.80 (the benchmark's 1e5 runs at their 10k checkpoints, each on its seed's goals: 0.78, 0.82, 0.80). On the
    same goals the zero action reaches 0.00 and uniformly random actions 0.02 to 0.10
    (``benchmarks/results/reference_policies.csv``). The threshold 0.6 keeps a margin under the worst seed.
    """
    from benchmarks.common import evaluate_model

    command = [
        sys.executable, "-m", "rl_zoo3.train", "--algo", "gcsl", "--env", "PointMaze_UMaze-v3", "--gym-packages",
        "sb3_gcsl.envs", "gymnasium_robotics", "--num-threads", "1", "-conf", str(ROOT / "zoo_hyperparams" / "gcsl.yml"),
        "-n", "10000", "--seed", "0", "--eval-freq", "-1",
    ]  # fmt: skip
    result = subprocess.run(command, cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    model = GCSL.load(tmp_path / "logs" / "gcsl" / "PointMaze_UMaze-v3_1" / "PointMaze_UMaze-v3.zip")
    assert model.num_timesteps == 10_000 and model.advantage_weights
    assert evaluate_model(model, "PointMaze_UMaze-v3", seed=0, n_eval_episodes=50)["success_rate"] >= 0.6
