"""
The paper's Figure 3: GCSL against TD3-HER and TRPO on the state-based tasks, trained through the RL Zoo.

The rows (``--algos``), each a hyperparameter file ``zoo_hyperparams/NAME.yml`` for a zoo algorithm:

- ``gcsl``: GCSL (``--algo gcsl``);
- ``td3``: "TD3-HER (paper)", TD3 with the paper's relabeling and reward (``sb3_gcsl.baselines.PaperHerReplayBuffer``,
  Appendix A.2);
- ``td3_sb3her``: "TD3 + SB3 HER", TD3 with SB3's own ``HerReplayBuffer`` (``--algo td3``), what SB3 users run;
- ``trpo``: TRPO (sb3-contrib) on the paper's indicator reward.

The other rows of :data:`METHODS` are variants of these for docs/robotics.md, and the ``screen_*`` rows are the
candidates for the library's defaults (the ``recipe-screen`` suite): each on gcsl.yml's entry with the default
``policy_kwargs``, so that the paper's tasks also get the library's defaults there.

Every (row, env) pair with an entry in the row's file (GCSL also has GoalLunarLander-v0, with discrete actions, which
TD3 cannot take) is trained for each seed with the training a user gets from::

    python -m rl_zoo3.train --algo ALGO --env ENV --gym-packages sb3_gcsl.envs -conf zoo_hyperparams/NAME.yml \\
        --seed S -n TIMESTEPS --save-freq EVAL_FREQ --eval-freq -1 --num-threads 1 -f LOG_FOLDER/NAME_ENV_seedS_nTIMESTEPS \\
        [-params random_exploration_steps:R learning_starts:L]

run through ``benchmarks/resumable_train.py`` (rl_zoo3's own ``train()``, made resumable): the model is saved every
``EVAL_FREQ`` steps (default 10,000, as the paper's curves), and a resume point (model and replay buffer) as often.
Each checkpoint (and the final model, when the budget is not a multiple of ``EVAL_FREQ``) is then evaluated with the
paper's protocol (``common.evaluate_checkpoint``, i.e. :func:`sb3_gcsl.common.evaluation.evaluate_goal_policy`): 50
greedy episodes, distance to the goal at the last step and success. The zoo's own ``EvalCallback`` records episode
returns, not the final distance, and is switched off. ``wall_seconds`` is the training time up to the checkpoint,
over all the segments of an interrupted run (zoo start-up included, evaluation excluded), ``cpu_seconds`` the training
process's CPU time over the same span (empty in rows of runs made before it was recorded).

Stopping and rerunning: a run stopped at any point (Ctrl-C, SIGKILL of the process group, a lost machine) resumes from
its last resume point when the same command is rerun, and ends with the same number of steps; finished runs (their
evaluations are in ``LOG_FOLDER/.../evaluations.json``, or all their evaluations are rows of ``summary.csv``, as in a
fresh checkout whose git-ignored log folder is gone) are neither trained nor evaluated again. ``summary.csv`` only
gains rows: each finished run's rows are merged into it (one row per algo, env, seed, budget and evaluation step; rows
already there are kept as they are), and the file is replaced atomically. Two commands may share runs: the second
waits for a run the first is training (a lock per run folder), then takes its rows; ``--first-seed`` splits the seeds
between commands::

    python -m benchmarks figure3 --seeds 2 --algos td3 --envs GoalFourRooms-v0                 # seeds 0 and 1
    python -m benchmarks figure3 --seeds 1 --first-seed 2 --algos td3 --envs GoalFourRooms-v0  # seed 2, meanwhile

Where the runs go: a local process pool (``--jobs`` runs at a time, one thread each), or a Ray cluster
(``--ray-address``; ``pip install "sb3-gcsl[cluster]"``): every run is one Ray task of one CPU, and the results come
back to this process, which writes ``summary.csv``. Every node needs the same Python environment and this checkout at
the same path; ``--log-folder`` must be on storage all nodes share for a run to resume on another node.

Budgets: without ``--timesteps`` each run uses the hyperparameter file's ``n_timesteps`` (the paper's 2e5 steps, 1e6
for pushing). A smaller ``--timesteps`` also scales the warm-up settings, which would otherwise take the whole budget:
``random_exploration_steps = min(file value, timesteps // 10)`` (GCSL's uniformly random first steps, 10,000 in the
file) and ``learning_starts = min(file value, timesteps // 20)`` (GCSL and TD3, 1,000 in the file), passed as
``-params`` overrides. Smoke test, the 15,000-step run of ``docs/RESULTS.md``, and the paper's budgets::

    python -m benchmarks figure3 --seeds 1 --timesteps 2000 --eval-freq 1000 --log-folder logs/figure3_smoke
    python -m benchmarks figure3 --seeds 3 --timesteps 15000 --eval-freq 2500 --jobs 2
    python -m benchmarks figure3 --seeds 3 --jobs 2

The files' gymnasium-robotics entries (FetchReach-v4, FetchPush-v4, PointMaze_UMaze-v3, PointMaze_Medium-v3) train the
same way when ``--envs`` names them (the zoo then also imports ``gymnasium_robotics``); their rows go to the same
``summary.csv`` and stay out of the Figure 3 plot::

    python -m benchmarks figure3 --seeds 1 --algos gcsl td3_sb3her --envs PointMaze_UMaze-v3 FetchPush-v4
"""

import argparse
import csv
import fcntl
import time
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from benchmarks.common import (
    EVAL_EPISODES,
    REPO,
    RESULTS_DIR,
    describe_machine,
    evaluate_checkpoint,
    load_hyperparams,
    merge_csv_rows,
    read_json,
    run_zoo,
    warmup_overrides,
    write_json,
    zoo_train_command,
)
from sb3_gcsl.common.validation import non_negative_int, positive_int


@dataclass(frozen=True)
class Method:
    """
    One row of Figure 3.

    :param name: the row's ``algo`` in ``summary.csv``, and its hyperparameter file ``zoo_hyperparams/<name>.yml``
        unless ``conf`` names another
    :param algo: zoo algorithm (``--algo``)
    :param label: the row's name in plots and tables
    :param conf: the hyperparameter file's name, when it is not ``name`` (a variant of another row)
    :param params: ``-params`` overrides of the file that make the variant, as ``(name, value)``
    :param evaluates: the row whose runs this row evaluates in its own way, training nothing of its own (its
        ``algo``, ``conf`` and ``params`` are then those of that row)
    :param deterministic: evaluate with the most likely actions (the paper's protocol) instead of sampled ones
    """

    name: str
    algo: str
    label: str
    conf: str | None = None
    params: tuple[tuple[str, str], ...] = ()
    evaluates: str | None = None
    deterministic: bool = True

    @property
    def hyperparams_file(self) -> str:
        """The hyperparameter file's name in ``zoo_hyperparams/``, without ``.yml``."""
        return self.conf or self.name


DISCOUNT_KWARGS = "dict(relabel_discount=0.99)"
# GCSL's rows weigh no sample by a value, as they were measured (GCSL's default turns WGCSL's weights on where the time
# limit exceeds 100 steps: on the point mazes)
NO_WEIGHTS = (("advantage_weights", "False"),)
GAUSSIAN_KWARGS = "dict(action_head='gaussian')"
# Training after each episode with one gradient step per env step collected (GCSL's defaults), or every 2 env steps
# with one gradient step
EVERY_STEP = (("train_freq", "None"), ("gradient_steps", "-1"))
HALF_UPDATES = (("train_freq", "2"), ("gradient_steps", "1"))
METHODS = {
    method.name: replace(method, params=(*method.params, *NO_WEIGHTS))
    if method.algo == "gcsl" and not method.evaluates and method.name != "gcsl_defaults"
    else method
    for method in (
        Method("gcsl", "gcsl", "GCSL"),
        Method("td3", "td3", "TD3-HER (paper)"),
        Method("td3_sb3her", "td3", "TD3 + SB3 HER"),
        # gcsl.yml's entry as it is: on the gymnasium-robotics tasks the library's defaults (on the mazes WGCSL's weights)
        Method("gcsl_defaults", "gcsl", "GCSL's defaults", "gcsl"),
        Method("trpo", "trpo", "TRPO"),
        Method("sac_sb3her", "sac", "SAC + SB3 HER"),
        # Candidate changes for the gymnasium-robotics tasks, measured against the defaults (docs/robotics.md)
        Method("gcsl_5bins", "gcsl", "GCSL, 5 bins", conf="gcsl", params=(("policy_kwargs", "dict(n_bins=5)"),)),
        # data collected with the most likely action, as the authors' code collects (the policy evaluated acts so too)
        Method("gcsl_argmax", "gcsl", "GCSL, argmax collection", conf="gcsl", params=(("exploration_alpha", "float('inf')"),)),
        # continuous actions: a Gaussian over the Box actions, its mean when greedy
        Method("gcsl_gaussian", "gcsl", "GCSL, Gaussian head", "gcsl", (("policy_kwargs", GAUSSIAN_KWARGS),)),
        # WGCSL's weights on the library's defaults (zoo_hyperparams/wgcsl.yml), and its discounted relabeling alone
        # (one gradient step per env step, as GCSL's defaults: wgcsl.yml's PointMaze_UMaze-v3 entry had it when these
        # rows ran, and now has half as many, the wgcsl_half row)
        Method("wgcsl", "wgcsl", "WGCSL", "wgcsl", EVERY_STEP),
        Method("gcsl_discount", "gcsl", "GCSL, relabel_discount", "gcsl", (("replay_buffer_kwargs", DISCOUNT_KWARGS),)),
        Method("wgcsl_gaussian", "wgcsl", "WGCSL, Gaussian head", "wgcsl", (("policy_kwargs", GAUSSIAN_KWARGS), *EVERY_STEP)),
        # half the gradient steps, one per 2 env steps (WGCSL's value network trains beside the policy)
        Method("wgcsl_half", "wgcsl", "WGCSL, 1 gradient step per 2 env steps", "wgcsl", HALF_UPDATES),
        # the runs of the defaults, evaluated with actions sampled from the policy (what it was trained to imitate)
        Method("gcsl_sampled", "gcsl", "GCSL, sampled actions at evaluation", evaluates="gcsl", deterministic=False),
        # Candidates for the defaults (the recipe screen), each on the library's defaults on every env (gcsl.yml's
        # entries with the default policy_kwargs, also where the entry is the paper's), WGCSL with half the updates
        Method("screen_gcsl", "gcsl", "defaults", "gcsl", (("policy_kwargs", "dict()"),)),
        Method("screen_gcsl_sampled", "gcsl", "defaults, sampled evaluation", evaluates="screen_gcsl", deterministic=False),
        Method("screen_gcsl_5bins", "gcsl", "5 bins", "gcsl", (("policy_kwargs", "dict(n_bins=5)"),)),
        Method(
            "screen_gcsl_5bins_future",
            "gcsl",
            "5 bins, state-then-future goals",
            "gcsl",
            (("policy_kwargs", "dict(n_bins=5)"), ("replay_buffer_kwargs", "dict(goal_sampling='future')")),
        ),
        Method("screen_gcsl_9bins", "gcsl", "9 bins", "gcsl", (("policy_kwargs", "dict(n_bins=9)"),)),
        # The defaults acting with the moving average of their weights (trained as screen_gcsl's)
        Method("screen_gcsl_ema", "gcsl", "moving average", "gcsl", (("policy_kwargs", "dict()"), ("ema_decay", "0.999"))),
        Method(
            "screen_gcsl_9bins_future",
            "gcsl",
            "9 bins, state-then-future goals",
            "gcsl",
            (("policy_kwargs", "dict(n_bins=9)"), ("replay_buffer_kwargs", "dict(goal_sampling='future')")),
        ),
        Method("screen_wgcsl", "wgcsl", "WGCSL weights", "gcsl", (("policy_kwargs", "dict()"), *HALF_UPDATES)),
        Method(
            "screen_wgcsl_sampled", "wgcsl", "WGCSL weights, sampled evaluation", evaluates="screen_wgcsl", deterministic=False
        ),
        # WGCSL's discounted relabeling weight alone (gamma^h, gamma = 1 - 1/T; its advantage weight and filter off),
        # with GCSL's update schedule: the policy's loss is GCSL's with replay_buffer_kwargs=dict(relabel_discount=gamma)
        Method(
            "screen_gcsl_discount",
            "wgcsl",
            "discounted relabeling",
            "gcsl",
            (("policy_kwargs", "dict()"), ("advantage_beta", "0.0"), ("best_advantage_percentile", "0.0"), *EVERY_STEP),
        ),
        # The same weight in GCSL itself, with no value network (the recipe suite's finalist)
        Method(
            "screen_gcsl_discount_auto",
            "gcsl",
            "discounted relabeling (GCSL)",
            "gcsl",
            (("policy_kwargs", "dict()"), ("replay_buffer_kwargs", "dict(relabel_discount='auto')")),
        ),
        Method(
            "screen_wgcsl_5bins",
            "wgcsl",
            "WGCSL weights, 5 bins",
            "gcsl",
            (("policy_kwargs", "dict(n_bins=5)"), *HALF_UPDATES),
        ),
    )
}
ALGOS = tuple(METHODS)
# The rows of Figure 3, run when --algos is not given
FIGURE3_ALGOS = ("gcsl", "td3", "td3_sb3her", "trpo")
ENVS = ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLanderContinuous-v0", "GoalLunarLander-v0")
# The gymnasium-robotics entries of the files, trained the same way when named in --envs (not part of Figure 3's plot)
ROBOTICS_ENVS = ("FetchReach-v4", "FetchPush-v4", "PointMaze_UMaze-v3", "PointMaze_Medium-v3")
DEFAULT_EVAL_FREQ = 10_000  # as the paper's curves
# machine: the CPU model and core count of the machine that trained and evaluated the run (empty in rows from before
# the column was added)
SUMMARY_COLUMNS = (
    "algo", "env", "seed", "budget", "timesteps", "success_rate", "final_distance", "wall_seconds", "cpu_seconds",
    "machine",
)  # fmt: skip
# One summary row per evaluation of a run
ROW_KEY = ("algo", "env", "seed", "budget", "timesteps")
# Files of a run's folder: its settings, the runner's state folder, the evaluations of a finished run
SETTINGS_FILE, STATE_DIR, EVALUATIONS_FILE = "run.json", "run_state", "evaluations.json"


@dataclass(frozen=True)
class Run:
    """
    One training run of the benchmark.

    :param algo: the row's name (a key of :data:`METHODS`)
    :param env_id: environment id
    :param seed: random seed
    :param timesteps: training budget
    :param overrides: ``-params`` overrides of the hyperparameter file
    """

    algo: str
    env_id: str
    seed: int
    timesteps: int
    overrides: tuple[tuple[str, Any], ...]


def trained_method(algo: str) -> Method:
    """:return: the row whose training runs row ``algo`` evaluates: its ``evaluates`` row, else itself"""
    method = METHODS[algo]
    return METHODS[method.evaluates] if method.evaluates else method


def plan_runs(algos: list[str], envs: list[str], seeds: list[int], timesteps: int | None) -> list[Run]:
    """
    :param algos: row names (keys of :data:`METHODS`)
    :param envs: environment ids; pairs without an entry in the row's hyperparameter file are skipped
    :param seeds: random seeds
    :param timesteps: budget of every run, or None for the hyperparameter files' ``n_timesteps``
    :return: the runs, seed by seed (so that an interrupted benchmark has whole seeds)
    """
    runs = []
    for seed in seeds:
        for algo in algos:
            method = trained_method(algo)
            hyperparams = load_hyperparams(method.hyperparams_file)
            for env_id in envs:
                if env_id not in hyperparams:
                    continue
                budget = int(hyperparams[env_id]["n_timesteps"]) if timesteps is None else timesteps
                overrides = () if timesteps is None else warmup_overrides(hyperparams[env_id], budget)
                runs.append(Run(algo, env_id, seed, budget, method.params + overrides))
    return runs


def zoo_command(run: Run, eval_freq: int, log_folder: Path) -> list[str]:
    """
    :param run: the run
    :param eval_freq: checkpoint (evaluation) frequency in env steps
    :param log_folder: the zoo's ``-f`` folder for this run
    :return: the ``python -m rl_zoo3.train`` command line whose training the run is
    """
    method = trained_method(run.algo)
    return zoo_train_command(
        method.algo,
        run.env_id,
        run.seed,
        run.timesteps,
        log_folder,
        run.overrides,
        extra=("--save-freq", str(eval_freq)),
        conf=method.hyperparams_file,
    )


def run_folder(run: Run, log_folder: Path) -> Path:
    """
    :param run: the run
    :param log_folder: the benchmark's log folder
    :return: the zoo's ``-f`` folder for this run (one per run and budget; a row that evaluates another row's runs
        shares its folders)
    """
    return log_folder / f"{trained_method(run.algo).name}_{run.env_id}_seed{run.seed}_n{run.timesteps}"


def check_settings(run: Run, eval_freq: int, log_folder: Path) -> None:
    """
    Record the run's settings in its folder, or check that they are those it was started with.

    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param log_folder: the benchmark's log folder
    :raises ValueError: if the folder holds the same run started with other settings
    """
    folder = run_folder(run, log_folder)
    settings = {"eval_freq": eval_freq, "overrides": [list(override) for override in run.overrides]}
    saved = read_json(folder / SETTINGS_FILE)
    if saved is None:
        folder.mkdir(parents=True, exist_ok=True)
        write_json(settings, folder / SETTINGS_FILE)
    elif saved != settings:
        raise ValueError(
            f"{folder} holds this run started with {saved}, not {settings}: rerun with those settings to resume it, "
            "or use another --log-folder"
        )


def train(run: Run, eval_freq: int, log_folder: Path) -> Path:
    """
    Train one run to its budget through ``benchmarks/resumable_train.py``: from its last resume point if it has one,
    not at all if it is finished.

    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param log_folder: the benchmark's log folder
    :return: the runner's state folder (checkpoints, ``final.json``)
    """
    folder = run_folder(run, log_folder)
    state_dir = folder / STATE_DIR
    zoo_args = zoo_command(run, eval_freq, folder)[3:]  # after "python -m rl_zoo3.train"
    save_freq = zoo_args.index("--save-freq")
    del zoo_args[save_freq : save_freq + 2]  # the runner saves the checkpoints itself
    segment = len(list(folder.glob("train_*.log"))) + 1
    command = [
        "python", "-m", "benchmarks", "resumable_train", str(state_dir), "--eval-freq", str(eval_freq),
        "--started-at", repr(time.time()), "--", *zoo_args,
    ]  # fmt: skip
    run_zoo(command, log_path=folder / f"train_{segment}.log")
    return state_dir


def checkpoints(state_dir: Path, run: Run, eval_freq: int) -> list[tuple[Path, int | None, dict[str, float]]]:
    """
    :param state_dir: the runner's state folder of a finished run
    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :return: ``(path, timesteps, times)`` of the checkpoints within the budget in order, then the final model with
        ``timesteps`` None (they are the model's ``num_timesteps``) if the budget is not a multiple of ``eval_freq``;
        ``times`` holds the training time to the checkpoint, ``wall_seconds`` and ``cpu_seconds`` (the process's
        CPU time, missing for runs of older code)
    """
    from benchmarks import resumable_train

    found = []
    for step in range(eval_freq, run.timesteps + 1, eval_freq):
        path = resumable_train.checkpoint_path(state_dir, step)
        if path.is_file():
            found.append((path, step, read_json(path.with_suffix(".json"))))
    if run.timesteps % eval_freq:
        final = read_json(state_dir / resumable_train.FINAL_FILE)
        found.append((Path(final["model"]), None, final))
    return found


def evaluate_run(run: Run, eval_freq: int, log_folder: Path, n_eval_episodes: int) -> list[dict[str, Any]]:
    """
    Train one run (if needed), then evaluate every checkpoint with the paper's protocol; a finished run's rows
    come from its ``evaluations.json``. Holds a lock on the run's folder meanwhile (a second process waits).

    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param log_folder: the benchmark's log folder
    :param n_eval_episodes: greedy episodes per evaluation
    :return: one summary row per evaluation
    """
    folder = run_folder(run, log_folder)
    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        evaluations = folder / (f"evaluations_{run.algo}.json" if METHODS[run.algo].evaluates else EVALUATIONS_FILE)
        finished = read_json(evaluations)
        if finished is not None:
            return finished
        # Imported here, so that importing this module (benchmarks/paper/plot_figure3.py does) loads neither torch nor the zoo
        import torch as th

        th.set_num_threads(1)
        state_dir = train(run, eval_freq, log_folder)
        rows, machine = [], describe_machine()
        for path, timesteps, times in checkpoints(state_dir, run, eval_freq):
            num_timesteps, result = evaluate_checkpoint(
                METHODS[run.algo].algo, path, run.env_id, run.seed, n_eval_episodes, METHODS[run.algo].deterministic
            )
            rows.append(
                {
                    "algo": run.algo,
                    "env": run.env_id,
                    "seed": run.seed,
                    "budget": run.timesteps,
                    "timesteps": num_timesteps if timesteps is None else timesteps,
                    "success_rate": round(result["success_rate"], 4),
                    "final_distance": round(result["final_distance"], 4),
                    "wall_seconds": round(times["wall_seconds"], 1),
                    "cpu_seconds": round(times["cpu_seconds"], 1) if "cpu_seconds" in times else "",
                    "machine": machine,
                }
            )
        write_json(rows, evaluations)
        return rows


def _row_key(row: dict[str, Any]) -> tuple[str, ...]:
    return tuple(str(row.get(column, "")) for column in ROW_KEY)


def _row_order(row: dict[str, Any]) -> tuple[Any, ...]:
    algo_order = ALGOS.index(row["algo"]) if row["algo"] in ALGOS else len(ALGOS)
    env_order = ENVS.index(row["env"]) if row["env"] in ENVS else len(ENVS)
    return algo_order, row["algo"], env_order, row["env"], *(int(row.get(column) or 0) for column in ROW_KEY[2:])


def read_summary(path: Path) -> list[dict[str, str]]:
    """
    :param path: a ``summary.csv`` file
    :return: its rows (none if the file is missing)
    """
    if not path.is_file():
        return []
    with open(path, newline="") as file:
        return list(csv.DictReader(file))


def in_summary(run: Run, eval_freq: int, rows: list[dict[str, str]]) -> bool:
    """
    :param run: the run
    :param eval_freq: checkpoint frequency in env steps
    :param rows: the rows of ``summary.csv``
    :return: whether ``rows`` hold every evaluation of the finished run (one per ``eval_freq`` steps, and the final
        model's when the budget is not a multiple of ``eval_freq``), so that it need not be trained again even where
        its log folder is gone (a fresh checkout, another machine)
    """
    key = (run.algo, run.env_id, str(run.seed), str(run.timesteps))
    steps = {int(row["timesteps"]) for row in rows if _row_key(row)[:4] == key}
    last_checkpoint = run.timesteps - run.timesteps % eval_freq
    expected = set(range(eval_freq, last_checkpoint + 1, eval_freq))
    return expected <= steps and (last_checkpoint == run.timesteps or max(steps) > last_checkpoint)


def merge_summary(rows: list[dict[str, Any]], path: Path) -> int:
    """
    Add the rows that ``path`` does not have yet (by :data:`ROW_KEY`); the file's own rows stay as they are. The file
    is rewritten sorted, under a temporary name renamed over it.

    :param rows: summary rows
    :param path: the CSV file (created if missing)
    :return: the number of rows added
    """
    return merge_csv_rows(rows, path, read_summary, _row_key, _row_order, SUMMARY_COLUMNS)


def run_locally(runs: list[Run], args: argparse.Namespace, log_folder: Path) -> Iterator[tuple[Run, list[dict]]]:
    """
    :param runs: the runs
    :param args: the command-line arguments (``--jobs``, ``--eval-freq``, ``--eval-episodes``)
    :param log_folder: the benchmark's log folder
    :return: each run with its rows, as the runs finish
    """
    with ProcessPoolExecutor(max_workers=args.jobs) as executor:
        futures = {executor.submit(evaluate_run, run, args.eval_freq, log_folder, args.eval_episodes): run for run in runs}
        for future in as_completed(futures):
            yield futures[future], future.result()


def run_on_ray(runs: list[Run], args: argparse.Namespace, log_folder: Path) -> Iterator[tuple[Run, list[dict]]]:
    """
    One Ray task (one CPU) per run on the cluster at ``args.ray_address``; the workers import this module and
    ``common`` from this checkout's ``benchmarks`` folder (the same path on every node).

    :param runs: the runs
    :param args: the command-line arguments (``--ray-address``, ``--eval-freq``, ``--eval-episodes``)
    :param log_folder: the benchmark's log folder
    :return: each run with its rows, as the runs finish
    """
    try:
        import ray
    except ImportError as error:
        raise ImportError('--ray-address needs Ray: pip install "sb3-gcsl[cluster]"') from error

    runtime_env = {"env_vars": {"PYTHONPATH": str(REPO), "OMP_NUM_THREADS": "1"}}
    ray.init(address=args.ray_address, runtime_env=runtime_env, log_to_driver=False)
    try:
        task = ray.remote(num_cpus=1)(evaluate_run)
        pending = {task.remote(run, args.eval_freq, log_folder, args.eval_episodes): run for run in runs}
        while pending:
            [done], _ = ray.wait(list(pending), num_returns=1)
            yield pending.pop(done), ray.get(done)
    finally:
        ray.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seeds", type=non_negative_int, default=3, help="number of seeds per (algo, env): 0, 1, ..., N - 1")
    parser.add_argument(
        "--first-seed",
        type=non_negative_int,
        default=0,
        help="seeds FIRST, ..., FIRST + N - 1 (to split seeds between commands)",
    )
    parser.add_argument("--timesteps", type=positive_int, help="budget of every run (default: the files' n_timesteps)")
    parser.add_argument("--eval-freq", type=positive_int, default=DEFAULT_EVAL_FREQ, help="evaluate every this many env steps")
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES, help="greedy episodes per evaluation")
    parser.add_argument(
        "--algos", nargs="+", default=list(FIGURE3_ALGOS), choices=ALGOS, help="rows (default: Figure 3's four)"
    )
    parser.add_argument("--envs", nargs="+", default=list(ENVS), choices=ENVS + ROBOTICS_ENVS)
    parser.add_argument("--jobs", type=positive_int, default=1, help="runs trained in parallel (one thread each)")
    parser.add_argument("--ray-address", help="run on this Ray cluster ('auto', 'HOST:6379', 'ray://HOST:10001')")
    parser.add_argument("--log-folder", type=Path, default=REPO / "logs" / "figure3", help="zoo logs (git-ignored)")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "summary.csv")
    args = parser.parse_args()
    if args.eval_freq < 1 or (args.timesteps is not None and args.timesteps < args.eval_freq):
        parser.error("--eval-freq must be at least 1 and at most --timesteps")
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")

    runs = plan_runs(args.algos, args.envs, list(range(args.first_seed, args.first_seed + args.seeds)), args.timesteps)
    log_folder = args.log_folder.resolve()
    summary = read_summary(args.output)
    for run in [run for run in runs if in_summary(run, args.eval_freq, summary)]:
        print(
            f"in {args.output} already, kept as it is: {run.algo} {run.env_id} seed {run.seed} ({run.timesteps} steps); "
            "to run it again, give another --output",
            flush=True,
        )
        runs.remove(run)
    for run in runs:
        try:
            check_settings(run, args.eval_freq, log_folder)
        except ValueError as error:
            parser.error(str(error))
        print(" ".join(zoo_command(run, args.eval_freq, run_folder(run, log_folder))), flush=True)
    results = run_on_ray if args.ray_address else run_locally
    for run, rows in results(runs, args, log_folder):
        added = merge_summary(rows, args.output)
        last = rows[-1]
        print(
            f"done {run.algo} {run.env_id} seed {run.seed}: {last['timesteps']} steps, "
            f"success {last['success_rate']:.2f}, final distance {last['final_distance']:.3f}, "
            f"{last['wall_seconds']:.0f} s ({added} new rows in {args.output})",
            flush=True,
        )


if __name__ == "__main__":
    main()
