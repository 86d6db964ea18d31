"""
The paper's Figure 3: GCSL against TD3 + HER and TRPO on the state-based tasks, trained through the RL Zoo.

Every (algorithm, env) pair with an entry in ``zoo_hyperparams/<algo>.yml`` (GCSL also has GoalLunarLander-v0, with
discrete actions, which TD3 cannot take) is trained for each seed by exactly the command a user would type::

    python -m rl_zoo3.train --algo ALGO --env ENV --gym-packages sb3_gcsl.envs -conf zoo_hyperparams/ALGO.yml \\
        --seed S -n TIMESTEPS --save-freq EVAL_FREQ --eval-freq -1 --num-threads 1 -f LOG_FOLDER/ALGO_ENV_seedS \\
        [-params random_exploration_steps:R learning_starts:L]

``--save-freq`` makes the zoo save a checkpoint every ``EVAL_FREQ`` steps; each checkpoint (and the final model,
when the budget is not a multiple of ``EVAL_FREQ``) is then evaluated with the paper's protocol
(``common.evaluate_checkpoint``, i.e. :func:`sb3_gcsl.common.evaluation.evaluate_goal_policy`): 50 greedy episodes,
distance to the goal at the last step and success. The zoo's own ``EvalCallback`` (``--eval-freq``) records episode
returns, not the final distance, and is switched off. ``wall_seconds`` is the time from the start of the training
process to the checkpoint's file (zoo start-up included, evaluation excluded). One row per evaluation goes to
``benchmarks/results/summary.csv``, which is rewritten after every finished run, so an interrupted benchmark keeps
what it has. A run whose folder already holds its final model is evaluated again without training.

Budgets: without ``--timesteps`` each run uses the hyperparameter file's ``n_timesteps`` (the paper's 2e5 steps,
1e6 for pushing). A smaller ``--timesteps`` also scales the warm-up settings, which would otherwise take the whole
budget: ``random_exploration_steps = min(file value, timesteps // 10)`` (GCSL's uniformly random first steps, 10,000
in the file) and ``learning_starts = min(file value, timesteps // 20)`` (GCSL and TD3, 1,000 in the file), passed as
``-params`` overrides. Smoke test and the run of ``docs/RESULTS.md``::

    python benchmarks/figure3.py --seeds 1 --timesteps 2000 --eval-freq 1000 --log-folder logs/figure3_smoke
    python benchmarks/figure3.py --seeds 3 --timesteps 20000 --eval-freq 5000 --jobs 2
"""

import argparse
import json
import re
import shutil
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from common import (
    EVAL_EPISODES,
    REPO,
    RESULTS_DIR,
    evaluate_checkpoint,
    load_hyperparams,
    run_zoo,
    warmup_overrides,
    write_csv,
    zoo_train_command,
)

ALGOS = ("gcsl", "td3", "trpo")
ENVS = ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLanderContinuous-v0", "GoalLunarLander-v0")
SUMMARY_COLUMNS = ("algo", "env", "seed", "timesteps", "success_rate", "final_distance", "wall_seconds")
TIMING_FILE = "figure3_timing.json"


@dataclass(frozen=True)
class Run:
    """
    One training run of the benchmark.

    :param algo: zoo algorithm name
    :param env_id: environment id
    :param seed: random seed
    :param timesteps: training budget
    :param overrides: ``-params`` overrides of the hyperparameter file
    """

    algo: str
    env_id: str
    seed: int
    timesteps: int
    overrides: tuple[tuple[str, int], ...]


def plan_runs(algos: list[str], envs: list[str], seeds: list[int], timesteps: int | None) -> list[Run]:
    """
    :param algos: zoo algorithm names
    :param envs: environment ids; pairs without an entry in the algorithm's hyperparameter file are skipped
    :param seeds: random seeds
    :param timesteps: budget of every run, or None for the hyperparameter files' ``n_timesteps``
    :return: the runs, seed by seed (so that an interrupted benchmark has whole seeds)
    """
    runs = []
    for seed in seeds:
        for algo in algos:
            hyperparams = load_hyperparams(algo)
            for env_id in envs:
                if env_id not in hyperparams:
                    continue
                budget = int(hyperparams[env_id]["n_timesteps"]) if timesteps is None else timesteps
                overrides = () if timesteps is None else warmup_overrides(hyperparams[env_id], budget)
                runs.append(Run(algo, env_id, seed, budget, overrides))
    return runs


def zoo_command(run: Run, eval_freq: int, log_folder: Path) -> list[str]:
    """
    :param run: the run
    :param eval_freq: checkpoint (evaluation) frequency in env steps
    :param log_folder: the zoo's ``-f`` folder for this run
    :return: the ``python -m rl_zoo3.train`` command line of the run
    """
    return zoo_train_command(
        run.algo, run.env_id, run.seed, run.timesteps, log_folder, run.overrides, extra=("--save-freq", str(eval_freq))
    )


def run_folder(run: Run, log_folder: Path) -> Path:
    """
    :param run: the run
    :param log_folder: the benchmark's log folder
    :return: the zoo's ``-f`` folder for this run (one per run, so the zoo's experiment id is always 1)
    """
    return log_folder / f"{run.algo}_{run.env_id}_seed{run.seed}"


def train(run: Run, eval_freq: int, log_folder: Path) -> tuple[Path, float]:
    """
    Train one run through the zoo, unless its folder already holds the final model; an unfinished one starts again.

    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param log_folder: the benchmark's log folder
    :return: the zoo's experiment folder (checkpoints, final model) and the start time of training (epoch seconds)
    """
    folder = run_folder(run, log_folder)
    experiment = folder / run.algo / f"{run.env_id}_1"
    timing_path = folder / TIMING_FILE
    if (experiment / f"{run.env_id}.zip").is_file() and timing_path.is_file():
        return experiment, json.loads(timing_path.read_text())["start"]
    shutil.rmtree(folder, ignore_errors=True)  # an unfinished run starts again (the zoo would add an experiment)
    folder.mkdir(parents=True)
    start = run_zoo(zoo_command(run, eval_freq, folder), log_path=folder / "train.log")
    timing_path.write_text(json.dumps({"start": start}))
    return experiment, start


def checkpoints(experiment: Path, run: Run, eval_freq: int) -> list[tuple[int | None, Path]]:
    """
    :param experiment: the zoo's experiment folder
    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :return: ``(timesteps, path)`` of the checkpoints within the budget in order, then ``(None, final model)`` if the
        budget is not a multiple of ``eval_freq`` (its timesteps are then the model's ``num_timesteps``)
    """
    found = []
    for path in experiment.glob("rl_model_*_steps.zip"):
        match = re.fullmatch(r"rl_model_(\d+)_steps\.zip", path.name)
        # on-policy algorithms overshoot the budget to a whole rollout: their later checkpoints are left out
        if match and int(match.group(1)) % eval_freq == 0 and int(match.group(1)) <= run.timesteps:
            found.append((int(match.group(1)), path))
    final: list[tuple[int | None, Path]] = [(None, experiment / f"{run.env_id}.zip")] if run.timesteps % eval_freq else []
    return [*sorted(found), *final]


def evaluate_run(run: Run, eval_freq: int, log_folder: Path, n_eval_episodes: int) -> list[dict[str, Any]]:
    """
    Train one run (if needed), then evaluate every checkpoint with the paper's protocol.

    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param log_folder: the benchmark's log folder
    :param n_eval_episodes: greedy episodes per evaluation
    :return: one summary row per evaluation
    """
    # Imported here, so that importing this module (benchmarks/plot_figure3.py does) loads neither torch nor the zoo
    import torch as th

    th.set_num_threads(1)
    experiment, start = train(run, eval_freq, log_folder)
    rows = []
    for timesteps, path in checkpoints(experiment, run, eval_freq):
        num_timesteps, result = evaluate_checkpoint(run.algo, path, run.env_id, run.seed, n_eval_episodes)
        rows.append(
            {
                "algo": run.algo,
                "env": run.env_id,
                "seed": run.seed,
                "timesteps": num_timesteps if timesteps is None else timesteps,
                "success_rate": round(result["success_rate"], 4),
                "final_distance": round(result["final_distance"], 4),
                "wall_seconds": round(path.stat().st_mtime - start, 1),
            }
        )
    return rows


def write_summary(rows: list[dict[str, Any]], path: Path) -> None:
    """
    :param rows: summary rows
    :param path: the CSV file, rewritten
    """
    order = {name: i for i, name in enumerate(ALGOS)}
    rows = sorted(rows, key=lambda row: (order[row["algo"]], ENVS.index(row["env"]), row["seed"], row["timesteps"]))
    write_csv(rows, path, SUMMARY_COLUMNS)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=int, default=3, help="number of seeds per (algo, env): 0, 1, ..., N - 1")
    parser.add_argument("--timesteps", type=int, help="budget of every run (default: the files' n_timesteps)")
    parser.add_argument("--eval-freq", type=int, default=10_000, help="evaluate every this many env steps")
    parser.add_argument("--eval-episodes", type=int, default=EVAL_EPISODES, help="greedy episodes per evaluation")
    parser.add_argument("--algos", nargs="+", default=list(ALGOS), choices=ALGOS)
    parser.add_argument("--envs", nargs="+", default=list(ENVS), choices=ENVS)
    parser.add_argument("--jobs", type=int, default=1, help="runs trained in parallel (one thread each)")
    parser.add_argument("--log-folder", type=Path, default=REPO / "logs" / "figure3", help="zoo logs (git-ignored)")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "summary.csv")
    args = parser.parse_args()
    if args.eval_freq < 1 or (args.timesteps is not None and args.timesteps < args.eval_freq):
        parser.error("--eval-freq must be at least 1 and at most --timesteps")

    runs = plan_runs(args.algos, args.envs, list(range(args.seeds)), args.timesteps)
    log_folder = args.log_folder.resolve()
    rows: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=args.jobs) as executor:
        futures = {}
        for run in runs:
            print(" ".join(zoo_command(run, args.eval_freq, run_folder(run, log_folder))), flush=True)
            futures[executor.submit(evaluate_run, run, args.eval_freq, log_folder, args.eval_episodes)] = run
        for future in as_completed(futures):
            run = futures[future]
            run_rows = future.result()
            rows += run_rows
            write_summary(rows, args.output)
            last = run_rows[-1]
            print(
                f"done {run.algo} {run.env_id} seed {run.seed}: {last['timesteps']} steps, "
                f"success {last['success_rate']:.2f}, "
                f"final distance {last['final_distance']:.3f}, {last['wall_seconds']:.0f} s",
                flush=True,
            )


if __name__ == "__main__":
    main()
