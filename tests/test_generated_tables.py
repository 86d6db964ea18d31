"""The docs' generated tables are what their generators make of the result CSVs now (no stale or hand-edited table)."""

from pathlib import Path

import pandas as pd
import pytest

from benchmarks.common import RESULTS_DIR
from benchmarks.offline import plot_hierarchical, plot_ogbench, plot_recipe
from benchmarks.paper import plot_figure3
from benchmarks.robotics import plot_robotics
from benchmarks.speed import plot_soak

DOCS = Path(__file__).resolve().parents[1] / "docs"


def between(path: Path, begin: str, end: str) -> str:
    """:return: the text of ``path`` between the markers (exclusive), as ``write_between_markers`` writes it"""
    text = path.read_text()
    assert begin in text and end in text, f"{path.name} lost its markers {begin} ... {end}"
    return text[text.index(begin) + len(begin) + 1 : text.index(end) - 1]


def test_ogbench_tables_are_the_csv():
    results = plot_ogbench.select(pd.read_csv(RESULTS_DIR / "ogbench.csv"))
    assert plot_ogbench.tables(results) == between(DOCS / "ogbench.md", plot_ogbench.BEGIN, plot_ogbench.END)
    snippet = plot_ogbench.snippet_table(pd.read_csv(RESULTS_DIR / "ogbench_snippet.csv"), results)
    assert snippet == between(DOCS / "ogbench.md", plot_ogbench.SNIPPET_BEGIN, plot_ogbench.SNIPPET_END)


def test_hierarchical_tables_are_the_csvs():
    results = plot_hierarchical.select_runs(pd.read_csv(RESULTS_DIR / "ogbench.csv"))
    blocks = plot_hierarchical.blocks(results, pd.read_csv(RESULTS_DIR / "subgoal_diagnostics.csv"))
    for (begin, end), text in blocks.items():
        assert text == between(DOCS / "hierarchical.md", begin, end)


def test_robotics_tables_are_the_csv():
    results = plot_robotics.select(pd.read_csv(RESULTS_DIR / "robotics.csv"))
    assert plot_robotics.tables(results) == between(DOCS / "robotics.md", plot_robotics.BEGIN, plot_robotics.END)


def test_soak_table_is_the_csv():
    rows = pd.read_csv(RESULTS_DIR / "soak_rss.csv")
    assert plot_soak.table(rows) == between(DOCS / "reliability.md", plot_soak.BEGIN, plot_soak.END)


@pytest.mark.parametrize(
    "tag, budgets, page", [("paper", [200_000, 1_000_000], "RESULTS.md"), (None, [15_000], "notes/figure3_small_budget.md")]
)
def test_figure3_sections_are_the_csv(tag, budgets, page):
    summary = plot_figure3.select(pd.read_csv(RESULTS_DIR / "summary.csv"), budgets)
    section = plot_figure3.results_section(summary, DOCS / "figures", tag, (DOCS / page).parent)
    begin, end = plot_figure3.markers(tag)
    text = (DOCS / page).read_text()
    assert section == text[text.index(begin) : text.index(end) + len(end)]


def test_recipe_tables_are_the_csvs():
    page = DOCS / "recipe.md"
    screen = plot_recipe.screen_table(plot_recipe.final_results())
    assert screen == between(page, plot_recipe.SCREEN_BEGIN, plot_recipe.SCREEN_END)
    collapse = plot_recipe.collapse_table(pd.read_csv(RESULTS_DIR / "collapse_offline.csv"))
    assert collapse == between(DOCS / "notes" / "offline_collapse.md", plot_recipe.COLLAPSE_BEGIN, plot_recipe.COLLAPSE_END)
    offline = plot_recipe.offline_table(
        pd.read_csv(RESULTS_DIR / "ogbench.csv"), pd.read_csv(RESULTS_DIR / "screen_offline_fetchreach.csv")
    )
    assert offline == between(page, plot_recipe.OFFLINE_BEGIN, plot_recipe.OFFLINE_END)
    ogbench = pd.read_csv(RESULTS_DIR / "ogbench.csv")
    falls = plot_recipe.fall_results(ogbench, pd.read_csv(RESULTS_DIR / "collapse_eval.csv"))
    assert plot_recipe.fall_table(falls) == between(page, plot_recipe.FALL_BEGIN, plot_recipe.FALL_END)
    long = plot_recipe.long_run_table(ogbench, pd.read_csv(RESULTS_DIR / "ogbench_long.csv"))
    assert long == between(page, plot_recipe.LONG_BEGIN, plot_recipe.LONG_END)
    likelihood = plot_recipe.likelihood_table(pd.read_csv(RESULTS_DIR / "likelihood_diagnostics.csv"))
    notes = DOCS / "notes" / "offline_collapse.md"
    assert likelihood == between(notes, plot_recipe.LIKELIHOOD_BEGIN, plot_recipe.LIKELIHOOD_END)
