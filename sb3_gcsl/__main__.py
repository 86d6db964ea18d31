"""
Train GCSL on a goal env, save the model, then report the paper's metrics over greedy episodes.

    python -m sb3_gcsl                       # GoalFourRooms-v0, 20,000 steps
    python -m sb3_gcsl --env FetchReach-v4 --timesteps 30000

The env ids of sb3_gcsl.envs are always there; gymnasium-robotics (Fetch, PointMaze, ...) is imported only for an id
that is not registered otherwise.
"""

import argparse
import inspect
import time

import gymnasium as gym
from stable_baselines3.common.env_util import make_vec_env

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import GCSL
from sb3_gcsl.common.evaluation import evaluate_goal_policy
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.envs.wrappers import make_goal_env


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Shows each option's default and keeps the description's line breaks."""


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """
    The command line of ``python -m sb3_gcsl``.

    :param argv: the arguments (None: ``sys.argv[1:]``)
    :return: the parsed arguments
    """
    parser = argparse.ArgumentParser(prog="python -m sb3_gcsl", description=__doc__, formatter_class=_HelpFormatter)
    parser.add_argument("--env", default="GoalFourRooms-v0", help="registered goal env id")
    parser.add_argument("--timesteps", type=positive_int, default=20_000, help="env steps of training")
    parser.add_argument(
        "--random-steps",
        type=non_negative_int,
        default=inspect.signature(GCSL).parameters["random_exploration_steps"].default,
        help="first steps with uniformly random actions (GCSL's random_exploration_steps; the default is the "
        "library's and the paper's)",
    )
    parser.add_argument("--eval-episodes", type=positive_int, default=50, help="greedy evaluation episodes")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the model and of the training env")
    parser.add_argument("--save", default="gcsl_<env>", help="model path (.zip is added); <env> stands for the env id")
    parser.add_argument("--no-progress-bar", action="store_true", help="do not show the training progress bar")
    return parser.parse_args(argv)


def register_env(env_id: str) -> None:
    """
    Make ``env_id`` available: the ids of ``sb3_gcsl.envs`` are registered on import; any other id is looked up
    after registering gymnasium-robotics' envs, when it is installed (importing it prints warnings of its own).

    :param env_id: the env id given on the command line
    """
    if env_id in gym.registry:
        return
    try:
        import gymnasium_robotics
    except ImportError:
        return  # gym.make then names the missing id
    gym.register_envs(gymnasium_robotics)


def main(argv: list[str] | None = None) -> None:
    """
    Train, save and evaluate, as the module docstring says; the arguments are checked before anything is built.

    :param argv: the command line arguments (None: ``sys.argv[1:]``)
    """
    args = parse_args(argv)
    register_env(args.env)

    model = GCSL("MultiInputPolicy", make_goal_env(args.env), random_exploration_steps=args.random_steps, seed=args.seed)
    start = time.perf_counter()
    model.learn(args.timesteps, progress_bar=not args.no_progress_bar)
    train_seconds = time.perf_counter() - start
    # Save first: a failing evaluation must not lose the trained model
    path = args.save.replace("<env>", args.env)
    model.save(path)
    print(f"env: {args.env}  timesteps: {model.num_timesteps}  training time: {train_seconds:.0f} s")
    print(f"model saved to {path}.zip")
    eval_env = make_vec_env(lambda: make_goal_env(args.env), n_envs=1, seed=args.seed + 1000)
    result = evaluate_goal_policy(model, eval_env, n_eval_episodes=args.eval_episodes)
    print(f"greedy success rate over {args.eval_episodes} episodes: {result['success_rate']:.2f}")
    print(f"mean final distance to the goal: {result['final_distance']:.3f}")


if __name__ == "__main__":
    main()
