"""
The tables and figures of ``docs/recipe.md``, from the CSVs of the ``recipe-screen`` and ``offline-collapse`` suites:

- the screen (``screen_offline.csv``, ``screen_offline_fetchreach.csv``, ``screen_online.csv``): each candidate
  configuration's success at the end of each short-suite task, mean ± std over seeds, between
  ``<!-- recipe-screen:begin -->`` and ``<!-- recipe-screen:end -->``, and ``docs/figures/recipe_screen.png``
  (every seed's final success per task);
- the collapse diagnosis (``collapse_offline.csv``): success at every evaluation of each seed, greedy with the trained
  weights, greedy with their moving average, and with sampled actions, between ``<!-- recipe-collapse:begin -->``
  and ``<!-- recipe-collapse:end -->`` of ``docs/notes/offline_collapse.md``, and ``docs/figures/recipe_collapse.png``;
- the fall after 25,000 steps (``ogbench.csv``, ``collapse_eval.csv``): a constant and a decaying learning rate,
  between ``<!-- recipe-fall:begin -->`` and ``<!-- recipe-fall:end -->``, and ``docs/figures/recipe_fall.png``;
- the offline and online suites (``<!-- recipe-offline:... -->``, ``<!-- recipe-online:... -->``), and the runs
  trained past the offline suite's budget (``ogbench_long.csv``, ``<!-- recipe-long:... -->``);
- the likelihood of seen and held-out data at each checkpoint (``likelihood_diagnostics.csv``), between
  ``<!-- recipe-likelihood:begin -->`` and ``<!-- recipe-likelihood:end -->`` of ``docs/notes/offline_collapse.md``,
  and ``docs/figures/recipe_likelihood.png``::

    python -m benchmarks plot_recipe
"""

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import REPO, RESULTS_DIR, markdown_table, save_figure, seeds_cell, write_between_markers

SCREEN_BEGIN, SCREEN_END = "<!-- recipe-screen:begin -->", "<!-- recipe-screen:end -->"
COLLAPSE_BEGIN, COLLAPSE_END = "<!-- recipe-collapse:begin -->", "<!-- recipe-collapse:end -->"
OFFLINE_BEGIN, OFFLINE_END = "<!-- recipe-offline:begin -->", "<!-- recipe-offline:end -->"
FALL_BEGIN, FALL_END = "<!-- recipe-fall:begin -->", "<!-- recipe-fall:end -->"
LONG_BEGIN, LONG_END = "<!-- recipe-long:begin -->", "<!-- recipe-long:end -->"
LIKELIHOOD_BEGIN, LIKELIHOOD_END = "<!-- recipe-likelihood:begin -->", "<!-- recipe-likelihood:end -->"
ONLINE_BEGIN, ONLINE_END = "<!-- recipe-online:begin -->", "<!-- recipe-online:end -->"
FIGURES = REPO / "docs" / "figures"
SCREEN_GRADIENT_STEPS = 25_000  # the OGBench runs' budget in the recipe-screen suite (screen_offline.csv)

# Each screened configuration under one name, whichever CSV and column names it (variant or algo)
CONFIGURATIONS: Mapping[str, str] = {
    "zoo": "defaults (3 bins)",
    "time-varying": "defaults (3 bins)",
    "screen_gcsl": "defaults (3 bins)",
    "screen_gcsl_sampled": "defaults, sampled evaluation",
    "time-varying-5bins": "5 bins",
    "5bins": "5 bins",
    "screen_gcsl_5bins": "5 bins",
    "time-varying-5bins-future": "5 bins, future goals",
    "screen_gcsl_5bins_future": "5 bins, future goals",
    "time-varying-9bins": "9 bins",
    "screen_gcsl_9bins": "9 bins",
    "9bins": "9 bins",
    "time-varying-9bins-future": "9 bins, future goals",
    "screen_gcsl_9bins_future": "9 bins, future goals",
    "time-varying-9bins-future-h200": "9 bins, future goals, at most 200 steps commanded",
    "time-invariant-5bins": "5 bins, time-invariant",
    "screen_gcsl_ema": "moving average",
    "gaussian": "Gaussian head",
    "ogbench-gcbc": "OGBench's GCBC",
    "screen_wgcsl": "WGCSL weights",
    "screen_wgcsl_sampled": "WGCSL weights, sampled evaluation",
    "wgcsl-5bins": "WGCSL weights, 5 bins",
    "screen_wgcsl_5bins": "WGCSL weights, 5 bins",
    "screen_gcsl_discount": "discounted relabeling",
    "screen_gcsl_discount_auto": "discounted relabeling",
    "offline-defaults": "offline defaults",
}
# The short suite's tasks, as (CSV, task column value) -> column header
TASKS: Mapping[tuple[str, str], str] = {
    ("screen_offline.csv", "pointmaze-medium-navigate-v0"): "medium-navigate, offline 25k",
    ("screen_offline.csv", "pointmaze-medium-stitch-v0"): "medium-stitch, offline 25k",
    ("screen_offline_fetchreach.csv", "FetchReach-v4"): "FetchReach, offline 20k",
    ("screen_online.csv", "PointMaze_UMaze-v3"): "PointMaze_UMaze, 5e4",
    ("screen_online.csv", "GoalPusher-v0"): "GoalPusher, 5e4",
    ("screen_online.csv", "FetchReach-v4"): "FetchReach, 2e4",
}


def final_results(results_dir: Path = RESULTS_DIR) -> pd.DataFrame:
    """
    :param results_dir: the folder of the screen's CSVs
    :return: one row per (configuration, task, seed): the success rate at the end of the run's budget
    """
    frames = []
    for csv in dict.fromkeys(csv for csv, _ in TASKS):
        rows = pd.read_csv(results_dir / csv)
        if csv == "screen_offline.csv":
            rows = rows.rename(columns={"dataset": "task", "overall": "success"})
            rows = rows[rows["gradient_steps"] == SCREEN_GRADIENT_STEPS]
            rows["configuration"] = rows["variant"]
        elif csv == "screen_offline_fetchreach.csv":
            rows = rows.rename(columns={"env": "task", "success_rate": "success"})
            rows = rows[rows["steps"] == rows["budget"]]
            rows["configuration"] = rows["variant"]
        else:
            rows = rows.rename(columns={"env": "task", "success_rate": "success"})
            rows = rows[rows["timesteps"] == rows["budget"]]
            rows["configuration"] = rows["algo"]
        rows = rows.assign(column=[TASKS.get((csv, task)) for task in rows["task"]])
        frames.append(rows[rows["column"].notna()][["configuration", "column", "seed", "success"]])
    results = pd.concat(frames, ignore_index=True)
    results["configuration"] = results["configuration"].map(CONFIGURATIONS)
    return results.dropna(subset=["configuration"])


def screen_table(results: pd.DataFrame) -> str:
    """
    :param results: :func:`final_results`
    :return: the Markdown table: a row per configuration, a column per task, ``mean ± std (seeds)`` per cell
    """
    columns = list(TASKS.values())
    rows = []
    for configuration in dict.fromkeys(CONFIGURATIONS.values()):
        runs = results[results["configuration"] == configuration]
        if runs.empty:
            continue
        row = {"configuration": configuration}
        for column in columns:
            values = runs.loc[runs["column"] == column, "success"]
            row[column] = f"{seeds_cell(values, 2)} ({len(values)})" if len(values) else "-"
        rows.append(row)
    return markdown_table(rows, ["configuration", *columns])


def plot_screen(results: pd.DataFrame, path: Path) -> None:
    """
    :param results: :func:`final_results`
    :param path: the PNG file: a panel per task, every seed's final success per configuration
    """
    panels = [(column, results[results["column"] == column]) for column in TASKS.values()]
    labels = list(dict.fromkeys(CONFIGURATIONS.values()))
    _plot_seeds(panels, labels, "final success (each seed)", "Candidates for the defaults on the short suite", path)


def _plot_seeds(panels: Sequence[tuple[str, pd.DataFrame]], labels: list[str], xlabel: str, title: str, path: Path) -> None:
    """
    :param panels: six (title, runs) pairs, the runs with ``configuration`` and ``success`` columns
    :param labels: the configurations, top to bottom
    :param xlabel: the x axis' label
    :param title: the figure's title
    :param path: the PNG file: a panel per pair, a dot per run at its success, a line per configuration
    """
    fig, axes = plt.subplots(2, 3, figsize=(13, 7), sharex=True)
    for ax, (panel, runs) in zip(axes.flat, panels, strict=True):
        ax.scatter(runs["success"], [labels.index(name) for name in runs["configuration"]], s=18)
        ax.set_yticks(range(len(labels)), labels if ax in axes[:, 0] else [""] * len(labels), fontsize=8)
        ax.set_ylim(len(labels) - 0.5, -0.5)
        ax.set_xlim(-0.05, 1.05)
        ax.set_title(panel, fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path)


# How a collapse variant acts, by its suffix (none: greedy with the trained weights)
ACTING = {"-ema": "moving average", "-sampled": "sampled actions"}


def _split_variant(variant: str) -> tuple[str, str]:
    """:return: the configuration a collapse variant trains (the screen's name) and how it acts"""
    for suffix, acting in ACTING.items():
        if variant.endswith(suffix):
            return CONFIGURATIONS[variant.removesuffix(suffix)], acting
    return CONFIGURATIONS[variant], "trained weights"


def collapse_table(rows: pd.DataFrame) -> str:
    """
    :param rows: the rows of ``collapse_offline.csv``
    :return: the Markdown table: a row per (configuration, seed, way of acting), the overall success at each
        evaluation step
    """
    steps = sorted(rows["gradient_steps"].unique())
    table = []
    for (variant, seed), runs in rows.groupby(["variant", "seed"]):
        configuration, acting = _split_variant(variant)
        success = runs.set_index("gradient_steps")["overall"]
        row = {"configuration": configuration, "seed": seed, "acting": acting}
        row.update({f"{step // 1000}k": (f"{success[step]:.2f}" if step in success else "-") for step in steps})
        table.append(row)
    order = list(CONFIGURATIONS.values())
    ways = ["trained weights", *ACTING.values()]
    table.sort(key=lambda row: (order.index(row["configuration"]), row["seed"], ways.index(row["acting"])))
    episodes = rows.groupby("gradient_steps")["eval_episodes"].max()
    note = ", ".join(f"{step // 1000}k: {count}" for step, count in episodes.items())
    return f"{markdown_table(table, list(table[0]))}\n\nEpisodes per task at each step: {note}."


def plot_collapse(rows: pd.DataFrame, path: Path) -> None:
    """
    :param rows: the rows of ``collapse_offline.csv``
    :param path: the PNG file: a panel per configuration, overall success against gradient steps, a line per seed
        and way of acting (the trained weights, their moving average, sampled actions)
    """
    configurations = list(dict.fromkeys(_split_variant(variant)[0] for variant in rows["variant"]))
    fig, axes = plt.subplots(1, len(configurations), figsize=(6 * len(configurations), 4), sharey=True, squeeze=False)
    for (variant, seed), runs in rows.groupby(["variant", "seed"]):
        configuration, acting = _split_variant(variant)
        ax = axes[0, configurations.index(configuration)]
        ax.plot(
            runs["gradient_steps"],
            runs["overall"],
            marker="o",
            ls={"trained weights": "-", "moving average": "--"}.get(acting, ":"),
            color=f"C{seed}",
            label=f"seed {seed}, {acting}",
        )
    for ax, configuration in zip(axes[0], configurations, strict=True):
        ax.set_xlabel("gradient steps")
        ax.set_ylim(-0.05, 1.05)
        ax.set_title(f"pointmaze-medium-navigate-v0, {configuration}", fontsize=10)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("overall success")
    fig.tight_layout()
    save_figure(fig, path)


OFFLINE_GRADIENT_STEPS = 50_000  # the offline suite's budgets: OGBench's datasets, FetchReach-v4
FETCHREACH_GRADIENT_STEPS = 20_000
FALL_FROM = 25_000  # the collapse target: the final evaluation against the best one from this step on
# The fall after FALL_FROM steps with 50 episodes per task at every evaluation from there on: the offline defaults'
# configuration with a constant learning rate (its checkpoints re-evaluated in collapse_eval.csv, its last step in
# ogbench.csv), with the rate decaying linearly to 0, the constant rate's checkpoints acting with the categorical's
# expected action, and the constant rate's training acting with a longer moving average (ogbench.csv, --precise-from
# 25000)
FALL_CONFIGURATIONS: Mapping[str, str] = {
    "time-varying-9bins-future-ema": "constant learning rate",
    "time-varying-9bins-future-ema-decay": "learning rate decaying to 0",
    "time-varying-9bins-future-ema-mean": "constant rate, acting with the expected action",
    "time-varying-9bins-future-ema9998": "constant rate, moving average over 5,000 steps",
}
FALL_STEPS = (25_000, 30_000, 40_000, 50_000)
PRECISE_EPISODES = 50  # per task: OGBench's final evaluation


def fall_results(ogbench: pd.DataFrame, evaluations: pd.DataFrame) -> pd.DataFrame:
    """
    :param ogbench: the rows of ``ogbench.csv``
    :param evaluations: the rows of ``collapse_eval.csv`` (checkpoints of ``ogbench.csv``'s runs re-evaluated)
    :return: the evaluations of :data:`FALL_CONFIGURATIONS` at the offline suite's budget and batch (the larger
        evaluation where a step has two), with ``configuration`` and ``success`` (%); from ``FALL_FROM`` on only those
        with ``PRECISE_EPISODES`` per task
    """
    rows = pd.concat([ogbench, evaluations], ignore_index=True)
    largest = rows.groupby("dataset")["dataset_episodes"].transform("max")
    rows = rows[
        rows["variant"].isin(list(FALL_CONFIGURATIONS))
        & (rows["batch_size"] == 256)
        & (rows["dataset_episodes"] == largest)
        & (rows["gradient_steps"] <= OFFLINE_GRADIENT_STEPS)
    ]
    key = ["dataset", "variant", "seed", "gradient_steps"]
    rows = rows.sort_values("eval_episodes").drop_duplicates(key, keep="last")
    rows = rows[(rows["gradient_steps"] < FALL_FROM) | (rows["eval_episodes"] >= PRECISE_EPISODES)]
    return rows.assign(configuration=rows["variant"].map(FALL_CONFIGURATIONS), success=100 * rows["overall"]).sort_values(key)


def fall_table(rows: pd.DataFrame) -> str:
    """
    :param rows: :func:`fall_results`
    :return: the Markdown table: per configuration the success (%) at the last step, mean ± std (seeds), and the fall
        from the best evaluation from ``FALL_FROM`` on to the last one, the largest over seeds (each seed's), counting
        the seeds evaluated precisely at every step of :data:`FALL_STEPS`
    """
    from benchmarks.offline.ogbench_offline import DATASETS

    table = []
    for variant, label in FALL_CONFIGURATIONS.items():
        last, fall = {"configuration": f"{label}: at 50k"}, {"configuration": f"{label}: fall after 25k (each seed)"}
        for dataset in DATASETS:
            runs = rows[(rows["variant"] == variant) & (rows["dataset"] == dataset)]
            falls = {}
            for seed, seed_runs in runs.groupby("seed"):
                success = seed_runs.set_index("gradient_steps")["success"]
                if all(step in success for step in FALL_STEPS):
                    falls[seed] = success[list(FALL_STEPS)].max() - success[FALL_STEPS[-1]]
            final = runs[runs["gradient_steps"] == FALL_STEPS[-1]]["success"]
            last[dataset] = f"{seeds_cell(final, 1)} ({len(final)})" if len(final) else "-"
            # each seed's fall, in seed order; named where the seeds are not 0, 1, ...
            named = list(falls) != list(range(len(falls)))
            each = ", ".join(f"seed {seed}: {value:.0f}" if named else f"{value:.0f}" for seed, value in falls.items())
            fall[dataset] = f"{max(falls.values()):.0f} ({each})" if falls else "-"
        table += [last, fall]
    return markdown_table(table, ["configuration", *DATASETS])


def plot_fall(rows: pd.DataFrame, path: Path) -> None:
    """
    :param rows: :func:`fall_results`
    :param path: the PNG file: a panel per dataset, overall success against gradient steps, a line per configuration
        and seed (filled markers: 50 episodes per task, hollow: 10)
    """
    datasets = list(dict.fromkeys(rows["dataset"]))
    fig, axes = plt.subplots(1, len(datasets), figsize=(4.5 * len(datasets), 3.8), sharey=True, squeeze=False)
    for (dataset, variant, seed), runs in rows.groupby(["dataset", "variant", "seed"]):
        ax = axes[0, datasets.index(dataset)]
        label = f"{FALL_CONFIGURATIONS[variant]}, seed {seed}"
        style = {"-decay": "-", "-mean": ":", "-ema9998": "-."}.get(variant[variant.rfind("-") :], "--")
        ax.plot(runs["gradient_steps"], runs["success"], ls=style, color=f"C{seed}", label=label)
        precise = runs["eval_episodes"] >= PRECISE_EPISODES
        for mask, face in ((precise, f"C{seed}"), (~precise, "none")):
            ax.scatter(runs["gradient_steps"][mask], runs["success"][mask], color=f"C{seed}", facecolors=face, s=18)
    for ax, dataset in zip(axes[0], datasets, strict=True):
        ax.axvline(FALL_FROM, color="0.6", lw=0.8)
        ax.set_title(dataset, fontsize=10)
        ax.set_xlabel("gradient steps")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("overall success (%)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path)


# The offline suite's rows: a configuration's variant in ogbench.csv and in screen_offline_fetchreach.csv (None: not
# run there)
OFFLINE_ROWS: Mapping[str, tuple[str, str | None]] = {
    "offline defaults": ("time-varying-9bins-future-ema", "offline-defaults"),
    "the paper's configuration (time-invariant, 3 bins)": ("gcsl-paper", None),
    "3 bins, no weights": ("time-varying", "zoo"),
    "5 bins": ("time-varying-5bins", "5bins"),
    "Gaussian head (`gaussian-512` on OGBench)": ("gaussian-512", "gaussian"),
    "OGBench's GCBC (`ogbench-gcbc`; 50k steps, batch 256)": ("ogbench-gcbc", None),
}


def offline_table(ogbench: pd.DataFrame, fetchreach: pd.DataFrame) -> str:
    """
    :param ogbench: the rows of ``ogbench.csv`` (OGBench's datasets at 50,000 gradient steps, batch 256)
    :param fetchreach: the rows of ``screen_offline_fetchreach.csv`` (FetchReach-v4, 200 controller episodes)
    :return: the Markdown table of the offline suite: a row per configuration of :data:`OFFLINE_ROWS`, a column per
        dataset, the overall success (%) at the last step, mean ± std (seeds) (:func:`fall_table` has the falls
        after 25,000 steps), and the median CPU minutes of its OGBench runs' gradient steps; OGBench's published GCBC
        and best method
    """
    from benchmarks.offline.ogbench_offline import DATASETS, PUBLISHED, published_cell

    largest = ogbench.groupby("dataset")["dataset_episodes"].transform("max")
    ogbench = ogbench[(ogbench["batch_size"] == 256) & (ogbench["dataset_episodes"] == largest)]
    cpu = "CPU minutes per OGBench run"
    columns = [*DATASETS, "FetchReach-v4", cpu]
    runs = pd.concat(
        [
            ogbench.assign(task=ogbench["dataset"], success=100 * ogbench["overall"], steps=ogbench["gradient_steps"]),
            fetchreach.assign(task=fetchreach["env"], success=100 * fetchreach["success_rate"]),
        ]
    )
    budgets = {**dict.fromkeys(DATASETS, OFFLINE_GRADIENT_STEPS), "FetchReach-v4": FETCHREACH_GRADIENT_STEPS}
    runs = runs[runs["steps"] <= runs["task"].map(budgets)]
    rows = []
    for label, variants in OFFLINE_ROWS.items():
        row = {"configuration": label}
        for task, variant in zip(columns[:-1], [variants[0]] * len(DATASETS) + [variants[1]], strict=True):
            last = runs[(runs["task"] == task) & (runs["variant"] == variant) & (runs["steps"] == budgets[task])]
            row[task] = f"{seeds_cell(last['success'], 1)} ({len(last)})" if len(last) else "-"
        trained = ogbench[(ogbench["variant"] == variants[0]) & (ogbench["gradient_steps"] == OFFLINE_GRADIENT_STEPS)]
        row[cpu] = f"{trained['train_seconds'].median() / 60:.0f}" if len(trained) else "-"
        rows.append(row)
    for method in ("GCBC", "best"):
        row = {"configuration": f"OGBench's {method} (published; 1M steps, batch 1024)"}
        for task in DATASETS:
            best = max(PUBLISHED[task], key=lambda name: PUBLISHED[task][name][0])
            row[task] = published_cell(task, "GCBC") if method == "GCBC" else f"{published_cell(task, best)} ({best})"
        row["FetchReach-v4"] = row[cpu] = "-"
        rows.append(row)
    return markdown_table(rows, ["configuration", *columns])


def long_run_table(ogbench: pd.DataFrame, long: pd.DataFrame) -> str:
    """
    :param ogbench: the rows of ``ogbench.csv``
    :param long: the rows of ``ogbench_long.csv``: runs of ``ogbench.csv`` trained on past the suite's budget
    :return: per dataset, ``plot_ogbench.curve_table`` of those runs over both CSVs' evaluations (the larger one where
        a step has two)
    """
    from benchmarks.offline.plot_ogbench import curve_table

    key = ["dataset", "variant", "seed", "batch_size", "dataset_episodes"]
    runs = pd.concat([ogbench.merge(long[key].drop_duplicates(), on=key), long], ignore_index=True)
    runs = runs.sort_values("eval_episodes").drop_duplicates([*key, "gradient_steps"], keep="last")
    runs = runs.sort_values(["dataset", "variant", "seed", "gradient_steps"])
    return "\n\n".join(curve_table(dataset_runs) for _, dataset_runs in runs.groupby("dataset", sort=False))


def likelihood_table(rows: pd.DataFrame) -> str:
    """
    :param rows: the rows of ``likelihood_diagnostics.csv``
    :return: the Markdown table: per run, the acting weights' negative log-likelihood on seen and on held-out
        episodes and the overall success (%), a column per checkpoint
    """
    steps = sorted(set(rows["gradient_steps"]))
    table = []
    for (dataset, variant, seed), run in rows.groupby(["dataset", "variant", "seed"], sort=False):
        name = f"{dataset.removeprefix('pointmaze-').removesuffix('-v0')}, `{variant}`, seed {seed}"
        for label, values in (
            ("NLL, seen", run[run["data"] == "seen"].set_index("gradient_steps")["nll"].map("{:.3f}".format)),
            ("NLL, held-out", run[run["data"] == "held-out"].set_index("gradient_steps")["nll"].map("{:.3f}".format)),
            ("success (%)", run[run["data"] == "seen"].set_index("gradient_steps")["overall"].mul(100).map("{:.0f}".format)),
        ):
            table.append({"run": name, "": label, **{f"{step // 1000}k": values.get(step, "-") for step in steps}})
    return markdown_table(table, ["run", "", *(f"{step // 1000}k" for step in steps)])


def plot_likelihood(rows: pd.DataFrame, path: Path) -> None:
    """
    :param rows: the rows of ``likelihood_diagnostics.csv``
    :param path: the PNG file: a panel per run, the held-out and seen negative log-likelihood against gradient steps,
        and the overall success on a second axis
    """
    runs = list(rows.groupby(["dataset", "variant", "seed"], sort=False))
    fig, axes = plt.subplots(1, len(runs), figsize=(4.2 * len(runs), 3.6), squeeze=False)
    for ax, ((dataset, variant, seed), run) in zip(axes[0], runs, strict=True):
        for data, style in (("seen", "--"), ("held-out", "-")):
            part = run[run["data"] == data]
            ax.plot(part["gradient_steps"], part["nll"], ls=style, color="C0", label=f"NLL, {data}")
        seen = run[run["data"] == "seen"]
        success = ax.twinx()
        success.plot(seen["gradient_steps"], 100 * seen["overall"], marker="o", color="C3", label="success (%)")
        success.set_ylim(0, 100)
        ax.set_title(f"{dataset}\n{variant}, seed {seed}", fontsize=8)
        ax.set_xlabel("gradient steps")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("negative log-likelihood (nats)")
    axes[0, 0].legend(fontsize=7, loc="upper center")
    fig.tight_layout()
    save_figure(fig, path)


# The online suite: env -> budget (env steps). The paper's tasks and FetchReach-v4 have 50-step episodes, the point
# mazes 300 and 600, above LONG_HORIZON: there GCSL's defaults use WGCSL's weights
ONLINE_TASKS: Mapping[str, int] = {
    "GoalFourRooms-v0": 100_000,
    "GoalPusher-v0": 100_000,
    "GoalLunarLanderContinuous-v0": 100_000,
    "FetchReach-v4": 20_000,
    "PointMaze_UMaze-v3": 100_000,
    "PointMaze_Medium-v3": 200_000,
}
LONG_EPISODE_TASKS = ("PointMaze_UMaze-v3", "PointMaze_Medium-v3")
# A row's runs: (CSV, algo) on the 50-step tasks and on the point mazes (None: not run). GCSL's defaults train there
# exactly as the rows named (tests/test_default_weights.py checks the parameters bit for bit).
ONLINE_ROWS: Mapping[str, tuple[tuple[str, str] | None, tuple[str, str] | None]] = {
    "defaults": (("recipe_online.csv", "screen_gcsl"), ("robotics.csv", "wgcsl_half")),
    "no weights (`advantage_weights=False`)": (("recipe_online.csv", "screen_gcsl"), ("robotics.csv", "gcsl")),
    "WGCSL's weights (`advantage_weights=True`)": (("recipe_online.csv", "screen_wgcsl"), ("robotics.csv", "wgcsl_half")),
    "discounted relabeling": (("recipe_online.csv", "screen_gcsl_discount_auto"), None),
    "the paper's configuration (a 2e5 run at 1e5)": (("summary.csv", "gcsl"), None),
    "TD3-HER (paper)": (("summary.csv", "td3"), None),
    "TD3 + SB3 HER": (("summary.csv", "td3_sb3her"), ("robotics.csv", "td3_sb3her")),
    "SAC + SB3 HER": (None, ("robotics.csv", "sac_sb3her")),
    # The CPU ratio measured in one session: gcsl.yml's entry as it is and TD3 + SB3 HER, side by side
    "defaults, beside the next row": (None, ("recipe_online.csv", "gcsl_defaults")),
    "TD3 + SB3 HER, beside the row above": (None, ("recipe_online.csv", "td3_sb3her")),
}


def online_results(results_dir: Path = RESULTS_DIR) -> pd.DataFrame:
    """
    :param results_dir: the folder of ``recipe_online.csv``, ``robotics.csv`` and ``summary.csv``
    :return: one row per (configuration of :data:`ONLINE_ROWS`, task of :data:`ONLINE_TASKS`, seed): the greedy
        success at the task's budget and the CPU seconds (NaN where the CSV has none), from a seed's run with the
        smallest budget that reached it (a longer run evaluated on the way is the same run)
    """
    frames = {csv: pd.read_csv(results_dir / csv) for csv in ("recipe_online.csv", "robotics.csv", "summary.csv")}
    found = []
    for label, sources in ONLINE_ROWS.items():
        for task, budget in ONLINE_TASKS.items():
            source = sources[task in LONG_EPISODE_TASKS]
            if source is None:
                continue
            runs = frames[source[0]]
            runs = runs[(runs["algo"] == source[1]) & (runs["env"] == task) & (runs["timesteps"] == budget)]
            runs = runs.sort_values("budget").drop_duplicates("seed")
            cpu = runs["cpu_seconds"] if "cpu_seconds" in runs else float("nan")
            found.append(
                pd.DataFrame(dict(configuration=label, task=task, seed=runs["seed"], success=runs["success_rate"], cpu=cpu))
            )
    return pd.concat(found, ignore_index=True)


def online_table(results: pd.DataFrame) -> str:
    """
    :param results: :func:`online_results`
    :return: the Markdown table of the online suite: a row per configuration, a column per task, the greedy success
        at the budget, mean ± std (seeds), and the mean CPU seconds per seed where every run records them
    """
    rows = []
    for label in ONLINE_ROWS:
        row = {"configuration": label}
        for task in ONLINE_TASKS:
            runs = results[(results["configuration"] == label) & (results["task"] == task)]
            cell = f"{seeds_cell(runs['success'], 2)} ({len(runs)})" if len(runs) else "-"
            if len(runs) and runs["cpu"].notna().all():
                cell += f", {runs['cpu'].mean():.0f} s"
            row[task] = cell
        rows.append(row)
    return markdown_table(rows, ["configuration", *ONLINE_TASKS])


def plot_online(results: pd.DataFrame, path: Path) -> None:
    """
    :param results: :func:`online_results`
    :param path: the PNG file: a panel per task, every seed's success at the budget per configuration
    """
    panels = [(f"{task}, {budget:.0e} steps", results[results["task"] == task]) for task, budget in ONLINE_TASKS.items()]
    title = "The online suite: the defaults, their alternatives and the anchors"
    _plot_seeds(panels, list(ONLINE_ROWS), "success at the budget (each seed)", title, path)


def main(argv: Sequence[str] | None = None) -> None:
    """
    Write docs/recipe.md's tables and figures.

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--results", type=Path, default=RESULTS_DIR, help="the folder of the CSVs")
    parser.add_argument("--figures", type=Path, default=FIGURES)
    parser.add_argument("--doc", type=Path, default=REPO / "docs" / "recipe.md")
    parser.add_argument("--collapse-doc", type=Path, default=REPO / "docs" / "notes" / "offline_collapse.md")
    args = parser.parse_args(argv)
    results = final_results(args.results)
    plot_screen(results, args.figures / "recipe_screen.png")
    write_between_markers(screen_table(results), args.doc, SCREEN_BEGIN, SCREEN_END)
    offline = offline_table(
        pd.read_csv(args.results / "ogbench.csv"), pd.read_csv(args.results / "screen_offline_fetchreach.csv")
    )
    write_between_markers(offline, args.doc, OFFLINE_BEGIN, OFFLINE_END)
    evaluations = args.results / "collapse_eval.csv"
    if evaluations.exists():
        falls = fall_results(pd.read_csv(args.results / "ogbench.csv"), pd.read_csv(evaluations))
        plot_fall(falls, args.figures / "recipe_fall.png")
        write_between_markers(fall_table(falls), args.doc, FALL_BEGIN, FALL_END)
    long = args.results / "ogbench_long.csv"
    if long.exists():
        table = long_run_table(pd.read_csv(args.results / "ogbench.csv"), pd.read_csv(long))
        write_between_markers(table, args.doc, LONG_BEGIN, LONG_END)
    online = online_results(args.results)
    plot_online(online, args.figures / "recipe_online.png")
    write_between_markers(online_table(online), args.doc, ONLINE_BEGIN, ONLINE_END)
    likelihood = args.results / "likelihood_diagnostics.csv"
    if likelihood.exists():
        rows = pd.read_csv(likelihood)
        plot_likelihood(rows, args.figures / "recipe_likelihood.png")
        write_between_markers(likelihood_table(rows), args.collapse_doc, LIKELIHOOD_BEGIN, LIKELIHOOD_END)
    collapse = args.results / "collapse_offline.csv"
    if collapse.exists():
        rows = pd.read_csv(collapse)
        plot_collapse(rows, args.figures / "recipe_collapse.png")
        write_between_markers(collapse_table(rows), args.collapse_doc, COLLAPSE_BEGIN, COLLAPSE_END)
    print(screen_table(results))


if __name__ == "__main__":
    main()
