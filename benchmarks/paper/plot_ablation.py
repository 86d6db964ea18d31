"""
Plot ``benchmarks/paper/ablation.py``'s runs as the paper's Figure 7: one panel per env, success rate against env steps, one
line per variant (mean over seeds, standard deviation shaded). For each env the runs of its largest budget are
plotted (``--timesteps ENV=N`` picks another). The baseline's runs include ``figure3.py``'s GCSL runs of its settings
(``ablation.figure3_baseline``). Prints the last evaluation of each line (mean +- std over seeds)::

    python -m benchmarks plot_ablation [--csv benchmarks/results/variants.csv] [--output docs/figures/figure7.png] \\
        [--envs GoalFourRooms-v0 GoalPusher-v0 GoalLunarLander-v0] [--variants figure7] \\
        [--figure3-summary benchmarks/results/summary.csv]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.ticker import MaxNLocator

from benchmarks.common import REPO, RESULTS_DIR, mean_std, parse_budgets, print_table, save_figure
from benchmarks.paper.ablation import FIGURE7_VARIANTS, figure3_baseline


def select(results: pd.DataFrame, env_id: str, variants: list[str], timesteps: int | None) -> pd.DataFrame:
    """
    :param results: the rows of ``variants.csv``
    :param env_id: env id
    :param variants: the variants to keep
    :param timesteps: the runs' budget (None: the env's largest budget among those variants)
    :return: the env's rows of those variants at that budget
    """
    rows = results[(results["env"] == env_id) & results["variant"].isin(variants)]
    if rows.empty:
        return rows
    return rows[rows["timesteps"] == (timesteps or rows["timesteps"].max())]


def plot(results: pd.DataFrame, envs: list[str], variants: list[str], budgets: dict[str, int], path: Path) -> list[dict]:
    """
    :param results: the rows of ``variants.csv``
    :param envs: one panel each
    :param variants: one line each
    :param budgets: env id -> budget of the runs to plot (default: the largest)
    :param path: the PNG file
    :return: the last evaluation of each line, as table rows
    """
    fig, axes = plt.subplots(1, len(envs), figsize=(max(5 * len(envs), 7), 3.8), squeeze=False)
    # One colour per variant, the same in every panel; the legend lists every variant drawn in any panel
    colors = {variant: f"C{index % 10}" for index, variant in enumerate(variants)}
    legend = {}
    table = []
    for ax, env_id in zip(axes[0], envs, strict=True):
        rows = select(results, env_id, variants, budgets.get(env_id))
        for variant in variants:
            runs = rows[rows["variant"] == variant]
            if runs.empty:
                continue
            curve = runs.groupby("eval_timesteps")["success_rate"].agg(["mean", "std"]).fillna(0.0)
            (legend[variant],) = ax.plot(curve.index, curve["mean"], color=colors[variant], label=variant)
            ax.fill_between(
                curve.index, curve["mean"] - curve["std"], curve["mean"] + curve["std"], color=colors[variant], alpha=0.2
            )
            last = runs[runs["eval_timesteps"] == runs["eval_timesteps"].max()]["success_rate"]
            table.append(
                {
                    "env": env_id,
                    "budget": int(runs["timesteps"].iloc[0]),
                    "variant": variant,
                    "success (last)": mean_std(last),
                    "seeds": len(last),
                }
            )
        ax.set_title(env_id)
        ax.set_xlabel("env steps")
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.set_ylabel("success rate")
        ax.set_ylim(0, 1)
    drawn = [variant for variant in variants if variant in legend]
    # Below the panels, as many columns as panels (at most 3); the figure grows by a legend row's height per row
    columns = min(3, len(envs))
    legend_height = 0.2 * (-(-len(drawn) // columns) + 1)
    fig.set_figheight(3.4 + legend_height)
    fig.legend([legend[variant] for variant in drawn], drawn, loc="lower center", ncol=columns, fontsize="small")
    fig.tight_layout(rect=(0, legend_height / (3.4 + legend_height), 1, 1))
    save_figure(fig, path)
    return table


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / "variants.csv")
    parser.add_argument("--output", type=Path, default=REPO / "docs" / "figures" / "figure7.png")
    parser.add_argument("--envs", nargs="+", default=["GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0"])
    parser.add_argument("--variants", nargs="+", default=["figure7"], help="variant names, or figure7 for its six")
    parser.add_argument("--timesteps", nargs="*", default=[], metavar="ENV=N", help="budget of an env's runs")
    parser.add_argument("--figure3-summary", type=Path, default=RESULTS_DIR / "summary.csv", help="figure3.py's results")
    args = parser.parse_args()
    variants = [name for variant in args.variants for name in (FIGURE7_VARIANTS if variant == "figure7" else [variant])]
    budgets = parse_budgets(args.timesteps)
    results = pd.concat([pd.read_csv(args.csv), figure3_baseline(args.figure3_summary)], ignore_index=True)
    table = plot(results, args.envs, variants, budgets, args.output)
    if table:
        print_table(table, list(table[0]))
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
