"""
Coarse sweep of TRPO's batch size (``n_steps``) on GoalFourRooms-v0, as the paper did for its TRPO baseline (A.2).

For each batch size, trains with the RL Zoo (``python -m rl_zoo3.train --algo trpo ... -params n_steps:N``, skipped
when the run's folder already holds a model), then evaluates the final model with the paper's protocol (50 greedy
episodes, distance to the goal at the last step, success) and writes ``benchmarks/results/trpo_batch_sweep.csv``::

    python benchmarks/trpo_batch_sweep.py --timesteps 36864 --n-steps 1024 2048 4096
"""

import argparse
import csv
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
from sb3_contrib import TRPO

import sb3_gcsl.envs  # noqa: F401  (registers GoalFourRooms-v0)
from sb3_gcsl.common.evaluation import evaluate_goal_policy

REPO = Path(__file__).resolve().parents[1]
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
        command = [
            sys.executable, "-m", "rl_zoo3.train", "--algo", "trpo", "--env", ENV_ID, "--gym-packages", "sb3_gcsl.envs",
            "-conf", str(REPO / "zoo_hyperparams" / "trpo.yml"), "-n", str(timesteps), "--seed", str(seed),
            "--num-threads", "1", "-params", f"n_steps:{n_steps}", "--eval-freq", "-1", "-f", str(log_folder),
        ]  # fmt: skip
        subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return run_dir


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--timesteps", type=int, default=36864, help="budget per run (a multiple of every n_steps)")
    parser.add_argument("--n-steps", type=int, nargs="+", default=[1024, 2048, 4096])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--log-folder", type=Path, default=REPO / "benchmarks" / "raw" / "trpo_batch_sweep")
    parser.add_argument("--output", type=Path, default=REPO / "benchmarks" / "results" / "trpo_batch_sweep.csv")
    args = parser.parse_args()

    rows = []
    for n_steps in args.n_steps:
        run_dir = train(n_steps, args.timesteps, args.seed, args.log_folder / f"n_steps_{n_steps}")
        with open(run_dir / "0.monitor.csv") as monitor_file:
            monitor_file.readline()  # the JSON header line
            episodes = list(csv.DictReader(monitor_file))
        model = TRPO.load(run_dir / f"{ENV_ID}.zip", device="cpu")
        env = gym.make(ENV_ID)
        env.reset(seed=args.seed + 1000)
        evaluation = evaluate_goal_policy(model, env, n_eval_episodes=args.eval_episodes)
        rows.append(
            {
                "env": ENV_ID,
                "n_steps": n_steps,
                "timesteps": model.num_timesteps,
                "seed": args.seed,
                "train_success_last_100_episodes": round(np.mean([e["is_success"] == "True" for e in episodes[-100:]]), 4),
                "eval_success_rate": round(evaluation["success_rate"], 4),
                "eval_final_distance": round(evaluation["final_distance"], 4),
            }
        )
    args.output.parent.mkdir(parents=True, exist_ok=True)
    with open(args.output, "w", newline="") as output_file:
        writer = csv.DictWriter(output_file, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(" | ".join(rows[0]))
    for row in rows:
        print(" | ".join(str(value) for value in row.values()))


if __name__ == "__main__":
    main()
