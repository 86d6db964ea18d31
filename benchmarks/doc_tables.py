"""
Write the docs' results tables that no plot module writes, from the CSVs in ``benchmarks/results``: one spec per table
(:data:`SPECS`: its page in ``docs``, its marker name, its CSV and the function that makes the Markdown of the block
from the CSV's rows). Each block sits in its page between ``<!-- NAME:begin -->`` and ``<!-- NAME:end -->``; running
the module rewrites every block (``benchmarks.common.write_between_markers``), ``--check`` only compares them with
the CSVs and exits 1 naming the stale ones::

    python -m benchmarks doc_tables [--check]
"""

import argparse
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial

import pandas as pd

from benchmarks.common import REPO, RESULTS_DIR, markdown_table, seeds_cell, write_between_markers
from benchmarks.paper.ablation import figure3_baseline
from benchmarks.paper.plot_figure6 import LABELS as FIGURE6_LABELS
from benchmarks.paper.plot_figure6 import steps_rows
from benchmarks.speed.time_to_success import LEARNERS, summarize

DOCS = REPO / "docs"


@dataclass(frozen=True)
class Spec:
    """A generated block of a docs page: where it goes and what makes it."""

    page: str  # in docs/
    marker: str  # the block lies between <!-- marker:begin --> and <!-- marker:end -->
    csv: str  # in benchmarks/results/
    table: Callable[[pd.DataFrame], str]  # the CSV's rows -> the block's Markdown

    def markers(self) -> tuple[str, str]:
        """:return: the block's opening and closing markers"""
        return f"<!-- {self.marker}:begin -->", f"<!-- {self.marker}:end -->"

    def block(self) -> str:
        """:return: the block's text, made from the CSV as it is now"""
        return self.table(pd.read_csv(RESULTS_DIR / self.csv))


# Table builders that several specs share


def csv_table(rows: pd.DataFrame, columns: Mapping[str, str]) -> str:
    """
    :param rows: the table's rows, in order
    :param columns: the columns shown, in order, with their headers
    :return: the Markdown table (numbers as ``common.format_value`` writes them)
    """
    return markdown_table(rows.rename(columns=dict(columns)).to_dict("records"), list(columns.values()))


def shown(runs: pd.DataFrame, key: str, labels: Mapping[str, str] | None) -> Mapping[str, str]:
    """:return: ``labels``, or (None) every value of the column ``key`` in the order of ``runs``, named as it is"""
    return labels if labels is not None else {value: str(value) for value in dict.fromkeys(runs[key])}


def seeds_pivot(
    runs: pd.DataFrame,
    row_key: str,
    column_key: str,
    corner: str,
    columns: Mapping[str, str] | None = None,
    rows: Mapping[str, str] | None = None,
    value: str = "success_rate",
    digits: int = 2,
) -> str:
    """
    :param runs: the evaluations shown, one per seed and cell
    :param row_key: the column of ``runs`` whose values are the table's rows
    :param column_key: the column of ``runs`` whose values are the table's columns
    :param corner: the header of the first column
    :param columns: the values of ``column_key`` shown, in order, with their headers (None: all, as in ``runs``)
    :param rows: the values of ``row_key`` shown, in order, with their names (None: all, as in ``runs``)
    :param value: the column of ``runs`` in the cells
    :param digits: decimals of the cells
    :return: the Markdown table of ``value``, mean ± std over the seeds of each cell (``common.seeds_cell``)
    """
    columns = shown(runs, column_key, columns)
    table = []
    for key, name in shown(runs, row_key, rows).items():
        cells = runs[runs[row_key] == key]
        row = {corner: name}
        row.update(
            {header: seeds_cell(cells.loc[cells[column_key] == column, value], digits) for column, header in columns.items()}
        )
        table.append(row)
    return markdown_table(table, [corner, *columns.values()])


def final_evaluations(variants: pd.DataFrame) -> pd.DataFrame:
    """:return: the last evaluation of each run of ``variants.csv`` (its ``eval_timesteps`` at its budget)"""
    return variants[variants["eval_timesteps"] == variants["timesteps"]]


# docs/RESULTS.md

FIGURE7_BUDGET = 200_000
FIGURE7_ENVS = {"GoalFourRooms-v0": "navigation", "GoalPusher-v0": "pushing", "GoalLunarLander-v0": "discrete Lunar Lander"}
FIGURE7_ROWS = {
    "sampled (paper's text)": "`sampled (paper's text)`: the paper's GCSL",
    "sampled, time-varying": "`sampled, time-varying` (`horizon_conditioned=True`)",
    "sampled, time-varying, thermometer horizon (authors' encoding)": (
        "`sampled, time-varying, thermometer horizon (authors' encoding)`"
    ),
    "fixed data collection (uniform random actions)": (
        "`fixed data collection (uniform random actions)` (`random_exploration_steps=10**9`)"
    ),
    "on-policy (latest 10,000 transitions)": "`on-policy (latest 10,000 transitions)` (`buffer_size=10_000`)",
    "inverse model (h = 1)": "`inverse model (h = 1)` (`max_relabel_horizon=1`)",
}
FIGURE6_STEPS = [10_000, 50_000, 100_000]
FIGURE6_METHODS = {
    "gcsl": "GCSL",
    "gcsl_demos": "GCSL + demonstrations",
    "td3": "TD3-HER (paper)",
    "td3_demos": "TD3-HER (paper) + demonstrations",
}


def figure7_table(variants: pd.DataFrame) -> str:
    """
    :param variants: the rows of ``variants.csv``; the baseline's are ``figure3.py``'s GCSL runs of its settings, from
        ``summary.csv`` (``ablation.figure3_baseline``)
    :return: the success of each Figure 7 variant at the end of its runs of ``FIGURE7_BUDGET`` steps, per env
    """
    runs = pd.concat([variants, figure3_baseline(RESULTS_DIR / "summary.csv")], ignore_index=True)
    runs = final_evaluations(runs[runs["timesteps"] == FIGURE7_BUDGET])
    return seeds_pivot(runs, "variant", "env", "variant", FIGURE7_ENVS, FIGURE7_ROWS)


def figure6_table(results: pd.DataFrame) -> str:
    """
    :param results: the rows of ``figure6.csv``
    :return: per method of ``FIGURE6_METHODS``, its runs of the largest budget: the success at ``FIGURE6_STEPS`` and
        the mean over the evaluations after step 0 (``plot_figure6.steps_rows``)
    """
    runs = results[(results["budget"] == results["budget"].max()) & results["method"].isin(FIGURE6_METHODS)]
    names = {FIGURE6_LABELS[method]: name for method, name in FIGURE6_METHODS.items()}
    rows = [{**row, "method": names[row["method"]]} for row in steps_rows(runs, FIGURE6_STEPS)]
    return markdown_table(rows, list(rows[0]))


# docs/benchmarks.md


def memory_table(memory: pd.DataFrame) -> str:
    """
    :param memory: the rows of ``memory.csv``
    :return: per case, each buffer's bytes per transition (the ``nbytes`` estimate), the raw bytes and their ratios
    """
    rows = []
    for case, buffers in memory[memory["method"] == "nbytes"].groupby("case", sort=False):
        by_buffer = buffers.set_index("buffer")
        row = {"case": case, "raw bytes": buffers["raw_bytes"].iloc[0]}
        for buffer in ("GCSL", "HER"):
            row[f"{buffer} bytes/transition"] = by_buffer.loc[buffer, "bytes_per_transition"]
            row[f"{buffer} / raw"] = f"{by_buffer.loc[buffer, 'ratio_to_raw']:.2f}"
        rows.append(row)
    columns = ["case", "GCSL bytes/transition", "HER bytes/transition", "raw bytes", "GCSL / raw", "HER / raw"]
    return markdown_table(rows, columns)


def image_throughput_table(results: pd.DataFrame) -> str:
    """
    :param results: the rows of ``image_throughput.csv``
    :return: each learner's gradient steps per CPU second per batch size, CPU seconds per step and GCSL's ratio
    """
    steps = results[results["measure"] == "gradient steps"]
    steps = steps.assign(
        learner=steps["learner"].replace({"TD3-HER": "TD3-HER (paper)"}),
        batch_size=steps["batch_size"].astype(int),
        cpu_per_step=1 / steps["per_cpu_s"],
    )
    columns = {
        "learner": "learner",
        "batch_size": "batch",
        "per_cpu_s": "gradient steps per CPU second",
        "cpu_per_step": "CPU s per step",
        "gcsl_ratio": "GCSL / TD3-HER (paper) (median per round)",
    }
    return csv_table(steps, columns)


def time_to_success_table(results: pd.DataFrame, target: float = 0.8) -> str:
    """
    :param results: the rows of ``time_to_success.csv``
    :param target: the success rate
    :return: per env, each learner's median steps, seconds and CPU seconds to ``target`` and the median GCSL / TD3
        ratios with each seed's (``time_to_success.summarize``; ``>``: a learner missed the target on a seed)
    """
    names = {"gcsl": "GCSL", "td3": "TD3 + SB3 HER"}
    rows = []
    for summary in summarize(results, target):
        row = {"env": summary["env"], "seeds": summary["seeds"]}
        for learner in LEARNERS:
            times = (summary[f"{learner} {name}"] for name in ("steps", "seconds", "cpu_seconds"))
            row[f"{names[learner]}: steps / s / CPU s to {target} (median)"] = " / ".join(times)
        row["GCSL / TD3 wall-clock (median; per seed)"] = summary["gcsl / td3 seconds (median; per seed)"]
        row["GCSL / TD3 CPU time (median; per seed)"] = summary["gcsl / td3 cpu_seconds (median; per seed)"]
        rows.append(row)
    return markdown_table(rows, list(rows[0]))


# docs/demonstrations.md, docs/images.md, docs/robotics.md, docs/wgcsl.md


def offline_table(results: pd.DataFrame) -> str:
    """
    :param results: the rows of ``offline.csv``
    :return: per env, the final success of each dataset (kind, episodes) and of the online baseline with gcsl.yml's
        settings, at the largest budget (mean ± std over seeds)
    """
    results = results[results["variant"] == "zoo"]  # gcsl.yml's settings (offline.py's default --variant)
    budget = results["budget"].max()
    last = results[(results["budget"] == budget) & (results["steps"] == budget)]
    data = [
        f"online, {budget:,} env steps" if kind == "online" else f"{kind.replace('-', ' ')}, {episodes:,}"
        for kind, episodes in zip(last["data"], last["episodes"], strict=True)
    ]
    return seeds_pivot(last.assign(data=data), "env", "data", "env")


def malloc_table(results: pd.DataFrame, env_id: str = "GoalFourRoomsImage-v0") -> str:
    """
    :param results: the rows of ``image_malloc.csv``
    :param env_id: the env whose rows are shown
    :return: per learner and batch size, the median CPU time per gradient step (system time in parentheses) with
        glibc's default ``malloc`` and with ``keep_freed_memory()``, and the speedup
    """
    rows = []
    for (learner, batch_size), runs in results[results["env"] == env_id].groupby(["learner", "batch_size"], sort=False):
        by_malloc = runs.set_index("malloc")
        row = {"policy": "TD3-HER, same encoder" if learner == "TD3-HER" else learner, "batch": batch_size}
        for malloc, header in (("default", "default"), ("keep_freed_memory", "`keep_freed_memory()`")):
            row[header] = f"{by_malloc.loc[malloc, 'cpu_ms']:,.0f} ms (system {by_malloc.loc[malloc, 'system_ms']:,.0f})"
        row["speedup"] = f"{by_malloc.loc['keep_freed_memory', 'speedup']:.2f}x"
        rows.append(row)
    return markdown_table(rows, list(rows[0]))


FETCHREACH_ROWS = {
    "sampled, time-varying": "time-varying (the default, `sampled, time-varying`)",
    "sampled (paper's text)": "time-invariant (the paper's, `sampled (paper's text)`)",
}
WGCSL_COLUMNS = {
    "sampled (paper's text)": "GCSL",
    "sampled, relabel discount 0.98": "GCSL + relabel discount 0.98 (gamma^h)",
    "WGCSL, sampled": "WGCSL (all three weights)",
}


def variants_final_table(variants: pd.DataFrame, env_id: str, rows: Mapping[str, str]) -> str:
    """
    :param variants: the rows of ``variants.csv``
    :param env_id: the env
    :param rows: the variants shown, in order, with their names
    :return: per variant, its seeds and the success and final distance at the end of its runs (the env's largest
        budget; mean ± std over seeds)
    """
    runs = final_evaluations(variants[(variants["env"] == env_id) & variants["variant"].isin(rows)])
    budget = runs["timesteps"].max()
    runs = runs[runs["timesteps"] == budget]
    table = []
    for variant, name in rows.items():
        last = runs[runs["variant"] == variant]
        table.append(
            {
                "policy": name,
                "seeds": last["seed"].nunique(),
                f"success at {budget:,} steps": seeds_cell(last["success_rate"], 2),
                f"final distance at {budget:,} steps": seeds_cell(last["final_distance"], 3),
            }
        )
    return markdown_table(table, list(table[0]))


def seed_zero_cell(last: pd.DataFrame) -> str:
    """:return: seed 0's success (final distance), then the mean ± std over the seeds where there are several"""
    first = last[last["seed"] == 0]
    if first.empty:
        return "-"
    cell = f"{first['success_rate'].iloc[0]:.2f} ({first['final_distance'].iloc[0]:.3f})"
    seeds = last["seed"].nunique()
    return cell + (f"; {seeds} seeds {seeds_cell(last['success_rate'], 2)}" if seeds > 1 else "")


def wgcsl_table(variants: pd.DataFrame) -> str:
    """
    :param variants: the rows of ``variants.csv``
    :return: per env (its largest budget of ``WGCSL_COLUMNS``' variants), each variant's :func:`seed_zero_cell`
    """
    runs = final_evaluations(variants[variants["variant"].isin(WGCSL_COLUMNS)])
    runs = runs[runs["timesteps"] == runs.groupby("env")["timesteps"].transform("max")]
    rows = []
    for env_id in sorted(runs["env"].unique()):
        last = runs[runs["env"] == env_id]
        row = {"env (budget)": f"{env_id} ({last['timesteps'].iloc[0]:,})"}
        row.update({header: seed_zero_cell(last[last["variant"] == variant]) for variant, header in WGCSL_COLUMNS.items()})
        rows.append(row)
    return markdown_table(rows, list(rows[0]))


# The columns of the tables that show a CSV's own columns (csv_table), with their headers
THROUGHPUT_COLUMNS = {"env": "env", "learner": "learner", "steps_per_s": "median steps/s", "gcsl_ratio": "gcsl_ratio"}
SAMPLING_COLUMNS = {"buffer": "buffer", "stored": "stored transitions", "median_ms": "median ms", "her_to_gcsl": "HER / GCSL"}
TRPO_SWEEP_COLUMNS = {"n_steps": "n_steps", "eval_success_rate": "success", "eval_final_distance": "final distance"}
POLICIES = {"random": "random actions", "zero": "zero action"}

SPECS = (
    Spec(
        "RESULTS.md",
        "reference-policies",
        "reference_policies.csv",
        partial(seeds_pivot, row_key="env", column_key="policy", corner="env", columns=POLICIES),
    ),
    Spec("RESULTS.md", "figure7-table", "variants.csv", figure7_table),
    Spec("RESULTS.md", "figure6-table", "figure6.csv", figure6_table),
    Spec("benchmarks.md", "throughput-table", "throughput.csv", partial(csv_table, columns=THROUGHPUT_COLUMNS)),
    Spec("benchmarks.md", "memory-table", "memory.csv", memory_table),
    Spec("benchmarks.md", "sampling-table", "sampling.csv", partial(csv_table, columns=SAMPLING_COLUMNS)),
    Spec("benchmarks.md", "image-throughput-table", "image_throughput.csv", image_throughput_table),
    Spec("benchmarks.md", "time-to-success-table", "time_to_success.csv", time_to_success_table),
    Spec("demonstrations.md", "offline-table", "offline.csv", offline_table),
    Spec("images.md", "image-malloc-table", "image_malloc.csv", malloc_table),
    Spec(
        "robotics.md",
        "fetchreach-table",
        "variants.csv",
        partial(variants_final_table, env_id="FetchReach-v4", rows=FETCHREACH_ROWS),
    ),
    Spec("wgcsl.md", "wgcsl-table", "variants.csv", wgcsl_table),
    Spec("zoo.md", "trpo-sweep-table", "trpo_batch_sweep.csv", partial(csv_table, columns=TRPO_SWEEP_COLUMNS)),
)


def current_block(spec: Spec) -> str | None:
    """:return: the text between the spec's markers in its page as it is now (None: the page lacks them)"""
    text = (DOCS / spec.page).read_text()
    begin, end = spec.markers()
    if begin not in text or end not in text:
        return None
    return text[text.index(begin) + len(begin) + 1 : text.index(end) - 1]


def main(argv: Sequence[str] | None = None) -> None:
    """
    Write every spec's block into its page, or (``--check``) exit 1 naming the blocks that differ from their CSV.

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="only compare the blocks with the CSVs (exit 1 if stale)")
    args = parser.parse_args(argv)
    stale = []
    for spec in SPECS:
        text = spec.block()
        if args.check:
            if current_block(spec) != text:
                stale.append(f"docs/{spec.page} {spec.marker} (from {spec.csv})")
        else:
            write_between_markers(text, DOCS / spec.page, *spec.markers())
            print(f"wrote docs/{spec.page} {spec.marker} from benchmarks/results/{spec.csv}")
    if stale:
        parser.exit(1, "stale blocks (python -m benchmarks doc_tables rewrites them):\n  " + "\n  ".join(stale) + "\n")


if __name__ == "__main__":
    main()
