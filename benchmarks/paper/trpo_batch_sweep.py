"""
Coarse sweep of TRPO's batch size (``n_steps``) on GoalFourRooms-v0, as the paper did for its TRPO baseline (A.2).

For each batch size, trains with the RL Zoo (``python -m rl_zoo3.train --algo trpo ... -params n_steps:N``, skipped
when the run's folder already holds a model), then evaluates the final model with the paper's protocol (50 greedy
episodes, distance to the goal at the last step, success) and writes ``benchmarks/results/trpo_batch_sweep.csv``::

    python -m benchmarks trpo_batch_sweep --timesteps 36864 --n-steps 1024 2048 4096
"""

import argparse
from pathlib import Path

from benchmarks.common import (
    EVAL_EPISODES,
    RESULTS_DIR,
    evaluate_checkpoint,
    monitor_episodes,
    print_table,
    run_zoo,
    success_rate,
    write_csv,
    zoo_train_command,
)
from sb3_gcsl.common.validation import non_negative_int, positive_int

ENV_ID = "GoalFourRooms-v0"


def train(n_steps: int, timesteps: int, seed: int, log_folder: Path) -> Path:
    """
    Train TRPO through the zoo with ``zoo_hyperparams/trpo.yml`` and the given batch size, unless already done.

    :param n_steps: TRPO's batch size (env steps per update)
    :param timesteps: training budget
    :param seed: random seed
    :param log_folder: the zoo's log folder for this batch size
    :return: the run folder (``monitor.csv``, final model)
    """
    run_dir = log_folder / "trpo" / f"{ENV_ID}_1"
    if not (run_dir / f"{ENV_ID}.zip").is_file():
        run_zoo(zoo_train_command("trpo", ENV_ID, seed, timesteps, log_folder.resolve(), params=[("n_steps", n_steps)]))
    return run_dir


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=positive_int, default=36864, help="budget per run (a multiple of every n_steps)")
    parser.add_argument("--n-steps", type=positive_int, nargs="+", default=[1024, 2048, 4096])
    parser.add_argument("--seed", type=non_negative_int, default=0)
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES)
    parser.add_argument("--log-folder", type=Path, default=RESULTS_DIR.parent / "raw" / "trpo_batch_sweep")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "trpo_batch_sweep.csv")
    args = parser.parse_args()

    rows = []
    for n_steps in args.n_steps:
        run_dir = train(n_steps, args.timesteps, args.seed, args.log_folder / f"n_steps_{n_steps}")
        episodes = monitor_episodes(run_dir)
        timesteps, evaluation = evaluate_checkpoint("trpo", run_dir / f"{ENV_ID}.zip", ENV_ID, args.seed, args.eval_episodes)
        rows.append(
            {
                "env": ENV_ID,
                "n_steps": n_steps,
                "timesteps": timesteps,
                "seed": args.seed,
                "train_success_last_100_episodes": round(success_rate(e["is_success"] for e in episodes[-100:]), 4),
                "eval_success_rate": round(evaluation["success_rate"], 4),
                "eval_final_distance": round(evaluation["final_distance"], 4),
            }
        )
    print_table(rows, list(rows[0]))
    print(f"wrote {write_csv(rows, args.output)}")


if __name__ == "__main__":
    main()
