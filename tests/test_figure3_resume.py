"""
``benchmarks/paper/figure3.py`` stopped by SIGKILL resumes from its last resume point when the same command is rerun, ends
with the same number of steps, and does not redo finished runs (nor those whose rows ``summary.csv`` has);
``summary.csv`` only gains rows.
"""

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BUDGET, EVAL_FREQ = 600, 200
RUN = f"gcsl_GoalFourRooms-v0_seed0_n{BUDGET}"


def _figure3(tmp_path: Path) -> list[str]:
    return [
        sys.executable, "-m", "benchmarks", "figure3", "--seeds", "1", "--timesteps", str(BUDGET), "--eval-freq",
        str(EVAL_FREQ), "--eval-episodes", "2", "--algos", "gcsl", "--envs", "GoalFourRooms-v0",
        "--log-folder", str(tmp_path / "logs"), "--output", str(tmp_path / "summary.csv"),
    ]  # fmt: skip


def _summary(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as file:
        return list(csv.DictReader(file))


def test_resume_after_sigkill(tmp_path):
    summary = tmp_path / "summary.csv"
    # A row of an earlier benchmark, which every later invocation keeps
    summary.write_text(
        "algo,env,seed,budget,timesteps,success_rate,final_distance,wall_seconds\n"
        "gcsl,GoalFourRooms-v0,0,15000,2500,0.3,0.2229,30.3\n"
    )
    state_dir = tmp_path / "logs" / RUN / "run_state"
    process = subprocess.Popen(
        _figure3(tmp_path), cwd=ROOT, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        deadline = time.monotonic() + 120
        while not (state_dir / "state.json").is_file():
            assert process.poll() is None, "figure3.py ended before its first resume point"
            assert time.monotonic() < deadline, "no resume point within 120 s"
            time.sleep(0.02)
    finally:
        # SIGKILL to the benchmark, its pool worker and the training process: no cleanup anywhere
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()
    assert not (state_dir / "final.json").exists(), "the run finished before it was killed"
    resume_step = json.loads((state_dir / "state.json").read_text())["num_timesteps"]
    assert EVAL_FREQ <= resume_step < BUDGET
    assert len(_summary(summary)) == 1

    subprocess.run(_figure3(tmp_path), cwd=ROOT, check=True, capture_output=True, timeout=900)
    log = (tmp_path / "logs" / RUN / "train_2.log").read_text()
    assert f"Resuming from step {resume_step}" in log
    final = json.loads((state_dir / "final.json").read_text())
    assert final["num_timesteps"] == BUDGET
    rows = _summary(summary)
    assert [row["timesteps"] for row in rows] == ["200", "400", "600", "2500"]
    assert rows[-1]["budget"] == "15000" and {row["budget"] for row in rows[:-1]} == {str(BUDGET)}
    # Training time (wall-clock and the process's CPU time) accumulates over the two segments
    assert 0 < float(rows[0]["wall_seconds"]) < float(rows[2]["wall_seconds"])
    assert 0 < float(rows[0]["cpu_seconds"]) < float(rows[2]["cpu_seconds"])

    # A finished run is neither trained nor evaluated again, and the summary keeps its rows
    before = summary.read_text()
    subprocess.run(_figure3(tmp_path), cwd=ROOT, check=True, capture_output=True, timeout=900)
    assert not (tmp_path / "logs" / RUN / "train_3.log").exists()
    assert summary.read_text() == before

    # Nor is it when only summary.csv remembers it (a fresh checkout: the git-ignored log folder is gone)
    shutil.rmtree(tmp_path / "logs")
    result = subprocess.run(_figure3(tmp_path), cwd=ROOT, check=True, capture_output=True, text=True, timeout=900)
    assert f"already, kept as it is: gcsl GoalFourRooms-v0 seed 0 ({BUDGET} steps)" in result.stdout
    assert "to run it again, give another --output" in result.stdout
    assert not (tmp_path / "logs" / RUN).exists()
    assert summary.read_text() == before


def test_other_settings_are_refused(tmp_path):
    (tmp_path / "logs" / RUN).mkdir(parents=True)
    (tmp_path / "logs" / RUN / "run.json").write_text(json.dumps({"eval_freq": 100, "overrides": []}))
    result = subprocess.run(_figure3(tmp_path), cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert result.returncode == 2 and "holds this run started with" in result.stderr


def test_on_policy_run_resumes_at_a_rollout_boundary(tmp_path):
    # TRPO with 64-step rollouts and a 300-step budget ends at 320 steps; its resume points are rollout boundaries
    # (128 here), so a run killed after one ends at 320 too. The sleep (a zoo callback) leaves time for the kill.
    state_dir = tmp_path / "state"
    command = [
        sys.executable, "-m", "benchmarks", "resumable_train", str(state_dir), "--eval-freq", "100", "--",
        "--algo", "trpo", "--env", "GoalFourRooms-v0", "--gym-packages", "sb3_gcsl.envs", "-conf",
        "zoo_hyperparams/trpo.yml", "--seed", "0", "-n", "300", "--eval-freq", "-1", "--num-threads", "1",
        "-f", str(tmp_path), "-params", "n_steps:64", "batch_size:64",
    ]  # fmt: skip
    sleep = "callback:[{'tests.resume_worker.SleepCallback': dict(seconds=0.02)}]"
    env = os.environ | {"PYTHONPATH": str(ROOT)}  # tests.resume_worker, for the training process
    process = subprocess.Popen([*command, sleep], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while not (state_dir / "state.json").is_file():
            assert process.poll() is None, "the run ended before its first resume point"
            assert time.monotonic() < deadline, "no resume point within 120 s"
            time.sleep(0.02)
    finally:
        process.kill()
        process.wait()
    assert not (state_dir / "final.json").exists(), "the run finished before it was killed"
    assert json.loads((state_dir / "state.json").read_text())["num_timesteps"] == 128

    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    assert "Resuming from step 128" in result.stdout
    assert json.loads((state_dir / "final.json").read_text())["num_timesteps"] == 320
    assert sorted(path.name for path in (state_dir / "checkpoints").glob("*.zip")) == [
        "rl_model_100_steps.zip", "rl_model_200_steps.zip", "rl_model_300_steps.zip"
    ]  # fmt: skip
    assert not list(state_dir.glob("resume_*"))  # a finished run keeps no resume point
