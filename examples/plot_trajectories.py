"""Train GCSL briefly on one of the paper's envs and plot greedy trajectories like the paper's Figure 8.

Usage: ``python examples/plot_trajectories.py GoalLunarLander-v0 --timesteps 20000``; writes
``docs/figures/trajectories_<env id>.png``.
"""

import argparse
import os

import gymnasium as gym

import sb3_gcsl.envs  # noqa: F401  (registers the env ids)
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.plotting import collect_trajectories, plot_trajectories


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("env_id", nargs="?", default="GoalLunarLander-v0")
    parser.add_argument("--timesteps", type=positive_int, default=20_000)
    parser.add_argument("--episodes", type=positive_int, default=6)
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--output-dir", default=os.path.join("docs", "figures"))
    parser.add_argument(
        "--load", default=None, help="plot a saved GCSL model (e.g. from python -m sb3_gcsl) instead of training"
    )
    args = parser.parse_args()

    env = gym.make(args.env_id)
    if args.load:
        model = GCSL.load(args.load)
    else:
        model = GCSL("MultiInputPolicy", env, seed=args.seed, verbose=1)
        model.learn(args.timesteps)
    paths, goals = collect_trajectories(model, gym.make(args.env_id), args.episodes, seed=args.seed + 1)
    env.reset(seed=args.seed + 1)  # the layout of some envs (Lunar Lander's terrain) is drawn at reset
    os.makedirs(args.output_dir, exist_ok=True)
    path = os.path.join(args.output_dir, f"trajectories_{args.env_id}.png")
    plot_trajectories(env, paths, goals, path, title=f"GCSL on {args.env_id}, {model.num_timesteps} steps")
    print(f"Saved {path}")


if __name__ == "__main__":
    main()
