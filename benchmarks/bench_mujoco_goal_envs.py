"""
Success rates and raw speed of the MuJoCo goal environments (``GoalFourRooms-v0``, ``GoalPusher-v0``).

For each env: the success rate (final step within the threshold) of uniform random actions and of the
scripted controller from ``sb3_gcsl.envs.scripted``, over episodes seeded 0..N-1, and environment steps per
second with random actions, both for the raw env (``env.unwrapped``) and through ``gym.make``'s wrappers
(TimeLimit, OrderEnforcing, PassiveEnvChecker). Single process; prints a markdown table.

Usage::

    python benchmarks/bench_mujoco_goal_envs.py [--episodes 200] [--steps 20000]
"""

import argparse
import time

import gymnasium as gym

from sb3_gcsl.envs import GOAL_ENV_HORIZON  # importing sb3_gcsl.envs registers the ids
from sb3_gcsl.envs.scripted import FourRoomsScriptedPolicy, PusherScriptedPolicy, ScriptedGoalPolicy

CONTROLLERS: dict[str, ScriptedGoalPolicy] = {
    "GoalFourRooms-v0": FourRoomsScriptedPolicy(),
    "GoalPusher-v0": PusherScriptedPolicy(),
}


def success_rate(env_id: str, policy: ScriptedGoalPolicy | None, n_episodes: int) -> float:
    """Fraction of episodes whose last step is a success; ``policy=None`` means uniform random actions."""
    env = gym.make(env_id)
    env.action_space.seed(0)
    successes = 0
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=episode)
        done = False
        while not done:
            action = env.action_space.sample() if policy is None else policy.predict(obs)[0]
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes += info["is_success"]
    env.close()
    return successes / n_episodes


def steps_per_second(env: gym.Env, n_steps: int) -> float:
    """Random-action steps per second, with a reset every 50 steps (the resets count in the time)."""
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    start = time.perf_counter()
    for step, action in enumerate(actions, start=1):
        env.step(action)
        if step % GOAL_ENV_HORIZON == 0:
            env.reset()
    return n_steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--episodes", type=int, default=200, help="episodes per success rate")
    parser.add_argument("--steps", type=int, default=20_000, help="steps per speed measurement")
    args = parser.parse_args()

    print("| env | random success | scripted success | raw steps/s | gym.make steps/s |")
    print("| --- | --- | --- | --- | --- |")
    for env_id, controller in CONTROLLERS.items():
        random_rate = success_rate(env_id, None, args.episodes)
        scripted_rate = success_rate(env_id, controller, args.episodes)
        wrapped = gym.make(env_id)
        raw_speed = steps_per_second(wrapped.unwrapped, args.steps)
        wrapped_speed = steps_per_second(wrapped, args.steps)
        wrapped.close()
        print(f"| {env_id} | {random_rate:.3f} | {scripted_rate:.3f} | {raw_speed:,.0f} | {wrapped_speed:,.0f} |")
    print(f"\n{args.episodes} episodes (seeds 0..{args.episodes - 1}) per success rate; {args.steps} random steps per speed.")


if __name__ == "__main__":
    main()
