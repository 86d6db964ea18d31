"""The README's snippet: train GCSL on a gymnasium-robotics goal env, save, load, act.

Usage: ``python examples/quickstart.py [--timesteps 30000]``; logs to ``runs/`` (``tensorboard --logdir runs``).
"""

import argparse

import gymnasium as gym
import gymnasium_robotics

from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import positive_int

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.ArgumentDefaultsHelpFormatter)
parser.add_argument("--timesteps", type=positive_int, default=30_000, help="env steps of training")
args = parser.parse_args()

gym.register_envs(gymnasium_robotics)

env = gym.make("FetchReach-v4")  # any env with Dict obs: observation / achieved_goal / desired_goal
model = GCSL("MultiInputPolicy", env, verbose=1, tensorboard_log="runs")
model.learn(args.timesteps, progress_bar=True)
model.save("gcsl_reach")

model = GCSL.load("gcsl_reach", env=env)
obs, _ = env.reset(seed=0)
for _ in range(50):
    action, _ = model.predict(obs, deterministic=True)
    obs, reward, terminated, truncated, info = env.step(action)
print("reached the goal:", bool(info["is_success"]))
