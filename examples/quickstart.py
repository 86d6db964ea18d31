"""The README's "Use" snippet, as a file: train GCSL on FetchReach-v4, save, load, evaluate, act.

Usage: ``python examples/quickstart.py`` (about 2.5 minutes on a 2-core CPU); logs to ``runs/``
(``tensorboard --logdir runs``). ``tests/test_docs.py`` checks that this file is the README's snippet.
"""

import gymnasium as gym
import gymnasium_robotics
from stable_baselines3.common.env_util import make_vec_env

from sb3_gcsl import GCSL
from sb3_gcsl.common.evaluation import evaluate_goal_policy

gym.register_envs(gymnasium_robotics)
env = gym.make("FetchReach-v4")  # any env with Dict obs {observation, achieved_goal, desired_goal}
model = GCSL("MultiInputPolicy", env, tensorboard_log="runs")
model.learn(20_000, progress_bar=True)
model.save("gcsl_reach")

model = GCSL.load("gcsl_reach", env=env)
result = evaluate_goal_policy(model, make_vec_env("FetchReach-v4", n_envs=1, seed=1000), n_eval_episodes=50)
print(f"greedy success rate {result['success_rate']:.2f}, final distance {result['final_distance']:.3f}")
obs, _ = env.reset()
action, _ = model.predict(obs, deterministic=True)
