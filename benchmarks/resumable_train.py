"""
``python -m rl_zoo3.train`` that survives being stopped at any point (SIGKILL included) and resumes when rerun::

    python -m benchmarks resumable_train STATE_DIR --eval-freq 10000 -- --algo gcsl --env GoalFourRooms-v0 ...

Everything after ``--`` goes to rl_zoo3's own ``train()``, which reads the hyperparameter file and builds the envs and
the model exactly as ``python -m rl_zoo3.train ARGS`` would. Two of its ``ExperimentManager`` steps are wrapped:

- ``setup_experiment``: when ``STATE_DIR/state.json`` names a resume point, the model and its replay buffer are
  loaded from it, on the envs the zoo has just built (reseeded with seed + step, so that the goals after a resume
  are not those of the run's first episodes);
- ``learn``: trains to the ``-n`` budget with ``reset_num_timesteps=False``, so the step counter, the learning-rate
  schedule and the warm-up (random steps, ``learning_starts``) carry on where the resume point left them, with two
  callbacks: :class:`EvalCheckpoints` (the model at every multiple of ``--eval-freq`` env steps, in
  ``STATE_DIR/checkpoints``) and :class:`ResumePoints` (model and replay buffer every ``--resume-freq`` steps).

rl_zoo3's own ``-i`` (continue a trained agent) is not enough here: it starts ``learn`` with a reset step counter
(warm-up and schedules start over), and its checkpoints do not save the replay buffer.

A resume point is written at the start of a rollout, after the gradient steps on the previous one: off-policy
algorithms resume with every transition they had stored and trained on, and on-policy ones (TRPO) at a rollout
boundary, so a resumed run collects the same rollouts and ends with the same number of steps as an uninterrupted one.
Files are written under temporary names and renamed, and ``state.json`` names a resume point only once both of its
files are complete, so a kill at any moment leaves the previous resume point usable. A process holds a lock on
``STATE_DIR`` while it runs: a second one for the same run waits for the first. A finished run writes
``STATE_DIR/final.json`` (final model path, step count, training time) and deletes its resume point; rerunning it
then does nothing. Each segment of a run is one zoo experiment (``LOG_FOLDER/ALGO/ENV_1``, ``ENV_2``, ...: its
config, monitor log and, for the last one, the final model).
"""

import argparse
import fcntl
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm
from stable_baselines3.common.vec_env import VecNormalize

from benchmarks.common import read_json, vec_normalize_path, write_json
from sb3_gcsl.common.validation import positive_int

STATE_FILE, FINAL_FILE = "state.json", "final.json"
CHECKPOINT_DIR = "checkpoints"


def checkpoint_path(state_dir: Path, timesteps: int) -> Path:
    """:return: the evaluation checkpoint of step ``timesteps`` (the name rl_zoo3's ``--save-freq`` gives)"""
    return state_dir / CHECKPOINT_DIR / f"rl_model_{timesteps}_steps.zip"


class _Elapsed:
    """
    Training time of a run over all its segments (processes): that of the earlier segments up to the resume point
    they left, plus the time since this segment started (zoo start-up included); and the same in CPU time of the
    process (with one thread: the time on an otherwise idle core).

    :param before: seconds of the earlier segments
    :param start: when this segment started (epoch seconds)
    :param before_cpu: CPU seconds of the earlier segments
    """

    def __init__(self, before: float, start: float, before_cpu: float = 0.0) -> None:
        self.before, self.start = before, start
        self.before_cpu, self.start_cpu = before_cpu, time.process_time()

    def __call__(self) -> float:
        return self.before + time.time() - self.start

    def cpu(self) -> float:
        """:return: CPU seconds over all segments"""
        return self.before_cpu + time.process_time() - self.start_cpu


class EvalCheckpoints(BaseCallback):
    """
    Save the model at every multiple of ``eval_freq`` env steps up to ``budget`` (on-policy algorithms overshoot the
    budget to a whole rollout), with its training time in a ``.json`` file beside it, written first.

    :param state_dir: the run's state folder
    :param eval_freq: env steps between checkpoints
    :param budget: the run's budget
    :param elapsed: the run's training time so far
    """

    def __init__(self, state_dir: Path, eval_freq: int, budget: int, elapsed: _Elapsed) -> None:
        super().__init__()
        self.state_dir, self.eval_freq, self.budget, self.elapsed = state_dir, eval_freq, budget, elapsed
        self.next_save = 0

    def _on_training_start(self) -> None:
        self.next_save = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq

    def _on_step(self) -> bool:
        if self.num_timesteps >= self.next_save and self.num_timesteps <= self.budget:
            path = checkpoint_path(self.state_dir, self.num_timesteps)
            path.parent.mkdir(parents=True, exist_ok=True)
            write_json({"wall_seconds": self.elapsed(), "cpu_seconds": self.elapsed.cpu()}, path.with_suffix(".json"))
            save_vec_normalize(self.model, vec_normalize_path(path))
            tmp = path.with_name(f".{path.stem}.tmp.zip")
            self.model.save(tmp)
            os.replace(tmp, path)
            self.next_save = (self.num_timesteps // self.eval_freq + 1) * self.eval_freq
        return True


class ResumePoints(BaseCallback):
    """
    Save a resume point (model, replay buffer of off-policy algorithms, ``state.json``) at the first rollout start at
    or after every multiple of ``resume_freq`` env steps, and delete the previous one.

    :param state_dir: the run's state folder
    :param resume_freq: env steps between resume points
    :param elapsed: the run's training time so far
    """

    def __init__(self, state_dir: Path, resume_freq: int, elapsed: _Elapsed) -> None:
        super().__init__()
        self.state_dir, self.resume_freq, self.elapsed = state_dir, resume_freq, elapsed
        self.next_save = 0

    def _on_training_start(self) -> None:
        self.next_save = (self.num_timesteps // self.resume_freq + 1) * self.resume_freq

    def _on_rollout_start(self) -> None:
        if self.num_timesteps >= self.next_save:
            save_resume_point(self.model, self.state_dir, self.elapsed)
            self.next_save = (self.num_timesteps // self.resume_freq + 1) * self.resume_freq

    def _on_step(self) -> bool:
        return True


def save_vec_normalize(model: BaseAlgorithm, path: Path) -> bool:
    """
    Write the observation statistics of a model trained on normalized observations (a zoo entry with ``normalize``)
    under a temporary name, renamed to ``path``.

    :return: whether the model has any
    """
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        tmp = path.with_name(f".{path.name}.tmp")
        vec_normalize.save(str(tmp))
        os.replace(tmp, path)
    return vec_normalize is not None


def save_resume_point(model: BaseAlgorithm, state_dir: Path, elapsed: _Elapsed) -> None:
    """
    Write ``model`` (and its replay buffer) as the run's resume point: both files under temporary names, renamed,
    then ``state.json``; the files of the previous resume point are deleted last.

    :param model: the model being trained
    :param state_dir: the run's state folder
    :param elapsed: the run's training time so far
    """
    step = model.num_timesteps
    files = {"model": f"resume_{step}_steps.zip"}
    tmp = state_dir / f".resume_{step}_steps.tmp.zip"
    model.save(tmp)
    os.replace(tmp, state_dir / files["model"])
    if isinstance(model, OffPolicyAlgorithm) and model.replay_buffer is not None:
        files["replay_buffer"] = f"resume_replay_buffer_{step}_steps.pkl"
        tmp = state_dir / f".resume_replay_buffer_{step}_steps.tmp.pkl"
        model.save_replay_buffer(tmp)
        os.replace(tmp, state_dir / files["replay_buffer"])
    if save_vec_normalize(model, state_dir / f"resume_vecnormalize_{step}_steps.pkl"):
        files["vec_normalize"] = f"resume_vecnormalize_{step}_steps.pkl"
    times = {"elapsed_seconds": elapsed(), "cpu_seconds": elapsed.cpu()}
    write_json({"num_timesteps": step, **times, **files}, state_dir / STATE_FILE)
    for path in state_dir.glob("resume_*"):
        if path.name not in files.values():
            path.unlink()


def lock_run(state_dir: Path) -> Any:
    """
    Hold the lock of a run's state folder for the rest of this process (an earlier process of the same run may outlive
    its launcher): wait for a process that holds it.

    :param state_dir: the run's state folder (created)
    :return: the open lock file, to keep referenced
    """
    state_dir.mkdir(parents=True, exist_ok=True)
    lock = open(state_dir / ".lock", "w")  # noqa: SIM115  (held until the process ends)
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"Another process is training {state_dir}: waiting for it", flush=True)
        fcntl.flock(lock, fcntl.LOCK_EX)
    return lock


def finish_run(state_dir: Path, final: dict[str, Any]) -> None:
    """Write ``final.json`` and delete the resume point, which is not needed any more (an off-policy one holds the
    whole replay buffer)."""
    write_json(final, state_dir / FINAL_FILE)
    (state_dir / STATE_FILE).unlink(missing_ok=True)
    for path in state_dir.glob("resume_*"):
        path.unlink()


def train_resumably(
    state_dir: Path,
    budget: int,
    eval_freq: int,
    seed: int,
    make_model: Callable[[], BaseAlgorithm],
    load_model: Callable[[Path], BaseAlgorithm],
) -> dict[str, Any]:
    """
    Train a model built in this process (rather than by the zoo) to ``budget`` env steps, as resumable as the zoo runs:
    checkpoints at every multiple of ``eval_freq`` and at the end (``checkpoint_path``, with the training time to them,
    wall-clock and CPU, in a ``.json`` beside), a resume point as often, and a rerun after a stop at any point goes on
    from the last resume point (reseeded with seed + step). A finished run is not trained again.

    :param state_dir: the run's state folder
    :param budget: env steps of the run
    :param eval_freq: env steps between checkpoints (and resume points)
    :param seed: the run's seed
    :param make_model: builds the model of a new run
    :param load_model: loads a saved model, with its env, from a path
    :return: the contents of ``final.json``: ``num_timesteps``, ``wall_seconds`` and ``cpu_seconds`` (training time
        over all segments)
    """
    lock = lock_run(state_dir)
    final = read_json(state_dir / FINAL_FILE)
    if final is None:
        state = read_json(state_dir / STATE_FILE)
        elapsed = _Elapsed(
            state["elapsed_seconds"] if state else 0.0, time.time(), state.get("cpu_seconds", 0.0) if state else 0.0
        )
        if state is None:
            model = make_model()
        else:
            model = load_model(state_dir / state["model"])
            if "replay_buffer" in state:
                model.load_replay_buffer(state_dir / state["replay_buffer"], truncate_last_traj=True)
            model.set_random_seed(seed + model.num_timesteps)
            print(f"Resuming from step {model.num_timesteps} ({state_dir / state['model']})", flush=True)
        callbacks = [EvalCheckpoints(state_dir, eval_freq, budget, elapsed), ResumePoints(state_dir, eval_freq, elapsed)]
        if model.num_timesteps < budget:  # a run stopped after its last resume point has nothing left to learn
            model.learn(budget - model.num_timesteps, callback=callbacks, reset_num_timesteps=model.num_timesteps == 0)
        if not checkpoint_path(state_dir, model.num_timesteps).is_file():  # a budget that is not a multiple of eval_freq
            callbacks[0].next_save = model.num_timesteps
            callbacks[0].on_step()
        final = {"num_timesteps": model.num_timesteps, "wall_seconds": elapsed(), "cpu_seconds": elapsed.cpu()}
        finish_run(state_dir, final)
    lock.close()
    return final


def install(state_dir: Path, eval_freq: int, resume_freq: int, started_at: float) -> None:
    """
    Wrap ``ExperimentManager.setup_experiment``, ``learn`` and ``save_trained_model`` of rl_zoo3 for this process.

    :param state_dir: the run's state folder
    :param eval_freq: env steps between evaluation checkpoints
    :param resume_freq: env steps between resume points
    :param started_at: when this segment of the run started (epoch seconds)
    """
    from rl_zoo3.exp_manager import ExperimentManager
    from rl_zoo3.utils import ALGOS

    setup_experiment, save_trained_model = ExperimentManager.setup_experiment, ExperimentManager.save_trained_model
    state = read_json(state_dir / STATE_FILE)
    elapsed = _Elapsed(state["elapsed_seconds"] if state else 0.0, started_at, state.get("cpu_seconds", 0.0) if state else 0.0)

    def resumed_setup_experiment(self: ExperimentManager) -> tuple[BaseAlgorithm, dict[str, Any]] | None:
        result = setup_experiment(self)
        if result is None or state is None:
            return result
        fresh, saved_hyperparams = result
        env = fresh.get_env()
        if "vec_normalize" in state:  # the zoo wrapped the env in a new VecNormalize: give it the run's statistics
            env = VecNormalize.load(str(state_dir / state["vec_normalize"]), fresh.get_vec_normalize_env().venv)
        model = ALGOS[self.algo].load(state_dir / state["model"], env=env, device=self.device, verbose=self.verbose)
        if "replay_buffer" in state:
            model.load_replay_buffer(state_dir / state["replay_buffer"], truncate_last_traj=True)
        model.set_random_seed(self.seed + model.num_timesteps)
        print(f"Resuming from step {model.num_timesteps} ({state_dir / state['model']})", flush=True)
        return model, saved_hyperparams

    def resumed_learn(self: ExperimentManager, model: BaseAlgorithm) -> None:
        kwargs: dict[str, Any] = {}
        if self.log_interval > -1:
            kwargs["log_interval"] = self.log_interval
        elif self.log_interval < -1:
            kwargs["log_interval"] = None
        callbacks = [
            *self.callbacks,
            EvalCheckpoints(state_dir, eval_freq, self.n_timesteps, elapsed),
            ResumePoints(state_dir, resume_freq, elapsed),
        ]
        try:
            if model.num_timesteps < self.n_timesteps:
                model.learn(
                    self.n_timesteps - model.num_timesteps,
                    callback=callbacks,
                    reset_num_timesteps=model.num_timesteps == 0,
                    **kwargs,
                )
        finally:
            model.get_env().close()

    def final_save_trained_model(self: ExperimentManager, model: BaseAlgorithm) -> None:
        save_trained_model(self, model)
        final = {"model": f"{self.save_path}/{self.env_name}.zip", "num_timesteps": model.num_timesteps}
        finish_run(state_dir, {**final, "wall_seconds": elapsed(), "cpu_seconds": elapsed.cpu()})

    ExperimentManager.setup_experiment = resumed_setup_experiment
    ExperimentManager.learn = resumed_learn
    ExperimentManager.save_trained_model = final_save_trained_model


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage="%(prog)s STATE_DIR --eval-freq N [--resume-freq N] -- RL_ZOO3_TRAIN_ARGS...",
    )
    parser.add_argument("state_dir", type=Path, help="the run's resume points, checkpoints and final.json")
    parser.add_argument("--eval-freq", type=positive_int, required=True, help="env steps between evaluation checkpoints")
    parser.add_argument("--resume-freq", type=positive_int, help="env steps between resume points (default: --eval-freq)")
    parser.add_argument(
        "--started-at", type=float, help="when the launcher started this process (epoch seconds; default: now)"
    )
    argv = sys.argv[1:]
    split = argv.index("--") if "--" in argv else len(argv)
    args, zoo_args = parser.parse_args(argv[:split]), argv[split + 1 :]
    if not zoo_args:
        parser.error("give the rl_zoo3.train arguments after --")
    resume_freq = args.eval_freq if args.resume_freq is None else args.resume_freq
    if args.eval_freq < 1 or resume_freq < 1:
        parser.error("--eval-freq and --resume-freq must be at least 1")
    lock = lock_run(args.state_dir)  # noqa: F841  (held until the process ends)
    if read_json(args.state_dir / FINAL_FILE) is not None:
        print(f"{args.state_dir} holds a finished run ({FINAL_FILE}): nothing to do")
        return
    install(args.state_dir, args.eval_freq, resume_freq, time.time() if args.started_at is None else args.started_at)
    from rl_zoo3.train import train

    sys.argv = ["rl_zoo3.train", *zoo_args]
    train()


if __name__ == "__main__":
    main()
