"""
Plot the Figure 3 benchmark (``benchmarks/paper/figure3.py``) and write its table into ``docs/RESULTS.md``.

Reads ``benchmarks/results/summary.csv`` (for each algorithm and env, the runs of its largest budget among
``--budgets``, all budgets by default) and draws, like
the paper's Figure 3, the mean over seeds (line) and the standard deviation (shaded) against env steps, one panel per
env and one line per algorithm:
``docs/figures/figure3_success.png`` (success rate) and ``docs/figures/figure3_distance.png`` (final distance to
the goal). In ``docs/RESULTS.md`` it replaces the text between the ``<!-- figure3:begin -->`` and
``<!-- figure3:end -->`` markers (or appends it, markers included) with the table of the last evaluation of each
run (mean +- std over seeds), the wall-clock time, the machine (``/proc/cpuinfo``, ``nproc``), the budget and the
commands (the budget and the evaluation interval are read from ``summary.csv``: the steps of the last and of the first
evaluation); the rest of the file is left as written. ``--tag NAME`` writes another section of the same kind,
between ``<!-- figure3-NAME:begin -->`` and ``<!-- figure3-NAME:end -->``, with the figures
``figure3_NAME_success.png`` and ``figure3_NAME_distance.png``. The 15,000-step benchmark and the paper's budgets::

    python -m benchmarks plot_figure3 --budgets 15000
    python -m benchmarks plot_figure3 --budgets 200000 1000000 --tag paper
"""

import argparse
import os
import shlex
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import REPO, RESULTS_DIR, load_hyperparams, save_figure, seed_count, warmup_overrides
from benchmarks.paper.figure3 import ALGOS, DEFAULT_EVAL_FREQ, ENVS, METHODS, SUMMARY_COLUMNS, Run, run_folder, zoo_command
from sb3_gcsl.common.validation import positive_int

LABELS = {name: method.label for name, method in METHODS.items()}
# One colour per algorithm, the same in every panel (matplotlib's default cycle, in ALGOS' order)
COLORS = {algo: f"C{index}" for index, algo in enumerate(ALGOS)}
# summary column -> (axis label, PNG name suffix)
METRICS = {
    "success_rate": ("success rate", "success"),
    "final_distance": ("final distance to the goal (lower is better)", "distance"),
}
# The machine of rows written before summary.csv had the column
UNRECORDED = "not recorded (runs from before summary.csv's machine column)"


def markers(tag: str | None) -> tuple[str, str]:
    """:return: the begin and end markers of the section ``tag`` (``None``: the first section) in docs/RESULTS.md"""
    name = "figure3" if tag is None else f"figure3-{tag}"
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def figure_name(tag: str | None, suffix: str) -> str:
    """:return: the PNG file name of one metric's figure (``suffix``) of the section ``tag``"""
    return f"figure3_{suffix}.png" if tag is None else f"figure3_{tag}_{suffix}.png"


def plot_metric(summary: pd.DataFrame, metric: str, path: Path) -> None:
    """
    One panel per env, mean +- std over seeds of ``metric`` against env steps, one line per algorithm.

    :param summary: the rows of ``summary.csv``
    :param metric: ``success_rate`` or ``final_distance``
    :param path: the PNG file
    """
    envs = [env for env in ENVS if env in set(summary["env"])]
    fig, axes = plt.subplots(1, len(envs), figsize=(4 * len(envs), 3.4), squeeze=False)
    for ax, env in zip(axes[0], envs, strict=True):
        for algo in ALGOS:
            runs = summary[(summary["env"] == env) & (summary["algo"] == algo)]
            if runs.empty:
                continue
            stats = runs.groupby("timesteps")[metric].agg(["mean", "std"]).fillna(0.0)
            ax.plot(stats.index, stats["mean"], color=COLORS[algo], label=f"{LABELS[algo]} ({seed_count(runs)})", marker=".")
            ax.fill_between(
                stats.index, stats["mean"] - stats["std"], stats["mean"] + stats["std"], color=COLORS[algo], alpha=0.2
            )
        ax.set_title(env)
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0][0].set_ylabel(METRICS[metric][0])
    fig.tight_layout()
    save_figure(fig, path)


def mean_std(values: pd.Series, digits: int) -> str:
    """
    :param values: one value per seed
    :param digits: decimals
    :return: ``mean ± std`` (population std over seeds, as the plots' shading)
    """
    return f"{values.mean():.{digits}f} ± {values.std(ddof=0):.{digits}f}"


def benchmark_commands(summary: pd.DataFrame, eval_freq: int) -> tuple[list[str], list[str]]:
    """
    :param summary: the rows of ``summary.csv`` of one budget per (algo, env)
    :param eval_freq: the evaluation interval
    :return: the ``benchmarks/paper/figure3.py`` command of each group of runs trained at one budget (without
        ``--timesteps`` where that is every run's file budget) and number of seeds, and the zoo command of each
        run, seed ``S``
    """
    runs = summary.groupby(["algo", "env"]).agg(budget=("budget", "first"), seeds=("seed", "nunique"), first=("seed", "min"))
    groups: dict[tuple[int, bool, int, int], list[tuple[str, str]]] = {}
    for (algo, env), run in runs.iterrows():
        budget = int(run["budget"])
        file_budget = int(load_hyperparams(algo)[env]["n_timesteps"]) == budget
        key = (budget, file_budget, -int(run["seeds"]), int(run["first"]))  # sorted: most seeds first
        groups.setdefault(key, []).append((algo, env))
    commands, zoo_commands = [], []
    for (budget, file_budget, minus_seeds, first_seed), pairs in sorted(groups.items()):
        algos = [algo for algo in ALGOS if any(pair[0] == algo for pair in pairs)]
        envs = [env for env in ENVS if any(pair[1] == env for pair in pairs)]
        command = ["python", "-m", "benchmarks", "figure3", "--seeds", str(-minus_seeds)]
        if first_seed != 0:
            command += ["--first-seed", str(first_seed)]
        if not file_budget:
            command += ["--timesteps", str(budget)]
        if eval_freq != DEFAULT_EVAL_FREQ or not file_budget:
            command += ["--eval-freq", str(eval_freq)]
        if algos != list(ALGOS):
            command += ["--algos", *algos]
        if envs != list(ENVS):
            command += ["--envs", *envs]
        commands.append(shlex.join(command))
        for algo in algos:
            hyperparams = load_hyperparams(algo)
            for env in envs:
                if (algo, env) in pairs:
                    overrides = () if file_budget else warmup_overrides(hyperparams[env], budget)
                    run = Run(algo, env, 0, budget, overrides)
                    folder = run_folder(run, Path("logs/figure3"))
                    zoo = shlex.join(zoo_command(run, eval_freq, folder))
                    zoo_commands.append(zoo.replace("--seed 0", "--seed S").replace("seed0", "seedS"))
    return commands, zoo_commands


def results_section(summary: pd.DataFrame, figure_dir: Path, tag: str | None = None, doc_dir: Path = REPO / "docs") -> str:
    """
    :param summary: the rows of ``summary.csv`` of one budget per (algo, env)
    :param figure_dir: where the PNGs are
    :param tag: the section's name (``None``: the first section)
    :param doc_dir: the folder of the page the section goes into (the figures' links are relative to it)
    :return: the generated Markdown (tables, budgets, machine, commands)
    """
    begin, end = markers(tag)
    last = summary.sort_values("timesteps").groupby(["algo", "env", "seed"], as_index=False).last()
    lines = [
        begin,
        "<!-- generated by benchmarks/paper/plot_figure3.py from benchmarks/results/summary.csv: edit outside the markers -->",
        "",
        "Last evaluation of each run (50 greedy episodes; success and distance to the goal at the last step), mean ± std",
        "over seeds; wall-clock is the training time of one run (zoo start-up included, evaluation excluded).",
        "",
        "| env | algo | seeds | env steps | success rate | final distance | wall-clock (s) |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for env in ENVS:
        for algo in ALGOS:
            runs = last[(last["env"] == env) & (last["algo"] == algo)]
            if runs.empty:
                continue
            steps = "/".join(str(steps) for steps in sorted(runs["timesteps"].unique()))
            lines.append(
                f"| {env} | {LABELS[algo]} | {len(runs)} | {steps} | {mean_std(runs['success_rate'], 2)} "
                f"| {mean_std(runs['final_distance'], 3)} | {mean_std(runs['wall_seconds'], 0)} |"
            )
    seeds = sorted(summary["seed"].unique())
    eval_freq = int(summary["timesteps"].min())
    budgets = sorted(int(budget) for budget in summary["budget"].unique())
    budget_text = " or ".join(f"{budget:,}" for budget in budgets)
    commands, zoo_commands = benchmark_commands(summary, eval_freq)
    lines += [
        "",
        f"![success rate]({os.path.relpath(figure_dir / figure_name(tag, 'success'), doc_dir)})",
        f"![final distance]({os.path.relpath(figure_dir / figure_name(tag, 'distance'), doc_dir)})",
        "",
        f"Machine: {machines_text(summary)}. Budget: {budget_text} env steps per run (the env steps column), evaluated "
        f"every {eval_freq:,} steps; seeds {', '.join(str(seed) for seed in seeds)} (the seeds column says how many).",
        "",
        f"The benchmark (then `{shlex.join(plot_command(summary, tag))}` for the figures and this section):",
        "",
        "```bash",
        *commands,
        "```",
        "",
        f"runs, for each seed S, a zoo command per row of the table ({len(zoo_commands)}), the first of them below; the",
        "others change `--algo`, `--env`, `-conf` and `-params` (the warm-up settings scaled to the budget), as",
        "`benchmarks/paper/figure3.py`'s `zoo_command` writes them:",
        "",
        "```text",
        zoo_commands[0],
    ]
    lines += ["```", end]
    return "\n".join(lines)


def machines_text(summary: pd.DataFrame) -> str:
    """:return: the machines that trained the runs (``summary.csv``'s ``machine`` column), with their runs' count"""
    machines = summary.drop_duplicates(["algo", "env", "seed"])["machine"].astype(object).fillna(UNRECORDED).value_counts()
    return "; ".join(f"{machine} ({count} run{'' if count == 1 else 's'})" for machine, count in machines.items())


def plot_command(summary: pd.DataFrame, tag: str | None) -> list[str]:
    """:return: the command line of this script that writes the section of ``summary``'s budgets"""
    command = ["python", "-m", "benchmarks", "plot_figure3", "--budgets"]
    command += [str(int(budget)) for budget in sorted(summary["budget"].unique())]
    return command if tag is None else [*command, "--tag", tag]


def longest_runs(summary: pd.DataFrame) -> pd.DataFrame:
    """
    :param summary: the rows of ``summary.csv``, which may hold runs of several budgets (its ``budget`` column)
    :return: for each (algo, env), the rows of its largest budget only
    """
    largest = summary.groupby(["algo", "env"])["budget"].transform("max")
    return summary[summary["budget"] == largest]


def select(summary: pd.DataFrame, budgets: Sequence[int] | None) -> pd.DataFrame:
    """
    :param summary: the rows of ``summary.csv``
    :param budgets: only the runs of these budgets (None: all)
    :return: Figure 3's rows (its envs and algos), each run's longest (:func:`longest_runs`)
    """
    summary = summary.reindex(columns=SUMMARY_COLUMNS)  # files from before the machine column
    summary = summary[summary["env"].isin(ENVS) & summary["algo"].isin(ALGOS)]
    if budgets:
        summary = summary[summary["budget"].isin(budgets)]
    return longest_runs(summary)


def write_results(section: str, path: Path, tag: str | None = None) -> None:
    """
    :param section: the generated Markdown, markers included
    :param path: ``docs/RESULTS.md``, created if missing; only the text between the markers is replaced
    :param tag: the section's name (``None``: the first section)
    """
    begin, end = markers(tag)
    text = path.read_text() if path.is_file() else "# Results\n\n## Figure 3: state-based tasks\n\n"
    if begin in text and end in text:
        text = text[: text.index(begin)] + section + text[text.index(end) + len(end) :]
    else:
        text = text.rstrip("\n") + "\n\n" + section + "\n"
    path.write_text(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--summary", type=Path, default=RESULTS_DIR / "summary.csv")
    parser.add_argument("--figure-dir", type=Path, default=REPO / "docs" / "figures")
    parser.add_argument("--results", type=Path, default=REPO / "docs" / "RESULTS.md")
    parser.add_argument("--budgets", type=positive_int, nargs="+", help="only the runs of these budgets (default: all)")
    parser.add_argument("--tag", help="write the section and figures named TAG (default: the first section)")
    args = parser.parse_args()

    summary = select(pd.read_csv(args.summary), args.budgets)
    if summary.empty:
        parser.error(f"{args.summary} has no Figure 3 runs of the budgets {args.budgets}")
    for metric, (_, suffix) in METRICS.items():
        plot_metric(summary, metric, args.figure_dir / figure_name(args.tag, suffix))
    section = results_section(summary, args.figure_dir, args.tag, args.results.resolve().parent)
    write_results(section, args.results, args.tag)


if __name__ == "__main__":
    main()
