"""Checkpoint and resume: a training process killed with SIGKILL resumes from its last checkpoint without losing data."""

import subprocess
import sys
import time
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from sb3_gcsl import GCSL
from tests.resume_worker import GCSL_KWARGS, PREFIX

TOTAL_STEPS, SAVE_FREQ = 1_000, 100


def last_checkpoint(checkpoint_dir: Path) -> tuple[int, GCSL]:
    """
    The latest checkpoint that loads: one the process was writing when it was killed may be incomplete.

    :param checkpoint_dir: CheckpointCallback's folder
    :return: its step and the model with its replay buffer
    """
    steps = sorted((int(path.stem.split("_")[-2]) for path in checkpoint_dir.glob(f"{PREFIX}_*_steps.zip")), reverse=True)
    for step in steps:
        try:
            model = GCSL.load(checkpoint_dir / f"{PREFIX}_{step}_steps.zip", env=gym.make("PointGoal-v0"))
            with warnings.catch_warnings():  # "ended early": the episode running at save time, checked below
                warnings.simplefilter("ignore", UserWarning)
                model.load_replay_buffer(checkpoint_dir / f"{PREFIX}_replay_buffer_{step}_steps.pkl")
        except (ValueError, FileNotFoundError):
            continue
        return step, model
    raise AssertionError(f"No complete checkpoint among steps {steps}")


@pytest.mark.slow
def test_resume_after_sigkill(tmp_path):
    process = subprocess.Popen(
        [sys.executable, "-m", "tests.resume_worker", str(tmp_path), str(TOTAL_STEPS), str(SAVE_FREQ), "0.005"],
        cwd=Path(__file__).parents[1],
    )
    try:
        deadline = time.monotonic() + 60
        # The second checkpoint's model is written after the first one's replay buffer is complete
        while not (tmp_path / f"{PREFIX}_{2 * SAVE_FREQ}_steps.zip").exists():
            assert process.poll() is None, "the worker ended before its second checkpoint"
            assert time.monotonic() < deadline, "no checkpoint within 60 s"
            time.sleep(0.05)
        assert process.poll() is None, "the worker finished before it was killed"
        process.kill()  # SIGKILL: no cleanup, possibly in the middle of writing a checkpoint
    finally:
        process.kill()
        process.wait()

    step, model = last_checkpoint(tmp_path)
    assert SAVE_FREQ <= step < TOTAL_STEPS and step % SAVE_FREQ == 0
    assert model.num_timesteps == step
    saved = model.replay_buffer
    # CheckpointCallback saves at step `step` before that step's transition is stored, so the buffer holds step - 1
    n_rows = saved.pos
    assert n_rows == step - 1
    checkpoint = {
        "actions": saved.actions[:n_rows].copy(),
        "next_achieved_goals": saved.next_achieved_goals[:n_rows].copy(),
        "steps_to_end": saved.steps_to_end[:n_rows].copy(),
        **{key: values[:n_rows].copy() for key, values in saved.observations.items()},
    }
    # The checkpoint holds what the uninterrupted run had collected by then
    reference = GCSL("MultiInputPolicy", "PointGoal-v0", **GCSL_KWARGS).learn(step).replay_buffer
    for key in saved.observations:
        assert np.array_equal(checkpoint[key], reference.observations[key][:n_rows])
    assert np.array_equal(checkpoint["actions"], reference.actions[:n_rows])

    model.learn(TOTAL_STEPS - step, reset_num_timesteps=False)
    assert model.num_timesteps == TOTAL_STEPS
    resumed = model.replay_buffer
    assert resumed.pos == n_rows + TOTAL_STEPS - step  # no wrap-around: nothing was overwritten
    for key in saved.observations:
        assert np.array_equal(resumed.observations[key][:n_rows], checkpoint[key])
    assert np.array_equal(resumed.actions[:n_rows], checkpoint["actions"])
    assert np.array_equal(resumed.next_achieved_goals[:n_rows], checkpoint["next_achieved_goals"])
    # Finished episodes keep their relabeling; the one running at save time became a shorter, finished trajectory
    assert np.array_equal(resumed.steps_to_end[:n_rows], checkpoint["steps_to_end"])
    running = n_rows - int(np.flatnonzero(reference.steps_to_end[:n_rows, 0] == 1).max(initial=-1)) - 1
    finished = n_rows - running
    assert np.array_equal(checkpoint["steps_to_end"][:finished], reference.steps_to_end[:finished])
    assert checkpoint["steps_to_end"][finished:, 0].tolist() == list(range(running, 0, -1))
