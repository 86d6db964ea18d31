"""The README's snippet: train GCSL on a gymnasium-robotics goal env, save, load, act."""

import gymnasium as gym
import gymnasium_robotics

from sb3_gcsl import GCSL

gym.register_envs(gymnasium_robotics)

env = gym.make("FetchReach-v4")  # any env with Dict obs: observation / achieved_goal / desired_goal
model = GCSL("MultiInputPolicy", env, verbose=1, tensorboard_log="runs")
model.learn(30_000, progress_bar=True)
model.save("gcsl_reach")

model = GCSL.load("gcsl_reach", env=env)
obs, _ = env.reset(seed=0)
for _ in range(50):
    action, _ = model.predict(obs, deterministic=True)
    obs, reward, terminated, truncated, info = env.step(action)
print("reached the goal:", bool(info["is_success"]))
