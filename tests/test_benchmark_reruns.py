"""benchmarks/offline/offline.py and benchmarks/paper/figure6.py: each finished run is saved at once, and a rerun skips it."""

import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def run_script(name: str, *args: str) -> str:
    result = subprocess.run(
        [sys.executable, "-m", "benchmarks", name.removesuffix(".py"), *args],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
        cwd=ROOT,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    return result.stdout


def test_offline_rerun_skips_finished_runs_and_adds_new_ones(tmp_path):
    output = tmp_path / "offline.csv"
    tiny = ["--envs", "GoalFourRooms-v0", "--episodes", "3", "--gradient-steps", "40", "--eval-freq", "20"]
    tiny += ["--eval-episodes", "2", "--seeds", "0", "--no-online", "--output", str(output)]
    first = run_script("offline.py", *tiny, "--kinds", "expert")
    assert "1 runs to do, 0 already" in first
    rows = pd.read_csv(output)
    assert rows[["data", "episodes", "budget"]].drop_duplicates().values.tolist() == [["expert", 3, 40]]
    assert rows["steps"].tolist() == [20, 40]

    again = run_script("offline.py", *tiny, "--kinds", "expert")
    assert "0 runs to do, 1 already" in again and "give another --output" in again
    assert "| GoalFourRooms-v0 | expert | 3 | 1 | 40 |" in again
    pd.testing.assert_frame_equal(pd.read_csv(output), rows)  # nothing redone, nothing lost

    run_script("offline.py", *tiny, "--kinds", "expert", "random")  # only the new dataset is trained
    grown = pd.read_csv(output)
    pd.testing.assert_frame_equal(grown.iloc[: len(rows)], rows)
    assert grown.iloc[len(rows) :]["data"].tolist() == ["random", "random"]


def test_figure6_rerun_skips_finished_runs(tmp_path):
    output = tmp_path / "figure6.csv"
    tiny = ["--methods", "gcsl", "--timesteps", "100", "--eval-freq", "50", "--demos", "2", "--pretrain-steps", "5"]
    tiny += ["--eval-episodes", "2", "--seeds", "0", "--output", str(output), "--state-dir", str(tmp_path / "runs")]
    assert "1 runs to do" in run_script("figure6.py", *tiny)
    rows = pd.read_csv(output)
    assert rows[["method", "timesteps"]].values.tolist() == [["expert", 0], ["gcsl", 0], ["gcsl", 50], ["gcsl", 100]]
    assert set(rows["budget"]) == {100}

    assert "0 runs to do" in run_script("figure6.py", *tiny)
    pd.testing.assert_frame_equal(pd.read_csv(output), rows)

    # a second budget goes to the same CSV; the plot shows one budget, the largest unless told
    run_script("figure6.py", *[str(150) if arg == "100" else arg for arg in tiny])
    assert set(pd.read_csv(output)["budget"]) == {100, 150}
    plot = ["--csv", str(output), "--output", str(tmp_path / "figure6.png")]
    assert "(step 150) |" in run_script("plot_figure6.py", *plot)
    printed = run_script("plot_figure6.py", *plot, "--budget", "100", "--steps", "50", "100", "--per-seed")
    assert "(step 100) |" in printed
    success = rows.loc[rows["method"] == "gcsl"].set_index("timesteps")["success_rate"]
    # the steps table: success at 50 and 100 steps and its mean after step 0, over the one seed
    cells = [f"{value:.2f} ± 0.00" for value in (success[50], success[100], success[[50, 100]].mean())]
    assert "| GCSL | 1 | " + " | ".join(cells) + " |" in printed
    assert "| GCSL | 0 | " + " | ".join(f"{value:.2f}" for value in success) + " |" in printed  # --per-seed
