"""
Plot the OGBench benchmark (``benchmarks/offline/ogbench_offline.py``): one panel per dataset, OGBench's overall success
rate (%) against gradient steps, a line per variant (mean over seeds, standard deviation shaded), and OGBench's
published GCBC number (after 1M gradient steps) as a dashed line. Writes the figure's tables into ``docs/ogbench.md``,
between ``<!-- ogbench-results:begin -->`` and ``<!-- ogbench-results:end -->`` (and prints them): a summary, a row
per dataset and a column per variant with the overall success at the variant's last step, mean +- std (seeds), and
the same rows with a column per method of OGBench's paper and its published number (``ogbench_offline.PUBLISHED``)::

    python -m benchmarks plot_ogbench [--csv benchmarks/results/ogbench.csv] [--figure docs/figures/ogbench.png] \\
        [--doc docs/ogbench.md] [--batch-size 256] [--snippet-csv benchmarks/results/ogbench_snippet.csv]

It also writes, between ``<!-- ogbench-snippet:begin -->`` and ``<!-- ogbench-snippet:end -->``, what the page's
snippet reaches (its data and budget, ``--snippet-csv``) next to the offline defaults at the full budget.

The CSV may hold runs of several batch sizes and dataset sizes: the plot shows one batch size (``--batch-size``,
default the largest in the CSV) and, per dataset, the runs on its largest number of episodes.
"""

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import (
    RESULTS_DIR,
    generator_parser,
    markdown_table,
    plot_over_seeds,
    save_figure,
    seeds_cell,
    write_between_markers,
)
from benchmarks.offline.ogbench_offline import (
    DATASETS,
    HGCSL_VARIANTS,
    PUBLISHED_GCBC,
    PUBLISHED_METHODS,
    PUBLISHED_SOURCE,
    VARIANTS,
    published_cell,
)
from sb3_gcsl.common.validation import positive_int

# The table's column of each published method
PUBLISHED_LABELS = {method: f"OGBench {method} (%)" for method in PUBLISHED_METHODS}
BEGIN, END = "<!-- ogbench-results:begin -->", "<!-- ogbench-results:end -->"
SNIPPET_BEGIN, SNIPPET_END = "<!-- ogbench-snippet:begin -->", "<!-- ogbench-snippet:end -->"
# The variant whose arguments are GCSL.from_demonstrations's defaults (tests/test_offline_defaults.py checks it)
OFFLINE_DEFAULTS_VARIANT = "time-varying-9bins-future-ema"
SNIPPET_DATASET = "pointmaze-medium-navigate-v0"
SNIPPET_LABELS = {OFFLINE_DEFAULTS_VARIANT: "offline defaults", "time-varying": "3 bins, no weights"}


def select(results: pd.DataFrame, batch_size: int | None = None, variants: Sequence[str] | None = None) -> pd.DataFrame:
    """
    :param results: the rows of ``ogbench.csv``
    :param batch_size: the runs' batch size (None: the largest in ``results``)
    :param variants: the variants to keep; None: all but those of docs/recipe.md's fall study
        (``plot_recipe.FALL_CONFIGURATIONS``) other than the offline defaults, and HGCSL's (docs/hierarchical.md)
    :return: the rows of those variants, of that batch size and, per dataset, of its largest ``dataset_episodes``,
        ordered as ``ogbench_offline``'s datasets and variants (others after them)
    """
    from benchmarks.offline.plot_recipe import FALL_CONFIGURATIONS

    if variants is None:  # the study of the fall after 25,000 steps and HGCSL have their own tables and figures
        elsewhere = (set(FALL_CONFIGURATIONS) - {OFFLINE_DEFAULTS_VARIANT}) | set(HGCSL_VARIANTS)
        results = results[~results["variant"].isin(elsewhere)]
    else:
        results = results[results["variant"].isin(variants)]
    results = results[results["batch_size"] == (results["batch_size"].max() if batch_size is None else batch_size)]
    largest = results.groupby("dataset")["dataset_episodes"].transform("max")
    results = results[results["dataset_episodes"] == largest]
    dataset_order = results["dataset"].map({name: index for index, name in enumerate(DATASETS)}).fillna(len(DATASETS))
    variant_order = results["variant"].map({name: index for index, name in enumerate(VARIANTS)}).fillna(len(VARIANTS))
    results = results.assign(dataset_order=dataset_order, variant_order=variant_order)
    columns = ["dataset_order", "dataset", "variant_order", "variant", "seed", "gradient_steps"]
    return results.sort_values(columns).drop(columns=["dataset_order", "variant_order"])


def plot(results: pd.DataFrame, path: Path) -> None:
    """
    :param results: the selected rows (:func:`select`)
    :param path: the PNG file
    """
    datasets = list(dict.fromkeys(results["dataset"]))
    fig, axes = plt.subplots(1, len(datasets), figsize=(4.8 * len(datasets), 4.0), squeeze=False)
    colors = {variant: f"C{index}" for index, variant in enumerate(dict.fromkeys([*VARIANTS, *results["variant"]]))}
    for ax, dataset in zip(axes[0], datasets, strict=True):
        rows = results[results["dataset"] == dataset]
        for variant in dict.fromkeys(rows["variant"]):
            runs = rows[rows["variant"] == variant]
            plot_over_seeds(ax, runs, 100 * runs["overall"], "gradient_steps", colors[variant], variant)
        if dataset in PUBLISHED_GCBC:
            ax.axhline(PUBLISHED_GCBC[dataset][0], color="black", linestyle="--", linewidth=1, label="OGBench GCBC (1M steps)")
        regenerated = " (regenerated)" if rows["regenerated"].astype(str).eq("True").any() else ""
        ax.set_title(f"{dataset}\n{rows['dataset_episodes'].iloc[0]} episodes{regenerated}", fontsize=9)
        ax.set_xlabel("gradient steps")
        ax.xaxis.set_major_formatter(lambda steps, _: f"{steps / 1000:g}k")
        ax.set_ylabel("overall success (%)")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7)
    batch_size = results["batch_size"].iloc[0]
    fig.suptitle(f"Offline GCSL on OGBench\n(OGBench's protocol, batch {batch_size})", fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def table_rows(results: pd.DataFrame) -> list[dict[str, str]]:
    """
    :param results: the selected rows (:func:`select`)
    :return: per dataset, each variant's overall success (%) at its last step, mean +- std over seeds (number of
        seeds; the step where it is not the dataset's last one), and OGBench's published number of each method
    """
    rows = []
    for dataset in dict.fromkeys(results["dataset"]):
        runs = results[results["dataset"] == dataset]
        last_step = runs["gradient_steps"].max()
        row = {"dataset": dataset, "steps": f"{last_step:,}"}
        for variant in dict.fromkeys(results["variant"]):
            variant_runs = runs[runs["variant"] == variant]
            if variant_runs.empty:
                row[variant] = "-"
                continue
            step = variant_runs["gradient_steps"].max()
            values = 100 * variant_runs.loc[variant_runs["gradient_steps"] == step, "overall"]
            row[variant] = f"{seeds_cell(values, 1)} ({len(values)})" + ("" if step == last_step else f" at {step:,}")
        for method, label in PUBLISHED_LABELS.items():
            row[label] = published_cell(dataset, method)
        rows.append(row)
    return rows


def listed(items: Sequence[str]) -> str:
    """:return: the items as prose: ``a``, ``a and b``, ``a, b and c``"""
    return items[0] if len(items) == 1 else f"{', '.join(items[:-1])} and {items[-1]}"


def curve_table(runs: pd.DataFrame) -> str:
    """
    :param runs: the selected rows (:func:`select`) of one dataset
    :return: a Markdown table, a row per variant that reached the dataset's last step (the summary has the others):
        its seeds, the overall success (%) at each step every such variant was evaluated at (mean +- std over the
        seeds evaluated there; the CSV has each task's), with a caption naming the dataset, whether it was
        regenerated, and the evaluation episodes per task per step
    """
    last_steps = runs.groupby("variant")["gradient_steps"].transform("max")
    runs = runs[last_steps == runs["gradient_steps"].max()]
    # The steps every variant was evaluated at (some evaluate more often: their last-step cells tell the rest)
    steps = sorted(set.intersection(*(set(group["gradient_steps"]) for _, group in runs.groupby("variant"))))
    episodes = runs.groupby("gradient_steps")["eval_episodes"].agg(lambda counts: " or ".join(map(str, sorted(set(counts)))))
    rows = []
    for variant in dict.fromkeys(runs["variant"]):
        variant_runs = runs[runs["variant"] == variant]
        row = {"variant": f"`{variant}`", "seeds": str(variant_runs["seed"].nunique())}
        for step in steps:
            values = 100 * variant_runs.loc[variant_runs["gradient_steps"] == step, "overall"]
            row[f"{step:,} steps"] = seeds_cell(values, 1)
        rows.append(row)
    regenerated = runs["regenerated"].astype(str).eq("True").any()
    source = "regenerated (OGBench's procedure, not its file)" if regenerated else "OGBench's file"
    caption = (
        f"`{runs['dataset'].iloc[0]}`, {runs['dataset_episodes'].iloc[0]:,} episodes, {source}; overall success (%) by "
        f"OGBench's protocol at batch {runs['batch_size'].iloc[0]}, "
        + ", ".join(
            f"{count} episodes per task at {listed([f'{step:,}' for step in steps if episodes[step] == count])} steps"
            for count in dict.fromkeys(episodes[step] for step in steps)
        )
        + f" (machine: {', '.join(sorted({str(machine) for machine in runs['machine'].dropna()}))}):"
    )
    return f"{caption}\n\n{markdown_table(rows, list(rows[0]))}"


def tables(results: pd.DataFrame) -> str:
    """
    :return: the Markdown of the summary table (:func:`table_rows`) and of OGBench's published numbers (the figure
        has every evaluation step; :func:`curve_table` makes a dataset's table of them)
    """
    summary_rows = table_rows(results)
    ours = [column for column in summary_rows[0] if column not in PUBLISHED_LABELS.values()]
    published = ["dataset", *PUBLISHED_LABELS.values()]
    last = results[results["gradient_steps"] == results.groupby("dataset")["gradient_steps"].transform("max")]
    episodes = " or ".join(str(count) for count in sorted(set(last["eval_episodes"])))
    machines = ", ".join(sorted({str(machine) for machine in results["machine"].dropna()}))
    return (
        f"Overall success (%) at each variant's last step, mean ± std (seeds), batch {results['batch_size'].iloc[0]}, "
        f"{episodes} episodes per task (machine: {machines}; the figure has every evaluation step):\n\n"
        f"{markdown_table(summary_rows, ours)}\n\n"
        "OGBench's published numbers (1M gradient steps at batch 1024), for comparison:\n\n"
        f"{markdown_table(summary_rows, published)}"
    )


def snippet_table(snippet: pd.DataFrame, results: pd.DataFrame) -> str:
    """
    :param snippet: the rows of ``ogbench_snippet.csv``: the docs snippet's data and budget (a few hundred episodes,
        a few thousand steps), per variant
    :param results: the selected rows of ``ogbench.csv`` (:func:`select`)
    :return: a Markdown table: the overall success (%) at the last step of each snippet variant, then of the offline
        defaults on the whole dataset at the full budget, mean +- std (seeds)
    """
    rows = []
    full = results[(results["dataset"] == SNIPPET_DATASET) & (results["variant"] == OFFLINE_DEFAULTS_VARIANT)]
    for runs in [snippet[snippet["variant"] == variant] for variant in dict.fromkeys(snippet["variant"])] + [full]:
        if runs.empty:
            continue
        last = runs[runs["gradient_steps"] == runs["gradient_steps"].max()]
        variant = last["variant"].iloc[0]
        rows.append(
            {
                "configuration": SNIPPET_LABELS.get(variant, f"`{variant}`"),
                "episodes": f"{last['dataset_episodes'].iloc[0]:,}",
                "gradient steps": f"{last['gradient_steps'].iloc[0]:,}",
                "episodes per task": str(last["eval_episodes"].iloc[0]),
                "overall success (%)": f"{seeds_cell(100 * last['overall'], 1)} ({len(last)})",
            }
        )
    return (
        f"`{SNIPPET_DATASET}` (regenerated), OGBench's protocol, mean ± std (seeds), machine: "
        f"{', '.join(sorted({str(machine) for machine in snippet['machine'].dropna()}))}:\n\n"
        f"{markdown_table(rows, list(rows[0]))}"
    )


def main(argv: Sequence[str] | None = None) -> None:
    """
    Plot ``ogbench.csv``, write its tables into the docs page and print them.

    :param argv: the arguments (None: the command line's)
    """
    parser = generator_parser(__doc__, "ogbench.csv", "ogbench.png", "ogbench.md")
    parser.add_argument("--batch-size", type=positive_int, help="the runs' batch size (default: the largest in the CSV)")
    parser.add_argument(
        "--snippet-csv", type=Path, default=RESULTS_DIR / "ogbench_snippet.csv", help="the docs snippet's budget"
    )
    args = parser.parse_args(argv)
    results = select(pd.read_csv(args.csv), args.batch_size)
    if results.empty:
        parser.error(f"{args.csv} has no runs with batch size {args.batch_size}")
    plot(results, args.figure)
    text = tables(results)
    write_between_markers(text, args.doc, BEGIN, END)
    snippet = snippet_table(pd.read_csv(args.snippet_csv), results)
    write_between_markers(snippet, args.doc, SNIPPET_BEGIN, SNIPPET_END)
    print(snippet, text, sep="\n\n")
    print(f"OGBench's published numbers: {PUBLISHED_SOURCE}")
    print(f"Wrote {args.figure} and the tables of {args.doc}")


if __name__ == "__main__":
    main()
