"""
Is the offline fall overfitting? For trained runs of ``ogbench_offline`` (their checkpoints in ``--log-dir``), at every
checkpoint: the mean negative log-likelihood of the taken actions, and the head's fit (the accuracy of the most
likely bins, or the Gaussian's action error), of the acting weights (the moving average where the run keeps one) on
relabeled tuples drawn with the run's own rule from

- ``seen``: the first ``--episodes`` episodes of the run's dataset (trained on), and
- ``held-out``: as many episodes regenerated with OGBench's procedure at another seed (``--heldout-seed``; written
  to ``--data-dir`` as ``<dataset>-heldout<seed>.npz`` if missing), which no run trained on;

the same ``--batches`` minibatches of ``--batch-size`` tuples at every checkpoint (NumPy and torch seeded alike). Each
row also has the run's overall success at that step, from ``--success`` (the evaluation with the most episodes).
If the held-out likelihood gets worse while the seen one improves, the policy overfits its data; if both improve
while success falls, the fall is not in the objective. One row per run, checkpoint and data in ``--output``::

    python -m benchmarks likelihood_diagnostics --datasets pointmaze-medium-navigate-v0 \\
        --variants time-varying-9bins-future-ema9998 --seeds 2
"""

import argparse
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import RESULTS_DIR, describe_machine, merge_csv_rows, print_table
from benchmarks.offline.ogbench_offline import Dataset, Run, add_run_arguments, read_rows, row_key, saved_checkpoints
from sb3_gcsl.common.validation import non_negative_int, positive_int

COLUMNS = ("dataset", "variant", "seed", "gradient_steps", "data", "nll", "fit", "overall", "machine")


def heldout_episodes(dataset: str, args: argparse.Namespace) -> Path:
    """:return: the held-out episodes' file, regenerated with OGBench's procedure at ``--heldout-seed`` if missing"""
    from sb3_gcsl.envs.ogbench import generate_dataset

    path = args.data_dir / f"{dataset}-heldout{args.heldout_seed}.npz"
    if not path.is_file():
        tmp = path.with_name(f".{path.stem}.tmp.npz")
        generate_dataset(dataset, tmp, num_episodes=args.episodes, seed=args.heldout_seed)
        os.replace(tmp, path)
    return path


def likelihood(
    checkpoint: Path, episodes: list[dict[str, Any]], env: Any, batches: int, batch_size: int
) -> tuple[float, float]:
    """
    :param checkpoint: a saved model
    :param episodes: the episodes to draw relabeled tuples from
    :param env: the run's env
    :param batches: minibatches to average over
    :param batch_size: tuples per minibatch
    :return: the acting weights' mean negative log-likelihood and fit over the minibatches
    """
    import torch as th

    from sb3_gcsl import GCSL

    buffer_size = sum(len(episode["actions"]) for episode in episodes) + env.spec.max_episode_steps
    model = GCSL.load(checkpoint, env=env, device="cpu", buffer_size=buffer_size)
    model.add_demonstrations(episodes)
    policy = model.acting_policy
    policy.set_training_mode(False)
    np.random.seed(0)
    th.manual_seed(0)
    values = []
    with th.no_grad():
        for _ in range(batches):
            batch = model.replay_buffer.sample(batch_size)
            outputs = policy(batch.observations, batch.horizons)
            nll = policy.head.negative_log_likelihood(outputs, batch.actions).mean()
            values.append((nll.item(), policy.head.fit_statistic(outputs, batch.actions).item()))
    nll, fit = np.mean(values, axis=0)
    return float(nll), float(fit)


def success_at(rows: Sequence[dict[str, str]], run: Run, steps: int) -> float | None:
    """:return: the run's overall success at ``steps`` in ``rows`` (the evaluation with the most episodes), or None"""
    matching = [row for row in rows if row_key(row) == run.key(steps)]
    return float(max(matching, key=lambda row: int(row["eval_episodes"]))["overall"]) if matching else None


def diagnose(dataset: str, variant: str, seed: int, args: argparse.Namespace) -> list[dict[str, Any]]:
    """:return: the rows of one run (see the module docstring)"""
    import torch as th

    from sb3_gcsl.envs.ogbench import load_ogbench_dataset, make_ogbench_env

    th.set_num_threads(1)
    run = Run(
        Dataset(dataset, args.data_dir / f"{dataset}.npz", args.dataset_episodes, 0, True), variant, seed, args.batch_size
    )
    checkpoints = saved_checkpoints(args.log_dir / run.name)
    if not checkpoints:
        raise SystemExit(
            f"{args.log_dir / run.name} has no checkpoint: train the run first (python -m benchmarks suite ogbench)"
        )
    env = make_ogbench_env(dataset)
    data = {
        "seen": load_ogbench_dataset(run.dataset.path, env=env, max_episodes=args.episodes),
        "held-out": load_ogbench_dataset(heldout_episodes(dataset, args), env=env),
    }
    evaluations = [row for path in args.success for row in read_rows(path)]
    rows = []
    for steps, checkpoint in sorted(checkpoints.items()):
        for name, episodes in data.items():
            nll, fit = likelihood(checkpoint, episodes, env, args.batches, args.batch_size_nll)
            row = dict(dataset=dataset, variant=variant, seed=seed, gradient_steps=steps, data=name)
            row.update(nll=round(nll, 4), fit=round(fit, 4), overall=success_at(evaluations, run, steps))
            rows.append({**row, "machine": describe_machine()})
            print(f"{run.name} {steps} {name}: nll {nll:.4f}, fit {fit:.4f}", flush=True)
    return rows


def main(argv: Sequence[str] | None = None) -> None:
    """
    Diagnose the runs (see the module docstring).

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser)
    parser.add_argument("--variants", nargs="+", required=True, help="variants of ogbench_offline (as trained)")
    parser.add_argument("--episodes", type=positive_int, default=100, help="seen and held-out episodes")
    parser.add_argument("--heldout-seed", type=non_negative_int, default=12345)
    parser.add_argument("--batches", type=positive_int, default=20)
    parser.add_argument("--batch-size-nll", type=positive_int, default=1024, help="tuples per minibatch")
    default_success = [RESULTS_DIR / "ogbench.csv", RESULTS_DIR / "ogbench_long.csv"]
    parser.add_argument("--success", nargs="+", type=Path, default=default_success, help="the runs' evaluations")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "likelihood_diagnostics.csv")
    args = parser.parse_args(argv)
    rows = [
        row
        for dataset in args.datasets
        for variant in args.variants
        for seed in args.seeds
        for row in diagnose(dataset, variant, seed, args)
    ]

    def diagnosis_key(row: dict[str, Any]) -> tuple[str, ...]:
        return tuple(str(row[name]) for name in COLUMNS[:5])

    def row_order(row: dict[str, Any]) -> tuple[Any, ...]:
        return row["dataset"], row["variant"], int(row["seed"]), int(row["gradient_steps"]), row["data"] != "seen"

    merge_csv_rows(rows, args.output, read_rows, diagnosis_key, row_order, COLUMNS)
    print_table([dict(row) for row in read_rows(args.output)], list(COLUMNS[:-1]))


if __name__ == "__main__":
    main()
