"""
Offline GCSL variants on OGBench (Park et al., ICLR 2025) datasets, with OGBench's evaluation protocol, next to
OGBench's published numbers (:data:`PUBLISHED`: GCBC, GCIVL, GCIQL, QRL, CRL and HIQL).

Protocol. Each run (dataset, variant, seed) builds the variant on ``make_ogbench_env(<dataset>)`` (goal = OGBench's
goal observation, see ``sb3_gcsl.envs.ogbench``), puts the whole dataset into its replay buffer
(``add_demonstrations``; ``buffer_size`` = the dataset's transitions, at least one episode of the env's time limit),
and trains ``train_offline`` for ``--gradient-steps`` at ``--batch-size``. At each of ``--eval-at`` gradient steps
(those below ``--gradient-steps``) and at the last one it is evaluated with OGBench's protocol (``evaluate_ogbench``:
OGBench's 5 evaluation tasks, greedy actions, success = OGBench's ``info["success"]`` at the episode's last step,
overall = the mean of the tasks' rates): ``--eval-episodes`` episodes per task at the last step (50, as OGBench),
``--curve-episodes`` at the earlier ones (10: a cheaper learning curve) unless they are at ``--precise-from`` steps or
later. Evaluation goals are the same for every
variant and checkpoint of a seed (NumPy and the env seeded with ``EVAL_SEED_OFFSET + seed``).

Variants (:data:`VARIANTS`):

- ``gcsl-paper``: the paper's time-invariant policy pi(a | s, g) over 3 bins per action dimension
  (``horizon_conditioned=False``), GCSL's defaults otherwise ([400, 300] MLP, Adam 5e-4);
- ``gaussian-512``: a Gaussian over continuous actions (``action_head="gaussian"``), time-invariant, [512, 512, 512]
  MLP, Adam 3e-4: OGBench's GCBC's sizes, with GCSL's ReLU, learned std, PyTorch's init and uniform (t, t + h) pairs
  (``ogbench-gcbc`` below is the exact one);
- ``time-varying``: GCSL's (online) defaults, the horizon-conditioned pi(a | s, g, h) with ``max_horizon`` = the env's time
  limit (1,000 steps for the point mazes, 200 for ``cube-single``, whose dataset episodes are 1,000 steps long:
  relabeled horizons there exceed what evaluation commands), 3 bins;
- ``time-varying-5bins``: the same over 5 bins;
- ``relabel-discount``: ``time-varying`` with each relabeled tuple weighted ``0.99 ** h``
  (``replay_buffer_kwargs=dict(relabel_discount=0.99)``, WGCSL's discounted relabeling weight alone);
- ``wgcsl``: ``sb3_gcsl.WGCSL`` with its defaults (the reward of reaching a goal from the env's ``compute_reward``,
  OGBench's success test).
- ``ogbench-gcbc``: OGBench's GCBC exactly (``sb3_gcsl.presets.get_preset("ogbench-gcbc")``: a constant std of 1,
  tanh-GELU, OGBench's init, input ``concat(observation, goal)``, goals drawn as "a state, then its future",
  ``goal_sampling="future"``); its batch size is ``--batch-size`` (OGBench's: 1,024);
- ``time-varying-5bins-future``: ``time-varying-5bins`` with OGBench's goal sampling (``goal_sampling="future"``);
- ``time-invariant-5bins``: 5 bins without the horizon input;
- ``time-varying-9bins``: ``time-varying`` over 9 bins;
- ``time-varying-9bins-future``: ``time-varying-9bins`` with OGBench's goal sampling;
- ``wgcsl-5bins``: ``wgcsl`` over 5 bins;
- ``time-varying-5bins-ema``: ``time-varying-5bins`` acting with the moving average of its weights
  (``ema_decay=0.999``); its trained weights are those of ``time-varying-5bins`` on the same seed and evaluation steps;
- ``time-varying-9bins-future-ema``: the same for ``time-varying-9bins-future``: the offline defaults
  (``GCSL.from_demonstrations``'s arguments, ``sb3_gcsl.common.offline.OFFLINE_DEFAULTS``);
- ``time-varying-9bins-future-ema-mean``: the offline defaults acting with the expected action under the
  categorical instead of its most likely bin (``deterministic_action="mean"``): the same training, so it evaluates
  the checkpoints of ``time-varying-9bins-future-ema`` (:data:`TRAINED_AS`);
- ``time-varying-9bins-future-ema9998``: the offline defaults averaging the weights over about 5,000 steps instead
  of 1,000 (``ema_decay=0.9998``); the same training as ``time-varying-9bins-future-ema`` on a seed, other acting
  weights;
- ``time-varying-9bins-future-ema-decay``: the offline defaults with the learning rate decaying linearly from 5e-4 to
  0 over the run's ``--gradient-steps`` (``learning_rate=LinearSchedule(5e-4, 0.0, 1.0)``, SB3's schedule; the
  schedule runs over ``train_offline(total_gradient_steps=...)``, so the resumed segments follow one schedule);
- ``time-varying-5bins-sampled``: ``time-varying-5bins`` (the same training) evaluated with actions sampled from the
  policy instead of its most likely ones (:data:`SAMPLED_EVALUATION`);
- ``hgcsl``: ``sb3_gcsl.HGCSL`` with the offline defaults, subgoals 25 steps ahead from a mixture of 8 Gaussians
  conditioned on the remaining horizon; ``hgcsl-k10``, ``hgcsl-k50``: 10 and 50 steps; ``hgcsl-landmarks``: the high
  level a categorical over 512 landmarks; ``hgcsl-grid``: over a grid of 9 x 9 offsets; ``hgcsl-time-invariant``:
  a high level without the horizon;
- ``time-varying-9bins-future-h200``: ``time-varying-9bins-future`` commanding at most 200 steps when acting
  (``max_command_horizon=200``: the stitch datasets' episodes are 200 steps long, so no longer horizon is learnt).

The cut from OGBench's budget: OGBench trains GCBC for 1M gradient steps at batch 1,024 (a [512, 512, 512] MLP, Adam
3e-4); this script defaults to 50,000 steps at batch 256 (``--gradient-steps``, ``--batch-size``), what fits a 2-core
CPU (measured on one AMD EPYC core: about 7 ms per gradient step of ``gcsl-paper``, 9 ms of ``time-varying``, and
about 1 s per failed 1,000-step evaluation episode; about 15 CPU-minutes per point-maze run), so the published
numbers are a reference, not a like-for-like comparison.

Datasets (``--datasets``) are read from ``--data-dir`` (default ``logs/ogbench/data``, git-ignored) as
``<name>.npz`` (e.g. OGBench's downloads, ``ogbench.download_datasets``). A missing one is regenerated there with
OGBench's collection procedure (``sb3_gcsl.envs.ogbench.generate_dataset``, seed 0; a ``<name>.json`` beside it says
so) and the rows say ``regenerated=True``: the same procedure as OGBench's files, not the same random draws.
``--dataset-episodes N`` uses the first N episodes (and regenerates only N where the file is missing, or more where a
regenerated file holds fewer than asked); the rows record the number of episodes used.

Results: one row per run and evaluation step in ``--output`` (default ``benchmarks/results/ogbench.csv``): the
success rate of each task and ``overall``, the episodes per task, ``train_seconds`` (wall seconds of gradient steps
up to that step, over all sessions of the run; loading the data and evaluating are not counted), ``eval_seconds``,
the settings and the machine. Rows are merged into the file (under a lock, then an atomic rename) as soon as each
evaluation ends. At the end the last step's overall success is printed per (dataset, variant), mean +- std over
seeds, next to OGBench's GCBC (:data:`PUBLISHED`). Plot with ``benchmarks/offline/plot_ogbench.py``.

Resumable: each run trains in segments ending at the evaluation steps; after each one its model is saved to
``--log-dir``/``<run>/model_<steps>.zip`` (default ``logs/ogbench``; Adam's state included, the replay buffer not:
the dataset is added again on load) and its evaluation merged into the CSV. A rerun of the same command skips the
evaluations already in the CSV, loads the run's checkpoint of the next missing step (or the latest one before it)
and trains on from there; finished runs are neither trained nor evaluated again. NumPy's and torch's RNGs are seeded
with ``seed + steps`` at the start of each segment, so a resumed GCSL run trains the model an uninterrupted one does
(WGCSL's advantage queue is not saved and refills after a load). Another ``--batch-size`` or ``--dataset-episodes``
makes other runs; other evaluation settings (``--eval-episodes``) need another ``--output``.

Smoke test (a minute or two) and the benchmark::

    python -m benchmarks ogbench_offline --datasets pointmaze-medium-navigate-v0 --variants gcsl-paper time-varying \\
        --seeds 0 --dataset-episodes 20 --gradient-steps 1000 --eval-at 500 --eval-episodes 2 --curve-episodes 1 \\
        --log-dir logs/ogbench_smoke --output benchmarks/results/ogbench_smoke.csv
    python -m benchmarks ogbench_offline --seeds 0 1 2 --jobs 2
    python -m benchmarks plot_ogbench
"""

import argparse
import copy
import csv
import fcntl
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from stable_baselines3.common.utils import LinearSchedule

from benchmarks.common import (
    EVAL_EPISODES,
    EVAL_SEED_OFFSET,
    REPO,
    RESULTS_DIR,
    describe_machine,
    mean_std,
    merge_csv_rows,
    plan_summary,
    print_table,
    read_json,
    run_as_completed,
    write_json,
)
from sb3_gcsl import GCSL, HGCSL, WGCSL
from sb3_gcsl.common.offline import with_offline_defaults
from sb3_gcsl.common.validation import non_negative_int, positive_int
from sb3_gcsl.presets import get_preset

DATASETS = (
    "pointmaze-medium-navigate-v0",
    "pointmaze-large-navigate-v0",
    "pointmaze-medium-stitch-v0",
    "cube-single-play-v0",
)
# name -> (algorithm class, its keyword arguments besides policy, env, buffer_size, batch_size, seed and device)
VARIANTS: dict[str, tuple[type[GCSL], dict[str, Any]]] = {
    "gcsl-paper": (GCSL, dict(policy_kwargs=dict(horizon_conditioned=False))),
    "gaussian-512": (GCSL, get_preset("gaussian-512")),
    "time-varying": (GCSL, {}),
    "time-varying-5bins": (GCSL, dict(policy_kwargs=dict(n_bins=5))),
    "relabel-discount": (GCSL, dict(replay_buffer_kwargs=dict(relabel_discount=0.99))),
    "wgcsl": (WGCSL, {}),
    # OGBench's GCBC exactly (sb3_gcsl.presets), its batch size from --batch-size (1,024 in OGBench)
    "ogbench-gcbc": (GCSL, {key: value for key, value in get_preset("ogbench-gcbc").items() if key != "batch_size"}),
    "time-varying-5bins-future": (GCSL, dict(policy_kwargs=dict(n_bins=5), replay_buffer_kwargs=dict(goal_sampling="future"))),
    "time-invariant-5bins": (GCSL, dict(policy_kwargs=dict(n_bins=5, horizon_conditioned=False))),
    "time-varying-9bins": (GCSL, dict(policy_kwargs=dict(n_bins=9))),
    "time-varying-9bins-future": (GCSL, dict(policy_kwargs=dict(n_bins=9), replay_buffer_kwargs=dict(goal_sampling="future"))),
    "wgcsl-5bins": (WGCSL, dict(policy_kwargs=dict(n_bins=5))),
    "time-varying-5bins-ema": (GCSL, dict(policy_kwargs=dict(n_bins=5), ema_decay=0.999)),
    "time-varying-9bins-future-h200": (
        GCSL,
        dict(policy_kwargs=dict(n_bins=9, max_command_horizon=200), replay_buffer_kwargs=dict(goal_sampling="future")),
    ),
    "time-varying-5bins-sampled": (GCSL, dict(policy_kwargs=dict(n_bins=5))),
    "time-varying-9bins-future-ema": (
        GCSL,
        dict(policy_kwargs=dict(n_bins=9), replay_buffer_kwargs=dict(goal_sampling="future"), ema_decay=0.999),
    ),
    "time-varying-9bins-future-ema-mean": (
        GCSL,
        dict(
            policy_kwargs=dict(n_bins=9, deterministic_action="mean"),
            replay_buffer_kwargs=dict(goal_sampling="future"),
            ema_decay=0.999,
        ),
    ),
    "time-varying-9bins-future-ema9998": (
        GCSL,
        dict(policy_kwargs=dict(n_bins=9), replay_buffer_kwargs=dict(goal_sampling="future"), ema_decay=0.9998),
    ),
    "time-varying-9bins-future-ema-decay": (
        GCSL,
        dict(
            policy_kwargs=dict(n_bins=9),
            replay_buffer_kwargs=dict(goal_sampling="future"),
            ema_decay=0.999,
            learning_rate=LinearSchedule(5e-4, 0.0, 1.0),
        ),
    ),
}
# GCSL's variants weigh no sample by a value (advantage_weights=None would turn WGCSL's weights on, OGBench's time limits
# being long): as they were measured
VARIANTS = {
    name: (algorithm, {"advantage_weights": False, **kwargs} if algorithm is GCSL else kwargs)
    for name, (algorithm, kwargs) in VARIANTS.items()
}
VARIANTS.update(
    {
        # HGCSL (sb3_gcsl.HGCSL) with the offline defaults and subgoals 25 steps ahead (HIQL's), then 10 and 50
        f"hgcsl{suffix}": (HGCSL, {**with_offline_defaults({}), **settings})
        for suffix, settings in (
            ("", {}),
            ("-k10", dict(subgoal_steps=10)),
            ("-k50", dict(subgoal_steps=50)),
            ("-landmarks", dict(policy_kwargs=dict(n_bins=9, subgoal_head="landmarks"))),
            ("-grid", dict(policy_kwargs=dict(n_bins=9, subgoal_head="grid"))),
            ("-time-invariant", dict(policy_kwargs=dict(n_bins=9, horizon_conditioned=False))),
        )
    }
)
# HGCSL's variants (docs/hierarchical.md; docs/ogbench.md has the flat ones)
HGCSL_VARIANTS = tuple(name for name, (algorithm, _) in VARIANTS.items() if algorithm is HGCSL)
# The variants evaluated with actions sampled from the policy (the others with its most likely ones, as OGBench)
SAMPLED_EVALUATION = frozenset({"time-varying-5bins-sampled"})
# Variants that train exactly as another one and only act otherwise: they evaluate its checkpoints
TRAINED_AS = {"time-varying-9bins-future-ema-mean": "time-varying-9bins-future-ema"}
# The methods of OGBench's benchmark table, in its order
PUBLISHED_METHODS = ("GCBC", "GCIVL", "GCIQL", "QRL", "CRL", "HIQL")
# OGBench's published success rates (%) per dataset and method, as (mean, standard deviation over seeds), from
# PUBLISHED_SOURCE; a method is missing where no source read gives its number
PUBLISHED: dict[str, dict[str, tuple[float, float]]] = {
    "pointmaze-medium-navigate-v0": {
        "GCBC": (9.0, 6.0),
        "GCIVL": (63.0, 6.0),
        "GCIQL": (53.0, 8.0),
        "QRL": (82.0, 5.0),
        "CRL": (29.0, 7.0),
        "HIQL": (79.0, 5.0),
    },
    "pointmaze-large-navigate-v0": {
        "GCBC": (29.0, 6.0),
        "GCIVL": (45.0, 5.0),
        "GCIQL": (34.0, 3.0),
        "QRL": (86.0, 9.0),
        "CRL": (39.0, 7.0),
        "HIQL": (58.0, 5.0),
    },
    "pointmaze-medium-stitch-v0": {
        "GCBC": (23.0, 18.0),
        "GCIVL": (70.0, 14.0),
        "GCIQL": (21.0, 9.0),
        "QRL": (80.0, 12.0),
        "CRL": (0.0, 1.0),
        "HIQL": (74.0, 6.0),
    },
    "pointmaze-giant-navigate-v0": {
        "GCBC": (1.0, 2.0),
        "GCIVL": (0.0, 0.0),
        "GCIQL": (0.0, 0.0),
        "QRL": (68.0, 7.0),
        "CRL": (27.0, 10.0),
        "HIQL": (46.0, 9.0),
    },
    "cube-single-play-v0": {
        "GCBC": (6.0, 2.0),
        "GCIVL": (53.0, 4.0),
        "GCIQL": (68.0, 6.0),
        "QRL": (5.0, 1.0),
        "CRL": (19.0, 2.0),
        # HIQL: not found in a source that could be named (one table quoting it mixes in other papers' numbers)
    },
}
# OGBench's GCBC alone (the plot's dashed line)
PUBLISHED_GCBC: dict[str, tuple[float, float]] = {dataset: methods["GCBC"] for dataset, methods in PUBLISHED.items()}
PUBLISHED_SOURCE = (
    "OGBench (Park et al., ICLR 2025, arXiv:2410.20092), Table 2 (state-based): 1M gradient steps at batch 1024, "
    "overall success (%) over OGBench's 5 evaluation tasks, mean ± std over 8 seeds. Read in copies of that table "
    "(the paper itself was not readable here): the pointmaze rows in github.com/4rfvedc/nycu-rl-final page.md "
    "('Results', OGBench's baseline columns) and, for both navigate rows and cube-single-play (GCBC to CRL), "
    "Table 1 of Zhou, Dong & Kao, 'An Informational Curse of Horizon in Goal-Conditioned Policy Learning' (numbers "
    "reported in Park et al. 2024); pointmaze-giant-navigate from Table 1 of SAW (Zhou & Kao, arXiv:2505.14975), "
    "which copies the same table; cube-single-play HIQL not found"
)


def published_cell(dataset: str, method: str) -> str:
    """
    :param dataset: a dataset name
    :param method: one of :data:`PUBLISHED_METHODS`
    :return: OGBench's published success (%) of ``method`` on ``dataset``, ``mean ± std`` (``-`` where not found)
    """
    published = PUBLISHED.get(dataset, {}).get(method)
    if published is None:
        return "-"
    mean, std = published
    return f"{mean:.0f} ± {std:.0f}"


N_TASKS = 5  # OGBench's evaluation tasks per env (every dataset of DATASETS)
TASK_COLUMNS = tuple(f"task{task}" for task in range(1, N_TASKS + 1))
# One row per run and evaluation step, identified by ROW_KEY
ROW_KEY = ("dataset", "dataset_episodes", "variant", "seed", "batch_size", "gradient_steps")
COLUMNS = (
    *ROW_KEY, "overall", *TASK_COLUMNS, "eval_episodes", "train_seconds", "eval_seconds", "algorithm",
    "learning_rate", "settings", "transitions", "regenerated", "machine",
)  # fmt: skip
LOG_ROOT = REPO / "logs" / "ogbench"
DATA_SEED = 0  # seed of generate_dataset for regenerated datasets


@dataclass(frozen=True)
class Dataset:
    """
    An OGBench dataset as the runs use it.

    :param name: the dataset name, e.g. ``pointmaze-medium-navigate-v0``
    :param path: its ``.npz`` file
    :param episodes: number of episodes the runs use (the file's first ones)
    :param transitions: their number of transitions
    :param regenerated: whether the file was written by ``generate_dataset`` (not OGBench's download)
    """

    name: str
    path: Path
    episodes: int
    transitions: int
    regenerated: bool


@dataclass(frozen=True)
class Run:
    """
    One training run of the benchmark.

    :param dataset: the dataset
    :param variant: a key of :data:`VARIANTS`
    :param seed: random seed of the model (and of its evaluation goals)
    :param batch_size: minibatch size of each gradient step
    """

    dataset: Dataset
    variant: str
    seed: int
    batch_size: int

    @property
    def name(self) -> str:
        """
        :return: the run's folder name: every setting that changes its training (a variant that only acts otherwise
            shares the checkpoints of the variant it trains as, :data:`TRAINED_AS`)
        """
        trained = TRAINED_AS.get(self.variant, self.variant)
        return f"{self.dataset.name}_{trained}_seed{self.seed}_batch{self.batch_size}_episodes{self.dataset.episodes}"

    def key(self, steps: int) -> tuple[str, ...]:
        """:return: the :data:`ROW_KEY` of the run's row at ``steps`` gradient steps, as strings (as the CSV reads)"""
        values = (self.dataset.name, self.dataset.episodes, self.variant, self.seed, self.batch_size, steps)
        return tuple(str(value) for value in values)


# ----------------------------------------------------------------------------------------------------------------------
# The CSV


def read_rows(path: Path) -> list[dict[str, str]]:
    """
    :param path: a results CSV
    :return: its rows (none if the file is missing)
    """
    if not path.is_file():
        return []
    with open(path, newline="") as file:
        return list(csv.DictReader(file))


def row_key(row: dict[str, Any]) -> tuple[str, ...]:
    """:return: the row's :data:`ROW_KEY` values as strings"""
    return tuple(str(row.get(column, "")) for column in ROW_KEY)


def _row_order(row: dict[str, Any]) -> tuple[Any, ...]:
    dataset, variant = str(row["dataset"]), str(row["variant"])
    return (
        DATASETS.index(dataset) if dataset in DATASETS else len(DATASETS),
        dataset,
        list(VARIANTS).index(variant) if variant in VARIANTS else len(VARIANTS),
        variant,
        *(int(row[column]) for column in ("dataset_episodes", "seed", "batch_size", "gradient_steps")),
    )


def merge_rows(rows: Sequence[dict[str, Any]], path: Path) -> int:
    """
    Add the rows that ``path`` does not have yet (by :data:`ROW_KEY`; the file's rows stay as they are), sorted, under
    a lock (parallel runs merge into the same file) and through a temporary file renamed over ``path``.

    :param rows: result rows
    :param path: the CSV file (created if missing)
    :return: the number of rows added
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(f".{path.name}.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        return merge_csv_rows(rows, path, read_rows, row_key, _row_order, COLUMNS)


def done_steps(rows: Iterable[dict[str, str]], run: Run) -> set[int]:
    """
    :param rows: the rows of the CSV
    :param run: a run
    :return: the gradient steps at which the CSV holds the run's evaluation
    """
    prefix = run.key(0)[:-1]
    return {int(row["gradient_steps"]) for row in rows if row_key(row)[:-1] == prefix}


# ----------------------------------------------------------------------------------------------------------------------
# Datasets


def prepare_dataset(name: str, data_dir: Path, episodes: int | None) -> Dataset:
    """
    Find a dataset in ``data_dir`` (``<name>.npz``), regenerating it there if it is missing, and count what the runs
    will use.

    :param name: the dataset name
    :param data_dir: the datasets' folder
    :param episodes: the first episodes to use (None: all of the file; a missing file gets OGBench's number)
    :return: the dataset
    """
    from sb3_gcsl.envs.ogbench import dataset_recipe, generate_dataset, load_ogbench_dataset

    path = data_dir / f"{name}.npz"
    info_path = path.with_suffix(".json")
    info = read_json(info_path) if path.is_file() else None
    wanted = dataset_recipe(name).num_episodes if episodes is None else episodes
    if not path.is_file() or (info is not None and info["episodes"] < wanted):
        print(
            f"{name}: {path} is missing or a regeneration with fewer than {wanted} episodes; regenerating it with "
            f"OGBench's procedure (sb3_gcsl.envs.ogbench.generate_dataset, {wanted} episodes, seed {DATA_SEED}): not "
            "OGBench's download",
            flush=True,
        )
        start = time.perf_counter()
        data_dir.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{name}.tmp.npz")
        generate_dataset(name, tmp, num_episodes=wanted, seed=DATA_SEED, verbose=1)
        info = {"generator": "sb3_gcsl.envs.ogbench.generate_dataset", "episodes": wanted, "seed": DATA_SEED}
        write_json(info, info_path)
        os.replace(tmp, path)
        print(f"{name}: wrote {path} in {time.perf_counter() - start:.0f} s", flush=True)
    loaded = load_ogbench_dataset(path, max_episodes=episodes)
    if episodes is not None and len(loaded) < episodes:
        raise SystemExit(
            f"{path} holds {len(loaded)} episodes, fewer than --dataset-episodes {episodes}: use another --data-dir, "
            "or delete the file to regenerate it"
        )
    transitions = sum(len(episode["actions"]) for episode in loaded)
    return Dataset(name, path, len(loaded), transitions, info is not None)


# ----------------------------------------------------------------------------------------------------------------------
# One run


def evaluation_steps(gradient_steps: int, eval_at: Sequence[int]) -> list[int]:
    """:return: the steps of ``eval_at`` below ``gradient_steps``, and ``gradient_steps``, in order"""
    return sorted({step for step in eval_at if 0 < step < gradient_steps} | {gradient_steps})


def checkpoint_path(folder: Path, steps: int) -> Path:
    """:return: the model of a run folder after ``steps`` gradient steps (``<folder>/model_<steps>.zip``)"""
    return folder / f"model_{steps}.zip"


def saved_checkpoints(folder: Path) -> dict[int, Path]:
    """:return: the complete checkpoints of a run folder (the ``.zip`` and its ``.json``) by gradient steps"""
    found = {}
    for path in folder.glob("model_*.zip"):
        steps = path.stem.removeprefix("model_")
        if steps.isdigit() and path.with_suffix(".json").is_file():
            found[int(steps)] = path
    return found


def train_and_evaluate(run: Run, args: argparse.Namespace) -> list[dict[str, Any]]:
    """
    Train and evaluate one run, resumably: evaluations already in ``args.output`` are skipped, and training goes on
    from the run's checkpoints in ``args.log_dir``. Each evaluation's row is merged into the CSV as soon as it ends.

    :param run: the run
    :param args: the command line
    :return: the rows added
    """
    import torch as th

    from sb3_gcsl.envs.ogbench import evaluate_ogbench, load_ogbench_dataset, make_ogbench_env

    th.set_num_threads(1)
    algorithm, kwargs = VARIANTS[run.variant]
    folder = args.log_dir / run.name
    targets = evaluation_steps(args.gradient_steps, args.eval_at)
    done = done_steps(read_rows(args.output), run)
    todo = [steps for steps in targets if steps not in done]
    if not todo:
        return []
    folder.mkdir(parents=True, exist_ok=True)
    env = make_ogbench_env(run.dataset.name)
    episodes: list[dict[str, Any]] | None = None
    model: GCSL | None = None
    with_data = False  # whether the model's replay buffer holds the dataset
    at, train_seconds = 0, 0.0
    label = f"{run.dataset.name} {run.variant} seed {run.seed}"
    machine = describe_machine()
    rows = []

    def add_data(model: GCSL) -> None:
        nonlocal episodes, with_data
        if episodes is None:
            episodes = load_ogbench_dataset(run.dataset.path, env=env, max_episodes=run.dataset.episodes)
        model.add_demonstrations(episodes)
        with_data = True

    def load(path: Path, steps: int) -> GCSL:
        nonlocal at, train_seconds, with_data
        loaded = algorithm.load(path, env=env, device="cpu")
        acting = kwargs.get("policy_kwargs", {}).get("deterministic_action", "mode")  # a TRAINED_AS checkpoint's
        for policy in (loaded.policy, loaded.ema_policy):
            if policy is not None:
                policy.deterministic_action = acting
        at, train_seconds, with_data = steps, read_json(path.with_suffix(".json"))["train_seconds"], False
        print(f"{label}: loaded {path.relative_to(args.log_dir)}", flush=True)
        return loaded

    for target in todo:
        checkpoints = saved_checkpoints(folder)
        if target in checkpoints:  # trained before, not evaluated
            model = load(checkpoints[target], target)
        else:
            if model is None:  # else the model of the previous step, in memory
                earlier = [steps for steps in checkpoints if steps < target]
                if earlier:
                    model = load(checkpoints[max(earlier)], max(earlier))
                else:
                    buffer_size = max(run.dataset.transitions, env.spec.max_episode_steps)
                    model = algorithm(
                        "MultiInputPolicy", env, buffer_size=buffer_size, batch_size=run.batch_size, seed=run.seed,
                        device="cpu", **copy.deepcopy(kwargs),
                    )  # fmt: skip
                    at, train_seconds, with_data = 0, 0.0, False
            if not with_data:
                add_data(model)
            model.set_random_seed(run.seed + at)  # the same segment from a checkpoint or in one go
            start = time.perf_counter()
            model.train_offline(target - at, log_interval=0, total_gradient_steps=args.gradient_steps)
            train_seconds += time.perf_counter() - start
            at = target
            path = checkpoint_path(folder, target)
            tmp = path.with_name(f".{path.stem}.tmp.zip")
            model.save(tmp)
            os.replace(tmp, path)
            write_json({"train_seconds": train_seconds}, path.with_suffix(".json"))
        precise = target == targets[-1] or (args.precise_from is not None and target >= args.precise_from)
        n_episodes = args.eval_episodes if precise else args.curve_episodes
        start = time.perf_counter()
        result = evaluate_ogbench(
            model,
            run.dataset.name,
            episodes_per_task=n_episodes,
            seed=EVAL_SEED_OFFSET + run.seed,
            deterministic=run.variant not in SAMPLED_EVALUATION,
        )
        row = dict(zip(ROW_KEY, run.key(target), strict=True))
        row.update({name: round(value, 4) for name, value in result.items()})
        row.update(
            eval_episodes=n_episodes,
            train_seconds=round(train_seconds, 1),
            eval_seconds=round(time.perf_counter() - start, 1),
            algorithm=algorithm.__name__,
            learning_rate=model.learning_rate,
            settings=repr(kwargs),
            transitions=run.dataset.transitions,
            regenerated=run.dataset.regenerated,
            machine=machine,
        )
        merge_rows([row], args.output)
        rows.append(row)
        print(
            f"{label} step {target}: overall {result['overall']:.2f} ({n_episodes} episodes per task; "
            f"train {train_seconds:.0f} s, eval {row['eval_seconds']:.0f} s)",
            flush=True,
        )
    env.close()
    return rows


# ----------------------------------------------------------------------------------------------------------------------
# The command line


def summary_rows(rows: list[dict[str, str]], runs: Sequence[Run], gradient_steps: int) -> list[dict[str, Any]]:
    """
    :param rows: the rows of the CSV
    :param runs: the planned runs
    :param gradient_steps: the step whose evaluations are summarised
    :return: per (dataset, variant) of ``runs``, the overall success (%) at ``gradient_steps``, mean +- std over the
        seeds of ``runs`` that reached it, next to OGBench's GCBC
    """
    found: dict[tuple[str, str], list[float]] = {}
    for planned in runs:
        cell = found.setdefault((planned.dataset.name, planned.variant), [])
        key = planned.key(gradient_steps)
        cell.extend(100 * float(row["overall"]) for row in rows if row_key(row) == key)
    table = []
    for (dataset, variant), values in found.items():
        table.append(
            {
                "dataset": dataset,
                "variant": variant,
                "seeds": len(values),
                "steps": gradient_steps,
                "overall success (%)": mean_std(values, 1) if values else "-",
                "OGBench GCBC (%)": published_cell(dataset, "GCBC"),
            }
        )
    return table


def add_run_arguments(parser: argparse.ArgumentParser) -> None:
    """
    Add the options that select trained runs of this benchmark by their checkpoints, for the diagnostics that read
    them: ``--datasets``, ``--seeds``, ``--batch-size``, ``--dataset-episodes``, ``--data-dir`` and ``--log-dir``.

    :param parser: a diagnostic's parser
    """
    parser.add_argument("--datasets", nargs="+", required=True)
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0])
    parser.add_argument("--batch-size", type=positive_int, default=256, help="the runs' batch size")
    parser.add_argument("--dataset-episodes", type=positive_int, default=1000, help="as the runs'")
    parser.add_argument("--data-dir", type=Path, default=LOG_ROOT / "data")
    parser.add_argument("--log-dir", type=Path, default=LOG_ROOT)


def parse_args(argv: Sequence[str] | None = None) -> argparse.Namespace:
    """:return: the command line's arguments"""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--datasets", nargs="+", default=list(DATASETS), help="OGBench dataset names")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0, 1, 2])
    parser.add_argument("--gradient-steps", type=positive_int, default=50_000, help="per run (OGBench: 1M)")
    parser.add_argument("--batch-size", type=positive_int, default=256, help="(OGBench: 1024)")
    parser.add_argument("--eval-at", nargs="+", type=positive_int, default=[10_000, 25_000, 50_000], help="evaluation steps")
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES, help="per task, at the last step")
    parser.add_argument("--curve-episodes", type=positive_int, default=10, help="per task, at the earlier steps")
    parser.add_argument("--precise-from", type=positive_int, help="evaluate with --eval-episodes from this step on")
    parser.add_argument("--dataset-episodes", type=positive_int, help="use the first N episodes (default: all)")
    parser.add_argument("--data-dir", type=Path, default=LOG_ROOT / "data", help="the datasets (<name>.npz)")
    parser.add_argument("--log-dir", type=Path, default=LOG_ROOT, help="the runs' checkpoints")
    parser.add_argument("--jobs", type=positive_int, default=1, help="runs at a time (one process and torch thread each)")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "ogbench.csv")
    return parser.parse_args(argv)


def main(argv: Sequence[str] | None = None) -> None:
    """
    Run the benchmark (see the module docstring).

    :param argv: the arguments (None: the command line's)
    """
    args = parse_args(argv)
    datasets = [prepare_dataset(name, args.data_dir, args.dataset_episodes) for name in args.datasets]
    runs = [
        Run(dataset, variant, seed, args.batch_size)
        for seed in args.seeds
        for dataset in datasets
        for variant in args.variants
    ]
    targets = evaluation_steps(args.gradient_steps, args.eval_at)
    existing = read_rows(args.output)
    todo = [planned for planned in runs if not set(targets) <= done_steps(existing, planned)]
    print(
        f"OGBench offline on {describe_machine()}: {args.gradient_steps} gradient steps at batch {args.batch_size}, "
        f"evaluations at {targets}, seeds {args.seeds}; {plan_summary(len(todo), len(runs) - len(todo), args.output)}",
        flush=True,
    )
    if args.jobs == 1:
        results: Iterable[list[dict[str, Any]]] = (train_and_evaluate(planned, args) for planned in todo)
    else:
        results = run_as_completed(train_and_evaluate, [(planned, args) for planned in todo], args.jobs)
    for rows in results:
        if rows:
            last = rows[-1]
            print(f"{last['dataset']} {last['variant']} seed {last['seed']}: done, overall {last['overall']:.2f}", flush=True)

    print_table(
        summary_rows(read_rows(args.output), runs, args.gradient_steps),
        ["dataset", "variant", "seeds", "steps", "overall success (%)", "OGBench GCBC (%)"],
    )
    print(f"OGBench: {PUBLISHED_SOURCE}")
    print(f"Wrote {args.output}")


if __name__ == "__main__":
    main()
