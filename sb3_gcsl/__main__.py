"""
Train GCSL on a goal env, save the model, then report the paper's metrics over greedy episodes.

    python -m sb3_gcsl                       # GoalFourRooms-v0, 20,000 steps
    python -m sb3_gcsl --env FetchReach-v4 --timesteps 2e4

The env ids of sb3_gcsl.envs are always there; gymnasium-robotics (Fetch, PointMaze, ...) is imported only for an id
that is not registered otherwise; --gym-packages imports the modules that register any other env.

Ctrl-C stops training at the next env step, saves the model and its replay buffer, and prints the command that
continues the run (--resume); the exit status is then 130, as for any interrupted command.
"""

import argparse
import contextlib
import difflib
import importlib
import inspect
import io
import shlex
import signal
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.env_util import make_vec_env

import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)
from sb3_gcsl import GCSL
from sb3_gcsl.common.evaluation import evaluate_goal_policy
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.envs.wrappers import make_goal_env

#: The exit status of a run stopped by Ctrl-C (128 + SIGINT, the shell's convention)
INTERRUPTED_EXIT_STATUS = 130
#: Examples of gymnasium-robotics ids, for the unknown-env message
ROBOTICS_EXAMPLES = ("FetchReach-v4", "FetchPush-v4", "PointMaze_UMaze-v3")


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Shows each option's default and keeps the description's line breaks."""


def package_env_ids() -> list[str]:
    """:return: the env ids that ``sb3_gcsl.envs`` registers"""
    return [env_id for env_id, spec in gym.registry.items() if str(spec.entry_point).startswith("sb3_gcsl.")]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """
    The command line of ``python -m sb3_gcsl``.

    :param argv: the arguments (None: ``sys.argv[1:]``)
    :return: the parsed arguments
    """
    parser = argparse.ArgumentParser(prog="python -m sb3_gcsl", description=__doc__, formatter_class=_HelpFormatter)
    parser.add_argument(
        "--env",
        default="GoalFourRooms-v0",
        help=f"goal env id: one of this package's ({', '.join(package_env_ids())}), gymnasium-robotics' (e.g. "
        f"{', '.join(ROBOTICS_EXAMPLES)}) or one that --gym-packages registers",
    )
    parser.add_argument(
        "--gym-packages",
        nargs="+",
        default=[],
        metavar="MODULE",
        help="modules to import first, for the env ids they register (as rl_zoo3's option of that name)",
    )
    parser.add_argument("--timesteps", type=positive_int, default=20_000, help="env steps of training, in all")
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
    parser.add_argument(
        "--resume",
        action="store_true",
        help="continue the run saved at --save (the model and its replay buffer, e.g. after Ctrl-C) up to --timesteps",
    )
    parser.add_argument("--no-progress-bar", action="store_true", help="do not show the training progress bar")
    return parser.parse_args(argv)


def register_env(env_id: str, gym_packages: list[str]) -> None:
    """
    Make ``env_id`` available: import ``gym_packages``; the ids of ``sb3_gcsl.envs`` are registered on import; any
    other id is looked up after registering gymnasium-robotics' envs, when it is installed. An id still unknown then
    ends the program with a one-line error.

    :param env_id: the env id given on the command line
    :param gym_packages: the modules of ``--gym-packages``
    """
    for module in gym_packages:
        try:
            importlib.import_module(module)
        except ImportError as error:
            _exit_with_error(f"--gym-packages {module}: {error}")
    if env_id in gym.registry:
        return
    # Its import prints a notice about its AdroitHand envs to stderr, unrelated to goal envs
    with contextlib.suppress(ImportError), contextlib.redirect_stderr(io.StringIO()):
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)
    if env_id not in gym.registry:
        close = difflib.get_close_matches(env_id, list(gym.registry), n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        _exit_with_error(
            f"unknown env {env_id!r}{hint}. This package has {', '.join(package_env_ids())}; gymnasium-robotics' "
            f"ids (e.g. {', '.join(ROBOTICS_EXAMPLES)}) work when it is installed; for another package's env, name "
            "the module that registers it: --gym-packages MODULE."
        )


def _exit_with_error(message: str) -> None:
    """End the program with ``message`` on one line of stderr and argparse's exit status for bad arguments (2)."""
    print(f"python -m sb3_gcsl: error: {message}", file=sys.stderr)
    raise SystemExit(2)


class StopOnInterrupt(BaseCallback):
    """
    Ends ``learn`` at the next env step once :attr:`interrupted` is set (by :func:`interrupt_flag`'s SIGINT handler),
    so that the model and its replay buffer are consistent and can be saved.
    """

    def __init__(self) -> None:
        super().__init__()
        self.interrupted = False

    def _on_step(self) -> bool:
        return not self.interrupted


@contextlib.contextmanager
def interrupt_flag(callback: StopOnInterrupt) -> Iterator[None]:
    """
    While active, the first Ctrl-C (SIGINT) sets ``callback.interrupted`` instead of raising ``KeyboardInterrupt``; a
    second one interrupts at once, as usual.

    :param callback: the callback that stops training
    """

    def handle(signum: int, frame: object) -> None:
        callback.interrupted = True
        signal.signal(signal.SIGINT, previous)

    previous = signal.signal(signal.SIGINT, handle)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def resume_command(args: argparse.Namespace) -> str:
    """:return: the command line that continues the run of ``args`` from its saved files"""
    words = ["python", "-m", "sb3_gcsl", "--env", args.env]
    if args.gym_packages:
        words += ["--gym-packages", *args.gym_packages]
    words += ["--timesteps", str(args.timesteps), "--save", args.save, "--seed", str(args.seed)]
    if args.eval_episodes != 50:
        words += ["--eval-episodes", str(args.eval_episodes)]
    return shlex.join([*words, "--resume"])


def build_model(args: argparse.Namespace, path: str, buffer_path: str) -> GCSL:
    """
    A new model, or with ``--resume`` the saved one with its replay buffer (reseeded with the seed plus its steps).

    :param args: the command line
    :param path: the model's path, without ``.zip``
    :param buffer_path: the replay buffer's path, without ``.pkl``
    :return: the model to train
    """
    env = make_goal_env(args.env)
    if not args.resume:
        return GCSL("MultiInputPolicy", env, random_exploration_steps=args.random_steps, seed=args.seed)
    if not Path(f"{path}.zip").is_file():
        _exit_with_error(f"--resume: no saved model at {path}.zip; train without --resume first, or give its --save.")
    model = GCSL.load(path, env=env)
    if Path(f"{buffer_path}.pkl").is_file():
        model.load_replay_buffer(buffer_path)
    else:
        print(f"no replay buffer at {buffer_path}.pkl: continuing with an empty one", file=sys.stderr)
    model.set_random_seed(args.seed + model.num_timesteps)
    return model


def main(argv: list[str] | None = None) -> None:
    """
    Train, save and evaluate, as the module docstring says; the arguments are checked before anything is built.

    :param argv: the command line arguments (None: ``sys.argv[1:]``)
    """
    args = parse_args(argv)
    register_env(args.env, args.gym_packages)
    path = args.save.replace("<env>", args.env)
    buffer_path = f"{path}_replay_buffer"

    model = build_model(args, path, buffer_path)
    stop = StopOnInterrupt()
    print(f"training GCSL on {args.env} to {args.timesteps} steps (Ctrl-C saves the model and stops)", flush=True)
    start = time.perf_counter()
    with interrupt_flag(stop):
        model.learn(
            max(0, args.timesteps - model.num_timesteps),
            callback=stop,
            reset_num_timesteps=not args.resume,
            progress_bar=not args.no_progress_bar,
        )
    train_seconds = time.perf_counter() - start
    # Save first: a failing evaluation must not lose the trained model
    model.save(path)
    if stop.interrupted:
        model.save_replay_buffer(buffer_path)
        print(
            f"interrupted at step {model.num_timesteps} of {args.timesteps}: model saved to {path}.zip, its replay "
            f"buffer to {buffer_path}.pkl\nto continue: {resume_command(args)}"
        )
        raise SystemExit(INTERRUPTED_EXIT_STATUS)
    print(f"env: {args.env}  timesteps: {model.num_timesteps}  training time: {train_seconds:.0f} s")
    print(f"model saved to {path}.zip")
    eval_env = make_vec_env(lambda: make_goal_env(args.env), n_envs=1, seed=args.seed + 1000)
    result = evaluate_goal_policy(model, eval_env, n_eval_episodes=args.eval_episodes)
    print(f"greedy success rate over {args.eval_episodes} episodes: {result['success_rate']:.2f}")
    print(f"mean final distance to the goal: {result['final_distance']:.3f}")


def run() -> None:
    """``main()``, with a Ctrl-C outside training (building the model, evaluating) ending it without a traceback."""
    try:
        main()
    except KeyboardInterrupt:
        print("python -m sb3_gcsl: interrupted (a model saved before, if any, is intact)", file=sys.stderr)
        raise SystemExit(INTERRUPTED_EXIT_STATUS) from None


if __name__ == "__main__":
    run()
