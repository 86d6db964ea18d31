"""benchmarks/success_by_goal.py: episodes split by the kind of goal, success against the env's own threshold."""

import subprocess
import sys
from pathlib import Path

import numpy as np

import sb3_gcsl.envs  # noqa: F401
from sb3_gcsl import GCSL

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import success_by_goal


class ZeroAction:
    """Engines off: the lander falls, reaching landed goals near the pad and leaving the hovering ones it passes."""

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        return np.zeros(2, dtype=np.float32), state


def test_lunar_lander_goals_are_split_into_landed_and_hovering():
    results = success_by_goal.episodes(ZeroAction(), "GoalLunarLanderContinuous-v0", seed=0, n_episodes=20)
    assert {result["group"] for result in results} == {"landed", "hovering"}
    for result in results:
        assert result["success"] == (result["final"] < 0.08) and result["reached"] == (result["closest"] < 0.08)
        assert result["closest"] <= result["final"]
    rows = success_by_goal.table_rows("zero", success_by_goal.LANDER_GOALS, results)
    assert [row["goals"] for row in rows] == ["landed", "hovering", "all"]
    assert sum(row["episodes"] for row in rows[:2]) == rows[2]["episodes"] == 20
    assert rows[1]["success"] == "0.00"  # a falling lander ends on the ground, not above it


def test_command_line_on_four_rooms(tmp_path):
    path = tmp_path / "model.zip"
    GCSL("MultiInputPolicy", "GoalFourRooms-v0", seed=0).save(path)
    script = Path(success_by_goal.__file__)
    result = subprocess.run(
        [sys.executable, str(script), "--episodes", "8", "--sampled", str(path)], capture_output=True, text=True, timeout=300
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert "| model (0 steps, greedy) | bottom-left (start) |" in result.stdout and "sampled) | all | 8 |" in result.stdout
