"""
Final success of finished benchmark runs, side by side: rows of ``figure3.py`` (``summary.csv``: one per hyperparameter
file, ``--figure3 gcsl td3``) and of ``ablation.py`` (``variants.csv``: one per GCSL variant, ``--variants``), on one
env at one budget. Per row: the success rate of every seed at the end, its mean and standard deviation over seeds, the
mean of the last ``--last`` evaluations (less sensitive to one evaluation's 50 goals), the final distance, and the
success pooled over all seeds' final evaluations with a 95% Wilson interval (``--eval-episodes`` episodes per seed):
two rows whose intervals overlap are not told apart by this evaluation.

    python -m benchmarks final_success --env GoalFourRooms-v0 --budget 200000 --figure3 gcsl td3 \\
        --variants "sampled, time-varying"
"""

import argparse
import math
from pathlib import Path

import pandas as pd

from benchmarks.common import EVAL_EPISODES, RESULTS_DIR, mean_std, print_table
from sb3_gcsl.common.validation import positive_int


def wilson_interval(successes: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """
    :param successes: number of successes
    :param n: number of trials
    :param z: the normal quantile (1.96: 95%)
    :return: the Wilson score interval of the success probability
    """
    p = successes / n
    centre = (p + z**2 / (2 * n)) / (1 + z**2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z**2 / (4 * n**2)) / (1 + z**2 / n)
    return centre - half, centre + half


def summarize(name: str, runs: pd.DataFrame, last: int, eval_episodes: int) -> dict[str, str]:
    """
    :param name: the row's name
    :param runs: the evaluations of the row's runs (columns ``seed``, ``step``, ``success_rate``, ``final_distance``)
    :param last: how many of the last evaluations of each seed to average
    :param eval_episodes: episodes per evaluation
    :return: the table row
    """
    runs = runs.sort_values(["seed", "step"])
    final = runs.groupby("seed").tail(1)
    tail = runs.groupby("seed").tail(last).groupby("seed")["success_rate"].mean()
    successes = (final["success_rate"] * eval_episodes).round().sum()
    low, high = wilson_interval(successes, eval_episodes * len(final))
    return {
        "row": name,
        "seeds": str(len(final)),
        "final step": "/".join(str(step) for step in final["step"].unique()),
        "success per seed": ", ".join(f"{value:.2f}" for value in final["success_rate"]),
        "success (mean ± std)": mean_std(final["success_rate"]),
        f"last {last} evaluations": mean_std(tail),
        "final distance": mean_std(final["final_distance"], 3),
        "pooled, 95% interval": f"{successes / (eval_episodes * len(final)):.2f} [{low:.2f}, {high:.2f}]",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", required=True)
    parser.add_argument("--budget", type=positive_int, required=True, help="the runs' budget (env steps)")
    parser.add_argument("--figure3", nargs="*", default=[], help="algos of summary.csv (figure3.py's rows)")
    parser.add_argument("--variants", nargs="*", default=[], help="variants of variants.csv (ablation.py's rows)")
    parser.add_argument("--last", type=positive_int, default=3, help="evaluations averaged at the end of each run")
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES, help="episodes per evaluation")
    parser.add_argument("--summary", type=Path, default=RESULTS_DIR / "summary.csv")
    parser.add_argument("--variants-csv", type=Path, default=RESULTS_DIR / "variants.csv")
    args = parser.parse_args()

    # (names, CSV, its column naming the row, its evaluation-step and budget columns, the row's label)
    sources = [
        (args.figure3, args.summary, "algo", "timesteps", "budget", "{} (figure3.py)"),
        (args.variants, args.variants_csv, "variant", "eval_timesteps", "timesteps", "GCSL {} (ablation.py)"),
    ]
    rows = []
    for names, path, name_column, step_column, budget_column, label in sources:
        if not names:
            continue
        results = pd.read_csv(path).rename(columns={step_column: "step"})
        results = results[(results["env"] == args.env) & (results[budget_column] == args.budget)]
        for name in names:
            runs = results[results[name_column] == name]
            if runs.empty:
                parser.error(f"{path} has no '{name}' runs on {args.env} at budget {args.budget}")
            rows.append(summarize(label.format(name), runs, args.last, args.eval_episodes))
    if not rows:
        parser.error("name at least one row: --figure3 ALGO ... or --variants VARIANT ...")
    print_table(rows, list(rows[0]))


if __name__ == "__main__":
    main()
