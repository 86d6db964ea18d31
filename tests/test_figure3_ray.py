"""``benchmarks/paper/figure3.py --ray-address``: runs go to a Ray cluster (here a local one the test starts) and their rows
to the same ``summary.csv``."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

ray = pytest.importorskip("ray", reason='the cluster extra: pip install -e ".[cluster]"')

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def ray_address():
    """A local Ray cluster of 2 CPUs, started and shut down by this test; its address."""
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(num_cpus=2, include_dashboard=False, object_store_memory=100 * 1024**2, log_to_driver=False)
    try:
        yield ray.get_runtime_context().gcs_address
    finally:
        ray.shutdown()


def test_two_runs_on_a_local_ray_cluster(tmp_path, ray_address):
    command = [
        sys.executable, "-m", "benchmarks", "figure3", "--ray-address", ray_address, "--seeds", "2", "--timesteps", "300",
        "--eval-freq", "150", "--eval-episodes", "2", "--algos", "gcsl", "--envs", "GoalFourRooms-v0",
        "--log-folder", str(tmp_path / "logs"), "--output", str(tmp_path / "summary.csv"),
    ]  # fmt: skip
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    with open(tmp_path / "summary.csv", newline="") as file:
        rows = list(csv.DictReader(file))
    assert [(row["seed"], row["timesteps"]) for row in rows] == [("0", "150"), ("0", "300"), ("1", "150"), ("1", "300")]
    assert result.stdout.count("done ") == 2
    # Both trained in Ray workers: each run's training process wrote its final model
    for seed in (0, 1):
        assert (tmp_path / "logs" / f"gcsl_GoalFourRooms-v0_seed{seed}_n300" / "run_state" / "final.json").is_file()
