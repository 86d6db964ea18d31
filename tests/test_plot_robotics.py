"""``benchmarks.robotics.plot_robotics``: tables of the gymnasium-robotics runs between the doc's markers, and the figure."""

from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def _rows(algo: str, seed: int, successes: list[float], seconds: float | None, budget: int = 20_000) -> list[dict]:
    """``seconds``: the run's CPU time to its budget (None: not recorded); its wall-clock time is twice that"""
    steps = [budget * (index + 1) // len(successes) for index in range(len(successes))]
    return [
        dict(algo=algo, env="PointMaze_UMaze-v3", seed=seed, budget=budget, timesteps=step, success_rate=success,
             final_distance=1 - success, wall_seconds=2 * (seconds or 1) * step / budget,
             cpu_seconds=seconds * step / budget if seconds else None, machine="AMD EPYC, nproc = 2")
        for step, success in zip(steps, successes, strict=True)
    ]  # fmt: skip


def test_tables_replace_the_marked_text_and_compare_times(tmp_path):
    from benchmarks.robotics import plot_robotics

    rows = _rows("gcsl", 0, [0.2, 0.4], 100) + _rows("gcsl", 1, [0.4, 0.6], 140)
    rows += _rows("td3_sb3her", 0, [0.0, 0.8], 480) + _rows("gcsl", 0, [0.1], 10, budget=10_000)  # a smaller budget
    rows += _rows("gcsl_5bins", 0, [0.1, 0.3], None)  # a run of code that did not record its CPU time
    rows += _rows("sac_sb3her", 0, [0.5], 60, budget=10_000)  # a row run to half the budget only
    csv, doc, figure = tmp_path / "robotics.csv", tmp_path / "robotics.md", tmp_path / "robotics.png"
    pd.DataFrame(rows).to_csv(csv, index=False)
    doc.write_text(f"intro\n\n{plot_robotics.BEGIN}\nold table\n{plot_robotics.END}\n\nafter\n")
    plot_robotics.main(["--csv", str(csv), "--doc", str(doc), "--figure", str(figure)])
    text = doc.read_text()
    assert text.startswith("intro\n\n") and text.endswith("\n\nafter\n") and "old table" not in text
    # GCSL: two seeds of the 20,000-step budget (the 10,000-step run is left out), final distances at the end, 120 s of
    # CPU against TD3's 480 s
    assert "| GCSL | 2 | 0.30 ± 0.10 | 0.50 ± 0.10 | 0.500 ± 0.100 | 100, 140 | 0.25 |" in text
    assert "| TD3 + SB3 HER | 1 | 0.00 | 0.80 | 0.200 | 480 | 1.00 |" in text
    assert "| GCSL, 5 bins | 1 | 0.10 | 0.30 | 0.700 | - | - |" in text
    # compared with TD3's 240 s to the same 10,000 steps, not its 480 s to 20,000; its final distance at its own budget
    assert "| SAC + SB3 HER | 1 | 0.50 | - | 0.500 | 60 | 0.25 |" in text
    assert figure.stat().st_size > 0
    # rerun: the same text, markers kept once
    plot_robotics.main(["--csv", str(csv), "--doc", str(doc), "--figure", str(figure)])
    assert doc.read_text() == text and text.count(plot_robotics.BEGIN) == 1


def test_tables_show_about_each_quarter_of_the_budget():
    from benchmarks.robotics.plot_robotics import shown_steps

    assert shown_steps(list(range(10_000, 100_001, 10_000))) == [30_000, 50_000, 80_000, 100_000]
    assert shown_steps([10_000, 20_000]) == [10_000, 20_000]
