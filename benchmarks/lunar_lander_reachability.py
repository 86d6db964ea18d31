"""Success rate of a random and a scripted (PD) policy on the goal Lunar Landers, and raw env steps/s.

Usage: ``python benchmarks/lunar_lander_reachability.py [--episodes 200]``; prints a markdown table.
"""

import argparse
import time

import gymnasium as gym
import numpy as np

import sb3_gcsl.envs  # noqa: F401  (registers the env ids)
from sb3_gcsl.envs.scripted import LunarLanderScriptedPolicy

ENV_IDS = ("GoalLunarLander-v0", "GoalLunarLanderContinuous-v0")


def success_rate(env: gym.Env, policy: str, n_episodes: int, seed: int) -> float:
    """
    Fraction of episodes that end within the success radius.

    :param env: a goal Lunar Lander
    :param policy: ``"random"`` or ``"scripted"``
    :param n_episodes: number of episodes
    :param seed: seed of the first episode (episode ``i`` uses ``seed + i``)
    :return: the success rate
    """
    env.action_space.seed(seed)
    scripted = LunarLanderScriptedPolicy(env.unwrapped.continuous)
    successes = []
    for episode in range(n_episodes):
        obs, info = env.reset(seed=seed + episode)
        done = False
        while not done:
            action = env.action_space.sample() if policy == "random" else scripted.predict(obs)[0]
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes.append(info["is_success"])
    return float(np.mean(successes))


def steps_per_second(env: gym.Env, n_steps: int, seed: int) -> float:
    """
    Env steps per second under random actions (resets included).

    :param env: a goal Lunar Lander
    :param n_steps: number of steps to time
    :param seed: reset seed
    :return: steps per second
    """
    env.reset(seed=seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return n_steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--timing-steps", type=int, default=5000)
    args = parser.parse_args()
    print("| env | random success | scripted success | env steps/s |")
    print("| --- | --- | --- | --- |")
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        random_rate = success_rate(env, "random", args.episodes, args.seed)
        scripted_rate = success_rate(env, "scripted", args.episodes, args.seed)
        speed = steps_per_second(env, args.timing_steps, args.seed)
        print(f"| {env_id} | {random_rate:.3f} | {scripted_rate:.3f} | {speed:.0f} |")
        env.close()


if __name__ == "__main__":
    main()
