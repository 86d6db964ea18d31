"""benchmarks/paper/reference_policies.py: random and zero-action policies under the paper's evaluation protocol."""

import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from gymnasium import spaces

from benchmarks.paper import reference_policies

OBSERVATION = {"observation": np.zeros((3, 2)), "desired_goal": np.zeros((3, 2))}


def test_actions_of_box_and_discrete_spaces():
    box = spaces.Box(-1, 1, (2,), np.float32)
    actions, state = reference_policies.ReferencePolicy(box, "zero", 0).predict(OBSERVATION, state="s")
    assert actions.shape == (3, 2) and not actions.any() and state == "s"
    actions, _ = reference_policies.ReferencePolicy(box, "random", 0).predict(OBSERVATION)
    assert actions.shape == (3, 2) and np.all(np.abs(actions) <= 1) and len(np.unique(actions)) == 6
    actions, _ = reference_policies.ReferencePolicy(spaces.Discrete(4), "zero", 0).predict(OBSERVATION)
    assert actions.tolist() == [0, 0, 0]
    with pytest.raises(ValueError, match="kind must be 'random' or 'zero'"):
        reference_policies.ReferencePolicy(box, "greedy", 0)


def test_command_writes_one_row_per_env_policy_and_seed(tmp_path):
    output = tmp_path / "reference.csv"
    command = [sys.executable, "-m", "benchmarks", "reference_policies", "--envs", "GoalFourRooms-v0", "--seeds", "0", "1"]
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([*command, "--eval-episodes", "2", "--output", str(output)], capture_output=True, text=True, cwd=root)
    assert out.returncode == 0, out.stderr
    with open(output) as file:
        rows = list(csv.DictReader(file))
    assert [(row["policy"], row["seed"]) for row in rows] == [("random", "0"), ("random", "1"), ("zero", "0"), ("zero", "1")]
    assert "| GoalFourRooms-v0 |" in out.stdout
