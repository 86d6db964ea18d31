"""
Plot the Figure 6 benchmark (``benchmarks/paper/figure6.py``): success rate and final distance against env steps, mean over
seeds (line) and standard deviation (shaded), one line per method, the scripted expert as a dashed line. Prints, per
method, the evaluation at step 0 (after the initialisation), the lowest later one and the last one (mean +- std over
seeds): the paper's claim is that TD3-HER first drops below its behaviour-cloned start and GCSL does not; then the
success rate at ``--steps`` and its mean over all evaluations after step 0 (how fast a method learns, as one number;
mean +- std over seeds); with ``--per-seed``, also every run's success rate at every evaluation::

    python -m benchmarks plot_figure6 [--csv benchmarks/results/figure6.csv] [--output docs/figures/figure6.png] \
        [--steps 10000 30000 50000 100000] [--per-seed]

The CSV keeps the runs of every ``figure6.py`` budget; the plot shows one (``--budget``, default the largest).
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import REPO, RESULTS_DIR, print_table, save_figure, seed_count
from sb3_gcsl.common.validation import positive_int

LABELS = {
    "gcsl": "GCSL",
    "gcsl_demos": "GCSL + demonstrations",
    "gcsl_demos_random": "GCSL + demonstrations, random phase kept",
    "td3": "TD3-HER",
    "td3_demos": "TD3-HER + demonstrations (BC actor, PE critic)",
    "td3_l2": "TD3-HER, action penalty",
    "td3_demos_l2": "TD3-HER + demonstrations, action penalty",
}
METRICS = {"success_rate": "success rate", "final_distance": "final distance to the goal (lower is better)"}


def plot(results: pd.DataFrame, path: Path) -> None:
    """
    :param results: the rows of ``figure6.csv``
    :param path: the PNG file
    """
    fig, axes = plt.subplots(1, len(METRICS), figsize=(5 * len(METRICS), 3.6))
    expert = results[results["method"] == "expert"]
    for ax, (metric, label) in zip(axes, METRICS.items(), strict=True):
        for method, name in LABELS.items():
            runs = results[results["method"] == method]
            if runs.empty:
                continue
            stats = runs.groupby("timesteps")[metric].agg(["mean", "std"]).fillna(0.0)
            (line,) = ax.plot(stats.index, stats["mean"], marker=".", label=f"{name} ({seed_count(runs)})")
            ax.fill_between(
                stats.index, stats["mean"] - stats["std"], stats["mean"] + stats["std"], color=line.get_color(), alpha=0.2
            )
        if not expert.empty:
            ax.axhline(expert[metric].mean(), color="black", linestyle="--", linewidth=1, label="scripted expert")
        ax.set_xlabel("env steps (after the initialisation)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("GoalPusher-v0: initialising from demonstrations (paper Figure 6)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def summary_rows(results: pd.DataFrame) -> list[dict[str, str]]:
    """:return: per method, the success rate at step 0, the lowest later evaluation and the last one (mean +- std)"""
    rows = []
    for method, name in LABELS.items():
        runs = results[results["method"] == method]
        if runs.empty:
            continue
        by_step = runs.groupby("timesteps")["success_rate"]
        means, stds = by_step.mean(), by_step.std(ddof=0).fillna(0.0)
        later = means.drop(index=0, errors="ignore")
        low = later.idxmin() if not later.empty else 0
        rows.append(
            {
                "method": name,
                "seeds": str(runs["seed"].nunique()),
                "start (step 0)": f"{means.get(0, float('nan')):.2f} ± {stds.get(0, float('nan')):.2f}",
                "lowest later": f"{means[low]:.2f} ± {stds[low]:.2f} (step {low})",
                "last": f"{means.iloc[-1]:.2f} ± {stds.iloc[-1]:.2f} (step {means.index[-1]})",
            }
        )
    return rows


def steps_rows(results: pd.DataFrame, steps: list[int]) -> list[dict[str, str]]:
    """:return: per method, the success rate at ``steps`` and its mean over the evaluations after step 0"""
    rows = []
    for method, name in LABELS.items():
        runs = results[results["method"] == method]
        if runs.empty:
            continue
        row = {"method": name, "seeds": str(runs["seed"].nunique())}
        for step in steps:
            at_step = runs.loc[runs["timesteps"] == step, "success_rate"]
            row[f"{step:,}"] = f"{at_step.mean():.2f} ± {at_step.std(ddof=0):.2f}" if len(at_step) else "-"
        per_seed = runs[runs["timesteps"] > 0].groupby("seed")["success_rate"].mean()
        row["mean after step 0"] = f"{per_seed.mean():.2f} ± {per_seed.std(ddof=0):.2f}"
        rows.append(row)
    return rows


def step_label(step: int) -> str:
    """:return: ``"10k"`` for 10,000 steps, the number itself where it is not a multiple of 1,000"""
    return f"{step // 1000}k" if step % 1000 == 0 and step else str(step)


def per_seed_rows(results: pd.DataFrame) -> list[dict[str, str]]:
    """:return: per method and seed, the success rate at every evaluation (columns: ``step_label``)"""
    rows = []
    for method, name in LABELS.items():
        for seed, run in results[results["method"] == method].groupby("seed"):
            success = run.set_index("timesteps")["success_rate"].sort_index()
            rows.append(
                {"method": name, "seed": str(seed), **{step_label(step): f"{value:.2f}" for step, value in success.items()}}
            )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / "figure6.csv")
    parser.add_argument("--output", type=Path, default=REPO / "docs" / "figures" / "figure6.png")
    parser.add_argument("--budget", type=positive_int, help="the runs' env steps (default: the largest in the CSV)")
    parser.add_argument("--per-seed", action="store_true", help="also print every run's success at every evaluation")
    parser.add_argument(
        "--steps", type=positive_int, nargs="+", default=[10_000, 30_000, 50_000, 100_000], help="table columns"
    )
    args = parser.parse_args()
    results = pd.read_csv(args.csv)
    budget = args.budget or results["budget"].max()
    results = results[results["budget"] == budget]
    if results.empty:
        parser.error(f"{args.csv} has no runs with budget {budget}")
    plot(results, args.output)
    print_table(summary_rows(results), ["method", "seeds", "start (step 0)", "lowest later", "last"])
    rows = steps_rows(results, args.steps)
    print_table(rows, list(rows[0]))
    if args.per_seed:
        rows = per_seed_rows(results)
        print_table(rows, list(dict.fromkeys(key for row in rows for key in row)))
    print(f"Wrote {args.output}")


if __name__ == "__main__":
    main()
