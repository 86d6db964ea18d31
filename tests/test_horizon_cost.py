"""benchmarks/speed/horizon_cost.py runs and writes one row per component and policy, and the per-step ratio."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent

pytestmark = pytest.mark.slow


def test_command_writes_the_components():
    output = "horizon_cost_test.csv"
    command = [
        sys.executable,
        "-m",
        "benchmarks",
        "horizon_cost",
        "--env",
        "GoalFourRooms-v0",
        "--rounds",
        "2",
        "--warmup",
        "200",
    ]
    command += ["--gradient-steps", "2", "--act-calls", "2", "--output", output]
    path = ROOT / "benchmarks" / "results" / output
    try:
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True, timeout=300)
        with open(path) as file:
            rows = list(csv.DictReader(file))
    finally:
        path.unlink(missing_ok=True)
    components = [(row["component"], row["policy"]) for row in rows]
    assert components[:6] == [(c, p) for c in ("train", "act", "env step") for p in ("time-varying", "time-invariant")]
    assert components[6][0] == "one env step of training" and float(rows[6]["ratio"]) > 0
