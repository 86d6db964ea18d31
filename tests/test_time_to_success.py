"""benchmarks/speed/time_to_success.py: the time-to-target summary (no training)."""

import pandas as pd

from benchmarks.speed import time_to_success


def rows(learner: str, seed: int, curve: list[tuple[int, float, float]]) -> list[dict]:
    return [
        dict(
            env="E",
            learner=learner,
            seed=seed,
            timesteps=step,
            success_rate=success,
            final_distance=0.0,
            train_seconds=seconds,
            train_cpu_seconds=seconds / 2,
        )
        for step, success, seconds in curve
    ]


def test_time_to_target_takes_the_first_evaluation_at_the_target():
    runs = pd.DataFrame(rows("gcsl", 0, [(1000, 0.5, 10.0), (2000, 0.8, 20.0), (3000, 0.9, 30.0)]))
    assert time_to_success.time_to_target(runs, 0.8) == {"steps": 2000, "seconds": 20.0, "cpu_seconds": 10.0, "reached": True}
    missed = time_to_success.time_to_target(runs, 0.95)
    assert missed["reached"] is False and missed["steps"] == 3000


def test_summary_pairs_the_learners_of_each_seed():
    results = pd.DataFrame(
        rows("gcsl", 0, [(1000, 0.9, 10.0)])
        + rows("td3", 0, [(1000, 0.5, 40.0), (2000, 0.85, 50.0)])
        + rows("gcsl", 1, [(1000, 0.7, 12.0), (2000, 0.7, 30.0)])
        + rows("td3", 1, [(1000, 0.9, 60.0)])
        + rows("gcsl", 2, [(1000, 0.9, 5.0)])  # no td3 run for seed 2 yet: not paired
    )
    (row,) = time_to_success.summarize(results, 0.8)
    assert row["seeds"] == 2
    assert row["gcsl steps"] == ">1500"  # seed 1 missed the target: its whole budget counts, marked
    assert row["td3 steps"] == "1500"
    assert row["gcsl / td3 seconds (median; per seed)"] == "0.35 (0.20, 0.50)"
