"""
Success rates and raw speed of the MuJoCo goal environments (``GoalFourRooms-v0``, ``GoalPusher-v0``).

For each env: the success rate (final step within the threshold) of uniform random actions and of the
scripted controller from ``sb3_gcsl.envs.scripted``, over episodes seeded 0..N-1, and environment steps per
second with random actions, both for the raw env (``env.unwrapped``) and through ``gym.make``'s wrappers
(TimeLimit, OrderEnforcing, PassiveEnvChecker). Single process; prints a markdown table.

Usage::

    python -m benchmarks bench_mujoco_goal_envs [--episodes 200] [--steps 20000]
"""

import argparse

import gymnasium as gym

from benchmarks.common import policy_success_rate, steps_per_second
from sb3_gcsl.common.validation import positive_int
from sb3_gcsl.envs import GOAL_ENV_HORIZON  # importing sb3_gcsl.envs registers the ids
from sb3_gcsl.envs.scripted import FourRoomsScriptedPolicy, PusherScriptedPolicy, ScriptedGoalPolicy

CONTROLLERS: dict[str, ScriptedGoalPolicy] = {
    "GoalFourRooms-v0": FourRoomsScriptedPolicy(),
    "GoalPusher-v0": PusherScriptedPolicy(),
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--episodes", type=positive_int, default=200, help="episodes per success rate")
    parser.add_argument("--steps", type=positive_int, default=20_000, help="steps per speed measurement")
    args = parser.parse_args()

    print("| env | random success | scripted success | raw steps/s | gym.make steps/s |")
    print("| --- | --- | --- | --- | --- |")
    for env_id, controller in CONTROLLERS.items():
        env = gym.make(env_id)
        random_rate = policy_success_rate(env, None, args.episodes)
        scripted_rate = policy_success_rate(env, controller, args.episodes)
        # The raw env has no time limit: steps_per_second resets it every horizon
        raw_speed = steps_per_second(env.unwrapped, args.steps, GOAL_ENV_HORIZON)
        wrapped_speed = steps_per_second(env, args.steps, GOAL_ENV_HORIZON)
        env.close()
        print(f"| {env_id} | {random_rate:.3f} | {scripted_rate:.3f} | {raw_speed:,.0f} | {wrapped_speed:,.0f} |")
    print(f"\n{args.episodes} episodes (seeds 0..{args.episodes - 1}) per success rate; {args.steps} random steps per speed.")


if __name__ == "__main__":
    main()
