"""
Plot the gymnasium-robotics runs of ``benchmarks/paper/figure3.py`` (``benchmarks/results/robotics.csv``) and write
their tables into ``docs/robotics.md``. One panel per env: the success rate against env steps of each row (GCSL, its
variants, TD3 + HER, SAC + HER), the mean over seeds (line) and the standard deviation (shaded), in
``docs/figures/robotics_success.png``. In ``docs/robotics.md`` the text between ``<!-- robotics-table:begin -->`` and
``<!-- robotics-table:end -->`` is replaced by, per env, one table (the success rate at about each quarter of the
budget and the final distance at the end, mean +- std over seeds; the figure has every evaluation) with each row's
training CPU time to its last evaluation (per seed, where recorded) and the ratio of its mean to TD3 + HER's at the
same env steps (a row with a smaller budget is compared with TD3 + HER's time to that budget). CPU time, not
wall-clock: the runs share 2 cores with each other and with other work, which stretches their wall-clock times by different
amounts. Only the runs of each (row, env)'s largest budget are used::

    python -m benchmarks plot_robotics
"""

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd
from matplotlib.lines import Line2D

from benchmarks.common import (
    generator_parser,
    markdown_table,
    plot_over_seeds,
    save_figure,
    seeds_cell,
    write_between_markers,
)
from benchmarks.paper.figure3 import ALGOS, METHODS, ROBOTICS_ENVS

BEGIN, END = "<!-- robotics-table:begin -->", "<!-- robotics-table:end -->"
REFERENCE = "td3_sb3her"  # the row the training times are compared with


def select(results: pd.DataFrame) -> pd.DataFrame:
    """
    :param results: the rows of ``robotics.csv``
    :return: the rows of each (algo, env)'s largest budget, ordered by env (``ROBOTICS_ENVS``), row (``ALGOS``),
        seed and step
    """
    largest = results.groupby(["algo", "env"])["budget"].transform("max")
    results = results[results["budget"] == largest]
    env_order = results["env"].map({env: index for index, env in enumerate(ROBOTICS_ENVS)}).fillna(len(ROBOTICS_ENVS))
    algo_order = results["algo"].map({algo: index for index, algo in enumerate(ALGOS)}).fillna(len(ALGOS))
    results = results.assign(env_order=env_order, algo_order=algo_order)
    columns = ["env_order", "env", "algo_order", "algo", "seed", "timesteps"]
    return results.sort_values(columns).drop(columns=["env_order", "algo_order"])


def label(algo: str) -> str:
    """:return: the row's name in plots and tables"""
    return METHODS[algo].label if algo in METHODS else algo


def plot(results: pd.DataFrame, path: Path) -> None:
    """
    :param results: the selected rows (:func:`select`)
    :param path: the PNG file
    """
    envs = list(dict.fromkeys(results["env"]))
    fig, axes = plt.subplots(1, len(envs), figsize=(4.5 * len(envs) + 3.0, 4.0), squeeze=False)
    # a colour of its own for each row shown (tab10 repeats after 10)
    shown = list(dict.fromkeys(results["algo"]))
    palette = plt.get_cmap("tab10" if len(shown) <= 10 else "tab20")
    colors = {algo: palette(index) for index, algo in enumerate(shown)}
    for ax, env in zip(axes[0], envs, strict=True):
        rows = results[results["env"] == env]
        for algo in dict.fromkeys(rows["algo"]):
            runs = rows[rows["algo"] == algo]
            plot_over_seeds(ax, runs, runs["success_rate"], "timesteps", colors[algo], label(algo))
        ax.set_title(env, fontsize=9)
        ax.set_xlabel("env steps")
        ax.xaxis.set_major_formatter(lambda steps, _: f"{steps / 1000:g}k")
        ax.set_ylabel("success rate (50 greedy episodes)")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
    # one legend for all panels, right of them: one entry per row (the seeds per env are in the tables)
    handles = [Line2D([], [], color=colors[algo], marker="o", markersize=3) for algo in shown]
    fig.legend(handles, [label(algo) for algo in shown], loc="center right", fontsize=7)
    fig.tight_layout(rect=(0, 0, 1 - 2.9 / fig.get_figwidth(), 1))
    save_figure(fig, path)


def shown_steps(steps: Sequence[int], points: int = 4) -> list[int]:
    """
    :param steps: an env's evaluation steps, ascending
    :param points: how many to show
    :return: the evaluations at about each quarter of the budget (the first evaluation at or after it), the last
        included: the tables stay narrow, the figure has every evaluation
    """
    budget = steps[-1]
    return list(dict.fromkeys(next(step for step in steps if step >= budget * k / points) for k in range(1, points + 1)))


def env_tables(runs: pd.DataFrame) -> str:
    """
    :param runs: the selected rows of one env
    :return: its Markdown table: the success rate at about each quarter of the budget and the final distance at the
        end (mean +- std over seeds, or the value of a single seed), with the training CPU time to the last evaluation
        and its ratio to TD3 + HER's time to the same env steps
    """
    steps = shown_steps(sorted(runs["timesteps"].unique()))
    reference = runs[runs["algo"] == REFERENCE]
    header = [
        "row",
        "seeds",
        *(f"success {step / 1000:g}k" for step in steps),
        "final distance",
        "CPU s per seed",
        f"/ {label(REFERENCE)}'s",
    ]
    rows = []
    for algo in dict.fromkeys(runs["algo"]):
        algo_runs = runs[runs["algo"] == algo]
        budget = algo_runs["budget"].max()
        last = algo_runs[algo_runs["timesteps"] == budget]
        cells = [label(algo), str(algo_runs["seed"].nunique())]
        cells += [seeds_cell(algo_runs.loc[algo_runs["timesteps"] == step, "success_rate"], 2) for step in steps]
        cells.append(seeds_cell(last["final_distance"], 3))
        times = last["cpu_seconds"].dropna()
        cells.append(", ".join(f"{time:,.0f}" for time in times) if len(times) else "-")
        # TD3 + HER's CPU time to this row's budget
        anchor = reference.loc[reference["timesteps"] == budget, "cpu_seconds"].dropna()
        ratio = times.mean() / anchor.mean() if len(times) and len(anchor) else None
        cells.append(f"{ratio:.2f}" if ratio is not None else "-")
        rows.append(dict(zip(header, cells, strict=True)))
    return markdown_table(rows, header)


def tables(results: pd.DataFrame) -> str:
    """:return: the Markdown of every env's tables (:func:`env_tables`), each under the env's name"""
    parts = []
    for env in dict.fromkeys(results["env"]):
        runs = results[results["env"] == env]
        machines = ", ".join(sorted({str(machine) for machine in runs["machine"].dropna()}))
        parts.append(f"**{env}**, budget {runs['budget'].max():,} env steps (machine: {machines}).\n\n{env_tables(runs)}")
    return "\n\n".join(parts)


def main(argv: Sequence[str] | None = None) -> None:
    """
    Plot ``robotics.csv`` and write its tables.

    :param argv: the arguments (None: the command line's)
    """
    parser = generator_parser(__doc__, "robotics.csv", "robotics_success.png", "robotics.md")
    args = parser.parse_args(argv)
    results = select(pd.read_csv(args.csv))
    if results.empty:
        parser.error(f"{args.csv} has no runs")
    plot(results, args.figure)
    text = tables(results)
    write_between_markers(text, args.doc, BEGIN, END)
    print(text)
    print(f"wrote {args.figure} and the tables of {args.doc}")


if __name__ == "__main__":
    main()
