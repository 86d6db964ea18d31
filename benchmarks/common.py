"""
The toolkit of the benchmark scripts: the machine, tables and CSV files, zoo runs and the paper's evaluation.

Importing it loads neither torch nor gymnasium (``plot_figure3.py`` imports ``figure3.py``, which imports this): the
functions that need them import them.
"""

import argparse
import csv
import json
import os
import platform
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
RESULTS_DIR = REPO / "benchmarks" / "results"
# Evaluation episodes use seeds disjoint from the training seeds: the evaluation env of training seed S is reset
# first with EVAL_SEED_OFFSET + S (the zoo seeds its training env with --seed S)
EVAL_SEED_OFFSET = 1000
EVAL_EPISODES = 50


# The machine


def cpu_model() -> str:
    """The CPU model name from ``/proc/cpuinfo`` (``platform.processor()`` elsewhere)."""
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def usable_cores() -> int:
    """The number of cores this process may run on (what ``nproc`` prints)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def describe_machine() -> str:
    """:return: ``"<CPU model>, nproc = N"``, for result files"""
    return f"{cpu_model()}, nproc = {usable_cores()}"


def machine_info() -> dict[str, Any]:
    """CPU count and model, the 1-minute load average, torch's intra-op thread count and library versions."""
    import torch as th

    return {
        "nproc": usable_cores(),
        "cpu": cpu_model(),
        "loadavg_1min": round(os.getloadavg()[0], 2),
        "torch_threads": th.get_num_threads(),
        "torch": th.__version__,
        "python": platform.python_version(),
    }


# Numbers, tables and CSV files


def median(values: Sequence[float]) -> float:
    """:return: the median of ``values``"""
    return float(np.median(np.asarray(values, dtype=np.float64)))


def mean_std(values: Sequence[float], digits: int = 2) -> str:
    """:return: ``"mean ± std"`` of ``values`` (standard deviation over them, ``ddof=0``), with ``digits`` decimals"""
    values = np.asarray(values, dtype=np.float64)
    return f"{values.mean():.{digits}f} ± {values.std():.{digits}f}"


def seeds_cell(values: Any, digits: int) -> str:
    """:return: ``mean ± std`` of several seeds' values (a pandas Series), the value of one, ``-`` for none"""
    if len(values) == 1:
        return f"{values.iloc[0]:.{digits}f}"
    return mean_std(values, digits) if len(values) else "-"


def seed_count(runs: Any) -> str:
    """:return: ``"1 seed"``, ``"3 seeds"``: how many seeds a results frame (a ``seed`` column) holds, for legends"""
    count = runs["seed"].nunique()
    return f"{count} seed{'' if count == 1 else 's'}"


def plot_over_seeds(ax: Any, runs: Any, values: Any, steps: str, color: str, label: str) -> None:
    """
    Draw a curve's mean over seeds (line, labelled with the seed count) and its standard deviation (shaded, ``ddof=0``
    as :func:`mean_std`'s tables).

    :param ax: the matplotlib axes
    :param runs: the curve's rows (a results frame with a ``seed`` column)
    :param values: the plotted value of each row
    :param steps: the column of ``runs`` on the x axis
    :param color: the curve's colour
    :param label: the curve's name in the legend
    """
    grouped = values.groupby(runs[steps])
    mean, std = grouped.mean(), grouped.std(ddof=0)
    ax.plot(mean.index, mean, marker=".", color=color, label=f"{label} ({seed_count(runs)})")
    ax.fill_between(mean.index, mean - std, mean + std, color=color, alpha=0.2)


def parse_budgets(items: Sequence[str]) -> dict[str, int]:
    """:return: ``{env id: budget}`` from command-line items ``ENV=N`` (``N`` may be written ``2e5``)"""
    return {env_id: int(float(n)) for env_id, n in (item.split("=", 1) for item in items)}


def save_figure(fig: Any, path: Path | str) -> Path:
    """Write a matplotlib figure as a PNG (its folder is created) and close it. :return: the path"""
    import matplotlib.pyplot as plt

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def format_value(value: Any) -> str:
    """Floats with 3 significant digits (4 from 1000 on), everything else as ``str``."""
    if isinstance(value, float):
        return f"{value:.0f}" if abs(value) >= 1000 else f"{value:.3g}"
    return str(value)


def write_between_markers(text: str, path: Path, begin: str, end: str) -> None:
    """
    Replace the text between the markers ``begin`` and ``end`` of the file ``path`` by ``text`` (the block is
    appended, with its markers, where the file has none), for the generated tables of the docs pages.

    :param text: the new text between the markers
    :param path: the Markdown file (created if missing)
    :param begin: the opening marker
    :param end: the closing marker
    """
    document = path.read_text() if path.exists() else ""
    block = f"{begin}\n{text}\n{end}"
    if begin in document and end in document:
        document = document[: document.index(begin)] + block + document[document.index(end) + len(end) :]
    else:
        document = document.rstrip("\n") + ("\n\n" if document else "") + block + "\n"
    path.write_text(document)


def generator_parser(description: str, csv: str, figure: str, doc: str) -> argparse.ArgumentParser:
    """
    :param description: the generator's docstring
    :param csv: its CSV's name in ``benchmarks/results``
    :param figure: its figure's name in ``docs/figures``
    :param doc: the page (in ``docs``) that holds its tables between markers
    :return: the command line of a module that makes a figure and a page's tables from a CSV: ``--csv``, ``--figure``,
        ``--doc``
    """
    parser = argparse.ArgumentParser(description=description, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / csv)
    parser.add_argument("--figure", type=Path, default=REPO / "docs" / "figures" / figure)
    parser.add_argument("--doc", type=Path, default=REPO / "docs" / doc, help="the page for the tables")
    return parser


def markdown_table(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> str:
    """
    :param rows: one dict per row
    :param columns: the keys to show, in order
    :return: the rows as a Markdown table
    """
    lines = ["| " + " | ".join(columns) + " |", "|" + "|".join(" --- " for _ in columns) + "|"]
    lines += ["| " + " | ".join(format_value(row[column]) for column in columns) + " |" for row in rows]
    return "\n".join(lines)


def print_table(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> None:
    """
    Print rows as a Markdown table (:func:`markdown_table`).

    :param rows: one dict per row
    :param columns: the keys to print, in order
    """
    print(markdown_table(rows, columns))


def write_csv(
    rows: Iterable[dict[str, Any]], path: Path | str, columns: Sequence[str] | None = None, append: bool = False
) -> Path:
    """
    Write rows to a CSV file (its folder is created).

    :param rows: one dict per row, with the keys of ``columns``
    :param path: the file
    :param columns: the columns in order (default: the keys of the first row)
    :param append: add the rows to the file (the header only if the file is new) instead of rewriting it
    :return: the path written
    """
    rows, path = list(rows), Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    new_file = not (append and path.is_file())
    with open(path, "a" if append else "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(columns or rows[0]))
        if new_file:
            writer.writeheader()
        writer.writerows(rows)
    return path


def merge_csv_rows(
    rows: Sequence[dict[str, Any]],
    path: Path,
    read: Callable[[Path], list[dict[str, Any]]],
    key: Callable[[dict[str, Any]], Any],
    order: Callable[[dict[str, Any]], Any],
    columns: Sequence[str],
) -> int:
    """
    Add the rows that the CSV file ``path`` does not have yet (by ``key``; the file's own rows stay as they are). The
    file is rewritten sorted by ``order``, under a temporary name renamed over it, so a reader never sees half of it.

    :param rows: new rows
    :param path: the CSV file (created if missing)
    :param read: reads the file's rows (an empty list for a missing file)
    :param key: a row's identity
    :param order: sort key of the rows
    :param columns: the file's columns
    :return: the number of rows added
    """
    existing = read(path)
    keys = {key(row) for row in existing}
    added = [row for row in rows if key(row) not in keys]
    if added or not path.is_file():
        tmp = path.with_name(f".{path.name}.tmp")
        write_csv(sorted([*existing, *added], key=order), tmp, columns)
        os.replace(tmp, path)
    return len(added)


def plan_summary(todo: int, done: int, output: Path | str) -> str:
    """
    :param todo: the runs a command will train
    :param done: the runs it skips because ``output`` holds their rows
    :param output: the command's CSV
    :return: what the command will do, and how to run the skipped rows again (it does not reproduce them as it is)
    """
    summary = f"{todo} runs to do, {done} already in {output}"
    if done:
        summary += " (kept as they are; to run them again, give another --output)"
    return summary


def finished_runs(path: Path | str, key_columns: Sequence[str]) -> set[tuple[Any, ...]]:
    """
    The runs a results CSV already holds, for scripts that append each finished run's rows and skip those runs when
    rerun.

    :param path: the CSV file (none yet: no runs)
    :param key_columns: the columns that identify a run
    :return: the values of ``key_columns`` of every row, as tuples (numbers as pandas reads them)
    """
    import pandas as pd

    if not Path(path).is_file():
        return set()
    done = pd.read_csv(path)
    return set(zip(*(done[column] for column in key_columns), strict=True))


def run_as_completed(function: Callable[..., Any], jobs: Sequence[tuple], n_workers: int) -> Iterator[Any]:
    """
    Run ``function(*job)`` for every job in a pool of processes.

    :param function: a picklable function
    :param jobs: the argument tuples
    :param n_workers: processes at a time
    :return: the results, each as soon as its job finishes (not in the order of ``jobs``), so that a caller that
        saves them loses at most the jobs still running when it is stopped
    """
    if not jobs:
        return
    with ProcessPoolExecutor(max_workers=n_workers) as pool:
        for future in as_completed([pool.submit(function, *job) for job in jobs]):
            yield future.result()


def write_json(data: Any, path: Path | str) -> Path:
    """
    Write ``data`` as JSON atomically: to a temporary file in the same folder, renamed over ``path``, so that a
    process killed while writing leaves the previous file (or none), never a partial one.

    :param data: a JSON-serialisable object
    :param path: the file
    :return: the path written
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data))
    os.replace(tmp, path)
    return path


def read_json(path: Path | str) -> Any:
    """:return: the JSON object in ``path``, or None if there is no such file"""
    path = Path(path)
    return json.loads(path.read_text()) if path.is_file() else None


def success_rate(successes: Iterable[Any]) -> float:
    """:return: the fraction of true values (``"True"`` strings count, as in ``monitor.csv``)"""
    return float(np.mean([success in (True, "True", 1) for success in successes]))


# The RL Zoo


def load_hyperparams(algo: str) -> dict[str, dict[str, Any]]:
    """
    :param algo: zoo algorithm name, or the name of another file in ``zoo_hyperparams/`` (``td3_sb3her``)
    :return: the entries of ``zoo_hyperparams/<algo>.yml`` by env id
    """
    import yaml

    with open(REPO / "zoo_hyperparams" / f"{algo}.yml") as file:
        return yaml.safe_load(file)


# Warm-up hyperparameters scaled down with small budgets: name -> the divisor of the budget they are capped at
WARMUP_FRACTIONS = {"random_exploration_steps": 10, "learning_starts": 20}


def warmup_overrides(hyperparams: dict[str, Any], timesteps: int) -> tuple[tuple[str, int], ...]:
    """
    Warm-up settings capped to a fraction of a small budget, which they would otherwise take whole:
    ``random_exploration_steps = min(file value, timesteps // 10)`` and ``learning_starts = min(file value,
    timesteps // 20)``.

    :param hyperparams: the hyperparameter file's entry for the run
    :param timesteps: training budget
    :return: ``(name, value)`` for every warm-up setting that the budget lowers
    """
    overrides = []
    for name, divisor in WARMUP_FRACTIONS.items():
        if name in hyperparams and timesteps // divisor < hyperparams[name]:
            overrides.append((name, timesteps // divisor))
    return tuple(overrides)


def zoo_model_kwargs(algo: str, env_id: str, timesteps: int | None = None, action_dim: int = 2) -> dict[str, Any]:
    """
    The constructor arguments that ``rl_zoo3.train`` derives from ``zoo_hyperparams/<algo>.yml`` for an env, for
    benchmarks that build the model themselves.

    :param algo: ``gcsl``, ``wgcsl``, ``td3`` or ``td3_sb3her`` (a file name of ``zoo_hyperparams/``)
    :param env_id: the env's entry in the file (an env the file does not list gets the library's defaults: ``{}``)
    :param timesteps: training budget that scales the warm-up settings (``warmup_overrides``); None keeps the file's
    :param action_dim: size of the env's actions (for TD3's action noise)
    :return: keyword arguments of the algorithm (besides policy and env)
    """
    from rl_zoo3.utils import get_class_by_name
    from stable_baselines3 import HerReplayBuffer
    from stable_baselines3.common.noise import NormalActionNoise

    hyperparams = dict(load_hyperparams(algo).get(env_id, {}))
    for name in ("n_timesteps", "monitor_kwargs", "env_wrapper", "policy", "normalize"):
        hyperparams.pop(name, None)
    for name in ("policy_kwargs", "replay_buffer_class", "replay_buffer_kwargs"):
        if isinstance(hyperparams.get(name), str):
            # the names rl_zoo3's exp_manager evaluates these strings with
            namespace = {"dict": dict, "get_class_by_name": get_class_by_name, "HerReplayBuffer": HerReplayBuffer}
            hyperparams[name] = eval(hyperparams[name], namespace)
    if hyperparams.pop("noise_type", None) == "normal":
        std = hyperparams.pop("noise_std")
        hyperparams["action_noise"] = NormalActionNoise(np.zeros(action_dim), std * np.ones(action_dim))
    if timesteps is not None:
        hyperparams.update(warmup_overrides(hyperparams, timesteps))
    return hyperparams


def zoo_normalize_kwargs(algo: str, env_id: str) -> dict[str, Any] | None:
    """
    :param algo: a file name of ``zoo_hyperparams/`` (as for :func:`zoo_model_kwargs`)
    :param env_id: the env's entry in the file
    :return: the ``VecNormalize`` keyword arguments of the entry's ``normalize`` (rl_zoo3's reading of it: ``True``
        gives ``{}``, a string is evaluated), or None if it normalizes nothing
    """
    normalize = load_hyperparams(algo).get(env_id, {}).get("normalize", False)
    if isinstance(normalize, str):
        return eval(normalize, {"dict": dict})
    return {} if normalize else None


def zoo_train_command(
    algo: str,
    env_id: str,
    seed: int,
    timesteps: int,
    log_folder: Path | str,
    params: Sequence[tuple[str, Any]] = (),
    extra: Sequence[str] = (),
    conf: str | None = None,
) -> list[str]:
    """
    The ``python -m rl_zoo3.train`` command line of a run, as a user types it (from the repository root): the
    shipped hyperparameter file, one thread, the zoo's own evaluation off (the paper's protocol is
    :func:`evaluate_checkpoint`).

    :param algo: zoo algorithm name
    :param env_id: environment id
    :param seed: random seed
    :param timesteps: training budget
    :param log_folder: the zoo's ``-f`` folder
    :param params: ``-params`` overrides of the hyperparameter file, as ``(name, value)``
    :param extra: more zoo options, placed after ``-n`` (e.g. ``("--save-freq", "1000")``)
    :param conf: the hyperparameter file's name in ``zoo_hyperparams/`` without ``.yml`` (default: ``algo``; e.g.
        ``td3_sb3her`` for TD3 with SB3's HER)
    :return: the command, starting with ``python``
    """
    import gymnasium as gym
    import gymnasium_robotics

    import sb3_gcsl.envs  # noqa: F401  (registers the Goal* ids)

    # The Fetch and PointMaze ids exist in the zoo's process once it imports gymnasium_robotics
    gym.register_envs(gymnasium_robotics)
    robotics = env_id in gym.registry and str(gym.spec(env_id).entry_point).startswith("gymnasium_robotics")
    packages = ["sb3_gcsl.envs", "gymnasium_robotics"] if robotics else ["sb3_gcsl.envs"]
    command = [
        "python", "-m", "rl_zoo3.train", "--algo", algo, "--env", env_id, "--gym-packages", *packages,
        "-conf", f"zoo_hyperparams/{conf or algo}.yml", "--seed", str(seed), "-n", str(timesteps), *extra,
        "--eval-freq", "-1", "--num-threads", "1", "-f", str(log_folder),
    ]  # fmt: skip
    if params:
        command += ["-params", *(f"{name}:{value}" for name, value in params)]
    return command


def run_zoo(command: Sequence[str], log_path: Path | str | None = None) -> float:
    """
    Run a zoo command line (from :func:`zoo_train_command`) with this interpreter, in the repository root, with one
    OpenMP thread; raise ``CalledProcessError`` if it fails.

    :param command: the command, starting with ``python``
    :param log_path: file for its output (discarded if None)
    :return: the start time (epoch seconds)
    """
    command = [sys.executable, *command[1:]] if command[0] == "python" else list(command)
    start = time.time()
    env = os.environ | {"OMP_NUM_THREADS": "1"}
    if log_path is None:
        subprocess.run(command, check=True, cwd=REPO, stdout=subprocess.DEVNULL, env=env)
    else:
        with open(log_path, "w") as log_file:
            subprocess.run(command, check=True, cwd=REPO, stdout=log_file, stderr=subprocess.STDOUT, env=env)
    return start


def monitor_episodes(run_dir: Path) -> list[dict[str, str]]:
    """:return: the episodes of a zoo run's ``0.monitor.csv`` (after its JSON header line)"""
    with open(run_dir / "0.monitor.csv") as monitor_file:
        monitor_file.readline()
        return list(csv.DictReader(monitor_file))


# The paper's evaluation


def register_envs(env_id: str) -> None:
    """
    Register ``env_id`` in this process: the package's Goal* ids (``import sb3_gcsl.envs``) and, for an id they do
    not have (Fetch, PointMaze), gymnasium-robotics' ids. Benchmark workers call it before they make an env.

    :param env_id: env id
    """
    import gymnasium as gym

    import sb3_gcsl.envs  # noqa: F401  (registers the Goal* ids)

    if env_id not in gym.registry:
        import gymnasium_robotics

        gym.register_envs(gymnasium_robotics)


def make_eval_env(env_id: str, seed: int, **make_kwargs: Any) -> Any:
    """
    The evaluation env of training seed ``seed``: ``make_goal_env(env_id)``, reset with ``EVAL_SEED_OFFSET + seed``;
    later resets (each evaluation episode) continue its random stream, so every algorithm and checkpoint of a seed
    is evaluated on the same goals.

    :param env_id: env id (``sb3_gcsl.envs`` and, for Fetch / PointMaze ids, gymnasium-robotics are registered)
    :param seed: training seed
    :param make_kwargs: passed to ``gym.make``
    :return: the env
    """
    from sb3_gcsl.envs.wrappers import make_goal_env

    register_envs(env_id)
    env = make_goal_env(env_id, **make_kwargs)
    env.reset(seed=EVAL_SEED_OFFSET + seed)
    return env


def evaluate_model(
    model: Any,
    env_id: str,
    seed: int,
    n_eval_episodes: int = EVAL_EPISODES,
    normalization: Any | None = None,
    deterministic: bool = True,
    **make_kwargs: Any,
) -> dict[str, Any]:
    """
    The paper's protocol (greedy episodes; success and distance to the goal at the last step) on :func:`make_eval_env`.

    :param model: anything with SB3's ``predict``
    :param env_id: env id
    :param seed: training seed
    :param n_eval_episodes: episodes
    :param normalization: the ``VecNormalize`` whose observation statistics the model was trained with (default: the
        model's own, ``get_vec_normalize_env()``, if any)
    :param deterministic: greedy actions (the protocol) instead of actions sampled from the policy
    :param make_kwargs: passed to ``gym.make``
    :return: ``evaluate_goal_policy``'s result
    """
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from sb3_gcsl.common.evaluation import evaluate_goal_policy
    from sb3_gcsl.envs.wrappers import IsSuccessWrapper

    env = make_eval_env(env_id, seed, **make_kwargs)
    if normalization is None and hasattr(model, "get_vec_normalize_env"):
        normalization = model.get_vec_normalize_env()
    if normalization is not None:
        # The model sees observations normalized with its training statistics (frozen here); the distance comes from
        # the raw observation (IsSuccessWrapper's info["distance"]), not from the normalized one
        wrapped = IsSuccessWrapper(env)
        env = VecNormalize(DummyVecEnv([lambda: wrapped]), training=False, norm_obs=True, norm_reward=False)
        env.obs_rms = normalization.obs_rms
    try:
        return evaluate_goal_policy(model, env, n_eval_episodes=n_eval_episodes, deterministic=deterministic)
    finally:
        env.close()


def evaluation_row(
    labels: dict[str, Any], model: Any, env_id: str, seed: int, n_eval_episodes: int, start: float
) -> dict[str, Any]:
    """
    Evaluate ``model`` with :func:`evaluate_model` and print a progress line.

    :param labels: the row's identifying columns (method, seed, step, ...), first in the row and in the printed line
    :param model: anything with SB3's ``predict``
    :param env_id: env id
    :param seed: training seed
    :param n_eval_episodes: episodes
    :param start: ``time.time()`` at the start of the run, for the row's ``wall_seconds``
    :return: ``labels`` plus ``success_rate``, ``final_distance`` and ``wall_seconds``
    """
    result = evaluate_model(model, env_id, seed, n_eval_episodes)
    row = {
        **labels,
        "success_rate": result["success_rate"],
        "final_distance": result["final_distance"],
        "wall_seconds": round(time.time() - start, 1),
    }
    print(" ".join(str(value) for value in labels.values()), f"success {row['success_rate']:.2f}", flush=True)
    return row


def load_checkpoint(algo: str, path: Path, env_id: str, seed: int) -> tuple[Any, Any | None]:
    """
    Load a model saved by the zoo (any zoo algorithm, ``gcsl`` through sb3_gcsl's import hook) for evaluation.

    :param algo: zoo algorithm name
    :param path: the ``.zip`` file
    :param env_id: env id
    :param seed: training seed
    :return: the model and the ``VecNormalize`` statistics saved next to it (None if there are none)
    """
    from rl_zoo3.utils import ALGOS
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env = make_eval_env(env_id, seed)
    try:
        # buffer_size=1: evaluation needs no replay buffer (HerReplayBuffer models are loaded with their env)
        model = ALGOS[algo].load(path, env=env, device="cpu", custom_objects={"buffer_size": 1})
    finally:
        env.close()
    statistics = vec_normalize_path(path)
    normalization = VecNormalize.load(str(statistics), DummyVecEnv([lambda: env])) if statistics.is_file() else None
    return model, normalization


def evaluate_checkpoint(
    algo: str, path: Path, env_id: str, seed: int, n_eval_episodes: int = EVAL_EPISODES, deterministic: bool = True
) -> tuple[int, dict[str, Any]]:
    """
    Load a model with :func:`load_checkpoint` and evaluate it with :func:`evaluate_model`'s protocol.

    :param algo: zoo algorithm name
    :param path: the ``.zip`` file
    :param env_id: env id
    :param seed: training seed
    :param n_eval_episodes: episodes
    :param deterministic: greedy actions (the protocol) instead of actions sampled from the policy
    :return: the model's ``num_timesteps`` and ``evaluate_goal_policy``'s result
    """
    model, normalization = load_checkpoint(algo, path, env_id, seed)
    return model.num_timesteps, evaluate_model(model, env_id, seed, n_eval_episodes, normalization, deterministic)


def vec_normalize_path(model_path: Path | str) -> Path:
    """:return: where the ``VecNormalize`` statistics of a saved model (``.zip``) go, beside it"""
    return Path(model_path).with_suffix(".vecnormalize.pkl")


# Scripted and random policies on the raw envs


def policy_success_rate(env: Any, policy: Any | None, n_episodes: int, seed: int = 0) -> float:
    """
    Fraction of episodes whose last step is a success (``info["is_success"]``).

    :param env: a goal env with a time limit
    :param policy: anything with SB3's ``predict`` (a scripted controller), or None for uniformly random actions
    :param n_episodes: number of episodes; episode ``i`` is reset with ``seed + i``
    :param seed: first reset seed, and the seed of the action space
    :return: the success rate
    """
    env.action_space.seed(seed)
    successes = []
    for episode in range(n_episodes):
        obs, info = env.reset(seed=seed + episode)
        done = False
        while not done:
            action = env.action_space.sample() if policy is None else policy.predict(obs)[0]
            obs, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        successes.append(info["is_success"])
    return success_rate(successes)


def steps_per_second(env: Any, n_steps: int, horizon: int, seed: int = 0) -> float:
    """
    Env steps per second under uniformly random actions, resetting when an episode ends or every ``horizon`` steps
    (for an env without a time limit); the resets count in the time.

    :param env: the env
    :param n_steps: steps to time
    :param horizon: steps between resets at the most
    :param seed: seed of the reset and of the action space
    :return: steps per second
    """
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(n_steps)]
    start = time.perf_counter()
    for step, action in enumerate(actions, start=1):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated or step % horizon == 0:
            env.reset()
    return n_steps / (time.perf_counter() - start)
