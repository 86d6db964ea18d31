"""
The hierarchical page's tables and figure (``docs/hierarchical.md``): HGCSL (``sb3_gcsl.HGCSL``) against the flat
offline defaults on OGBench's long-horizon point mazes, from ``benchmarks/results/ogbench.csv`` (``suite
hierarchical``'s runs) and ``benchmarks/results/subgoal_diagnostics.csv``. Between
``<!-- hierarchical-results:begin -->`` and ``<!-- hierarchical-results:end -->``: a row per configuration (HGCSL's
:data:`MAIN_VARIANTS`, the offline defaults, OGBench's published GCBC, HIQL and QRL) and a column per dataset, the
overall success (%) at the last step, mean ± std (seeds); between ``<!-- hierarchical-ablation:begin -->`` and
``<!-- hierarchical-ablation:end -->``, every HGCSL variant on large-navigate at each evaluation step
(``plot_ogbench.curve_table``); between ``<!-- hierarchical-subgoals:begin -->`` and
``<!-- hierarchical-subgoals:end -->``, the subgoal diagnostics. The figure is ``plot_ogbench``'s panels for these
variants and datasets::

    python -m benchmarks plot_hierarchical [--csv benchmarks/results/ogbench.csv] \\
        [--subgoal-csv benchmarks/results/subgoal_diagnostics.csv] [--figure docs/figures/hierarchical.png] \\
        [--doc docs/hierarchical.md]
"""

from collections.abc import Sequence
from pathlib import Path

import pandas as pd

from benchmarks.common import RESULTS_DIR, generator_parser, markdown_table, seeds_cell, write_between_markers
from benchmarks.offline.ogbench_offline import HGCSL_VARIANTS, published_cell
from benchmarks.offline.plot_ogbench import OFFLINE_DEFAULTS_VARIANT, curve_table, plot, select

BEGIN, END = "<!-- hierarchical-results:begin -->", "<!-- hierarchical-results:end -->"
ABLATION_BEGIN, ABLATION_END = "<!-- hierarchical-ablation:begin -->", "<!-- hierarchical-ablation:end -->"
SUBGOALS_BEGIN, SUBGOALS_END = "<!-- hierarchical-subgoals:begin -->", "<!-- hierarchical-subgoals:end -->"
DATASETS = ("pointmaze-large-navigate-v0", "pointmaze-giant-navigate-v0", "pointmaze-medium-stitch-v0")
ABLATION_DATASET = DATASETS[0]
# The main table's HGCSL rows: the default (a mixture of Gaussians) and the grid head
MAIN_VARIANTS = ("hgcsl", "hgcsl-grid")
PUBLISHED_ROWS = ("GCBC", "HIQL", "QRL")


def main_table(results: pd.DataFrame) -> str:
    """
    :param results: the selected rows (``plot_ogbench.select`` of HGCSL's variants and the offline defaults)
    :return: a Markdown table: per configuration and dataset, the overall success (%) at the dataset's last step,
        mean ± std (seeds), then OGBench's published numbers
    """
    rows = []
    labels = {variant: f"HGCSL `{variant}`" for variant in MAIN_VARIANTS}
    for variant, label in {**labels, OFFLINE_DEFAULTS_VARIANT: "flat offline defaults"}.items():
        row = {"configuration": label}
        for dataset in DATASETS:
            runs = results[(results["dataset"] == dataset) & (results["variant"] == variant)]
            last = runs[runs["gradient_steps"] == results.loc[results["dataset"] == dataset, "gradient_steps"].max()]
            row[dataset] = "-" if last.empty else f"{seeds_cell(100 * last['overall'], 1)} ({len(last)})"
        rows.append(row)
    for method in PUBLISHED_ROWS:
        rows.append({"configuration": f"OGBench's {method} (published)"})
        rows[-1].update({dataset: published_cell(dataset, method) for dataset in DATASETS})
    return markdown_table(rows, ["configuration", *DATASETS])


def subgoal_table(diagnostics: pd.DataFrame) -> str:
    """
    :param diagnostics: the rows of ``subgoal_diagnostics.csv``
    :return: a Markdown table, a row per diagnosed run: the subgoals' median distance to the data's reached goals and
        to the agent, the share reached within k steps, and the success of the diagnosed episodes
    """
    rows = [
        {
            "dataset": row.dataset,
            "variant": f"`{row.variant}`",
            "seed": str(row.seed),
            "k": str(row.subgoal_steps),
            "subgoal to data": f"{row.subgoal_to_data:.2f}",
            "subgoal to agent": f"{row.subgoal_distance:.2f}",
            "reached within k (%)": f"{100 * row.reached:.0f}",
            "success (%)": f"{100 * row.overall:.0f}",
        }
        for row in diagnostics.itertuples()
    ]
    steps = " or ".join(f"{step:,}" for step in sorted(set(diagnostics["gradient_steps"])))
    episodes = " or ".join(str(count) for count in sorted(set(diagnostics["episodes_per_task"])))
    machines = ", ".join(sorted(set(diagnostics["machine"].astype(str))))
    caption = f"The checkpoints at {steps} steps, greedy, {episodes} episodes per task (machine: {machines}):"
    return f"{caption}\n\n{markdown_table(rows, list(rows[0]))}"


def select_runs(results: pd.DataFrame) -> pd.DataFrame:
    """:return: the rows of ``ogbench.csv`` on :data:`DATASETS` of HGCSL's variants and the offline defaults"""
    results = select(results, variants=(*HGCSL_VARIANTS, OFFLINE_DEFAULTS_VARIANT))
    return results[results["dataset"].isin(DATASETS)]


def blocks(results: pd.DataFrame, diagnostics: pd.DataFrame) -> dict[tuple[str, str], str]:
    """
    :param results: the selected rows (:func:`select_runs`)
    :param diagnostics: the rows of ``subgoal_diagnostics.csv``
    :return: the page's tables, by their markers
    """
    ablation = results[(results["dataset"] == ABLATION_DATASET) & results["variant"].isin(HGCSL_VARIANTS)]
    return {
        (BEGIN, END): main_table(results),
        (ABLATION_BEGIN, ABLATION_END): curve_table(ablation),
        (SUBGOALS_BEGIN, SUBGOALS_END): subgoal_table(diagnostics),
    }


def main(argv: Sequence[str] | None = None) -> None:
    """
    Write the hierarchical page's tables and figure, and print the tables.

    :param argv: the arguments (None: the command line's)
    """
    parser = generator_parser(__doc__, "ogbench.csv", "hierarchical.png", "hierarchical.md")
    parser.add_argument("--subgoal-csv", type=Path, default=RESULTS_DIR / "subgoal_diagnostics.csv")
    args = parser.parse_args(argv)
    results = select_runs(pd.read_csv(args.csv))
    plot(results, args.figure)
    for (begin, end), text in blocks(results, pd.read_csv(args.subgoal_csv)).items():
        write_between_markers(text, args.doc, begin, end)
        print(text, end="\n\n")
    print(f"Wrote {args.figure} and the tables of {args.doc}")


if __name__ == "__main__":
    main()
