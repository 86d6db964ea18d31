"""benchmarks/paper/final_success.py: final success of benchmark runs side by side, with pooled Wilson intervals."""

import subprocess
import sys
from pathlib import Path

import pytest

from benchmarks.paper import final_success

ROOT = Path(__file__).resolve().parents[1]


def test_wilson_interval():
    low, high = final_success.wilson_interval(45, 50)
    assert low == pytest.approx(0.7864, abs=1e-3) and high == pytest.approx(0.9565, abs=1e-3)
    assert final_success.wilson_interval(50, 50)[1] == pytest.approx(1.0)


def test_table_of_figure3_and_ablation_rows(tmp_path):
    summary, variants = tmp_path / "summary.csv", tmp_path / "variants.csv"
    summary.write_text(
        "algo,env,seed,budget,timesteps,success_rate,final_distance,wall_seconds\n"
        + "".join(f"td3,E,{seed},20,{step},{rate},0.05,1\n" for seed in (0, 1) for step, rate in ((10, 0.5), (20, 0.9)))
        + "td3,E,0,99,99,0.1,0.3,1\n"  # another budget: left out
    )
    variants.write_text(
        "env,variant,seed,timesteps,eval_timesteps,success_rate,final_distance,wall_seconds\n"
        "E,tv,0,20,10,0.4,0.1,1\nE,tv,0,20,20,1.0,0.02,1\n"
    )
    paths = ["--summary", str(summary), "--variants-csv", str(variants)]
    command = [sys.executable, "-m", "benchmarks", "final_success", "--env", "E", "--budget", "20", *paths]
    out = subprocess.run(
        [*command, "--figure3", "td3", "--variants", "tv", "--last", "2"],
        capture_output=True,
        text=True,
        cwd=ROOT,
    )
    assert out.returncode == 0, out.stderr
    td3, tv = [line for line in out.stdout.splitlines() if "figure3.py" in line or "ablation.py" in line]
    assert "| 2 | 20 | 0.90, 0.90 | 0.90 ± 0.00 | 0.70 ± 0.00 |" in td3 and "0.90 [0.83, 0.94]" in td3  # 90 of 100 episodes
    assert "| 1 | 20 | 1.00 |" in tv
    missing = subprocess.run([*command, "--figure3", "gcsl"], capture_output=True, text=True, cwd=ROOT)
    assert missing.returncode == 2 and "has no 'gcsl' runs on E at budget 20" in missing.stderr
