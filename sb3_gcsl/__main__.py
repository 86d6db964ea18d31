"""
Train GCSL on a goal env, then report the paper's metrics over greedy episodes and save the model.

    python -m sb3_gcsl                       # GoalFourRooms-v0, 20,000 steps
    python -m sb3_gcsl --env FetchReach-v4 --timesteps 30000
"""

import argparse
import time

import gymnasium as gym
from stable_baselines3.common.env_util import make_vec_env

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import GCSL
from sb3_gcsl.common.evaluation import evaluate_goal_policy
from sb3_gcsl.envs.wrappers import make_goal_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRooms-v0", help="registered goal env id")
    parser.add_argument("--timesteps", type=int, default=20_000, help="env steps of training")
    parser.add_argument("--random-steps", type=int, default=5_000, help="first steps with uniformly random actions")
    parser.add_argument("--eval-episodes", type=int, default=50, help="greedy evaluation episodes")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--save", default=None, help="model path (default: gcsl_<env>)")
    args = parser.parse_args()

    try:
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
    except ImportError:
        pass

    start = time.perf_counter()
    model = GCSL("MultiInputPolicy", make_goal_env(args.env), random_exploration_steps=args.random_steps, seed=args.seed)
    model.learn(args.timesteps)
    train_seconds = time.perf_counter() - start
    eval_env = make_vec_env(lambda: make_goal_env(args.env), n_envs=1, seed=args.seed + 1000)
    result = evaluate_goal_policy(model, eval_env, n_eval_episodes=args.eval_episodes)
    path = args.save or f"gcsl_{args.env}"
    model.save(path)
    print(f"env: {args.env}  timesteps: {model.num_timesteps}  training time: {train_seconds:.0f} s")
    print(f"greedy success rate over {args.eval_episodes} episodes: {result['success_rate']:.2f}")
    print(f"mean final distance to the goal: {result['final_distance']:.3f}")
    print(f"model saved to {path}.zip")


if __name__ == "__main__":
    main()
