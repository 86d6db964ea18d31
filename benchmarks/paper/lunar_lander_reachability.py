"""Success rate of a random and a scripted (PD) policy on the goal Lunar Landers, and raw env steps/s.

Usage: ``python -m benchmarks lunar_lander_reachability [--episodes 200]``; prints a markdown table.
"""

import argparse

import gymnasium as gym

from benchmarks.common import policy_success_rate, steps_per_second
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.envs import GOAL_ENV_HORIZON  # importing sb3_gcsl.envs registers the ids
from sb3_gcsl.envs.scripted import LunarLanderScriptedPolicy

ENV_IDS = ("GoalLunarLander-v0", "GoalLunarLanderContinuous-v0")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--episodes", type=positive_int, default=200)
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--timing-steps", type=positive_int, default=5000)
    args = parser.parse_args()
    print("| env | random success | scripted success | env steps/s |")
    print("| --- | --- | --- | --- |")
    for env_id in ENV_IDS:
        env = gym.make(env_id)
        random_rate = policy_success_rate(env, None, args.episodes, args.seed)
        scripted = LunarLanderScriptedPolicy(env.unwrapped.continuous)
        scripted_rate = policy_success_rate(env, scripted, args.episodes, args.seed)
        speed = steps_per_second(env, args.timing_steps, GOAL_ENV_HORIZON, args.seed)
        print(f"| {env_id} | {random_rate:.3f} | {scripted_rate:.3f} | {speed:.0f} |")
        env.close()


if __name__ == "__main__":
    main()
