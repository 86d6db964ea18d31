"""
Plot ``benchmarks/paper/figure4.py``'s runs as the paper's Figure 4: one panel per image task, success rate against env
steps, one line per method (mean over seeds, standard deviation shaded). The Lunar Lander panel shows both methods on
``GoalLunarLanderContinuousImage-v0`` and, where the CSV has them, GCSL's runs on the discrete
``GoalLunarLanderImage-v0``. For each env and method the runs of its largest budget are plotted (``--timesteps ENV=N``
picks another). Prints the last evaluation of each line (mean +- std over seeds)::

    python -m benchmarks plot_figure4 [--csv benchmarks/results/figure4.csv] [--output docs/figures/figure4.png]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import REPO, RESULTS_DIR, mean_std, parse_budgets, print_table, save_figure

# Panel title -> its envs; method -> line label
PANELS = {
    "2D navigation (images)": ("GoalFourRoomsImage-v0",),
    "Robotic pushing (images)": ("GoalPusherImage-v0",),
    "Lunar Lander (images)": ("GoalLunarLanderContinuousImage-v0", "GoalLunarLanderImage-v0"),
}
LABELS = {"gcsl": "GCSL", "td3": "TD3-HER"}
DISCRETE_SUFFIX = " (discrete actions)"


def plot(results: pd.DataFrame, budgets: dict[str, int], path: Path) -> list[dict]:
    """
    :param results: the rows of ``figure4.csv``
    :param budgets: env id -> budget of the runs to plot (default: the largest of each env and method)
    :param path: the PNG file
    :return: the last evaluation of each line, as table rows
    """
    fig, axes = plt.subplots(1, len(PANELS), figsize=(5 * len(PANELS), 3.8), squeeze=False)
    table = []
    for ax, (title, envs) in zip(axes[0], PANELS.items(), strict=True):
        for env_id in envs:
            for method, label in LABELS.items():
                runs = results[(results["env"] == env_id) & (results["method"] == method)]
                if runs.empty:
                    continue
                runs = runs[runs["timesteps"] == budgets.get(env_id, runs["timesteps"].max())]
                curve = runs.groupby("eval_timesteps")["success_rate"].agg(["mean", "std"]).fillna(0.0)
                line_label = label + (DISCRETE_SUFFIX if env_id != envs[0] else "")
                ax.plot(curve.index, curve["mean"], label=line_label, linestyle="--" if env_id != envs[0] else "-")
                ax.fill_between(curve.index, curve["mean"] - curve["std"], curve["mean"] + curve["std"], alpha=0.2)
                last = runs[runs["eval_timesteps"] == runs["eval_timesteps"].max()]["success_rate"]
                table.append(
                    {
                        "env": env_id,
                        "method": line_label,
                        "budget": int(runs["timesteps"].iloc[0]),
                        "success (last)": mean_std(last),
                        "seeds": len(last),
                    }
                )
        ax.set_title(title)
        ax.set_xlabel("env steps")
        ax.set_ylabel("success rate")
        ax.set_xlim(left=0)
        ax.set_ylim(-0.02, 1.02)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize="small")
    fig.tight_layout()
    save_figure(fig, path)
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / "figure4.csv")
    parser.add_argument("--output", type=Path, default=REPO / "docs" / "figures" / "figure4.png")
    parser.add_argument("--timesteps", nargs="*", default=[], metavar="ENV=N", help="budget of an env's runs")
    args = parser.parse_args()
    budgets = parse_budgets(args.timesteps)
    table = plot(pd.read_csv(args.csv), budgets, args.output)
    if table:
        print_table(table, list(table[0]))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
