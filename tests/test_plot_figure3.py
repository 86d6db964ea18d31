"""benchmarks/paper/plot_figure3.py: a section per budget set (``--budgets``, ``--tag``), the rest of RESULTS.md untouched."""

import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def _rows(algo: str, env: str, budget: int, machine: str | None = None) -> list[dict]:
    rows = []
    for seed in (0, 1):
        for step in range(budget // 2, budget + 1, budget // 2):
            row = dict(algo=algo, env=env, seed=seed, budget=budget, timesteps=step, success_rate=0.5 + 0.1 * seed)
            rows.append(dict(row, final_distance=0.1, wall_seconds=step / 100))
            if machine is not None:
                rows[-1]["machine"] = machine
    return rows


def _plot(tmp_path: Path, *args: str) -> subprocess.CompletedProcess:
    command = [
        sys.executable, "-m", "benchmarks", "plot_figure3", "--summary", str(tmp_path / "summary.csv"),
        "--figure-dir", str(tmp_path / "figures"), "--results", str(tmp_path / "RESULTS.md"), *args,
    ]  # fmt: skip
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_sections_of_two_budget_sets(tmp_path):
    # An old file without the machine column, then rows that have it (as figure3.py merges them)
    old = pd.DataFrame(_rows("gcsl", "GoalFourRooms-v0", 1000) + _rows("trpo", "GoalFourRooms-v0", 1000))
    old.to_csv(tmp_path / "summary.csv", index=False)
    (tmp_path / "RESULTS.md").write_text("# Results\n\nwritten by hand\n")
    assert _plot(tmp_path, "--budgets", "1000").returncode == 0

    new = _rows("gcsl", "GoalPusher-v0", 200000, "CPU X, nproc = 2") + _rows("td3", "GoalFourRooms-v0", 200000, "CPU Y")
    pd.concat([old, pd.DataFrame(new)]).to_csv(tmp_path / "summary.csv", index=False)
    result = _plot(tmp_path, "--budgets", "200000", "1000000", "--tag", "paper")
    assert result.returncode == 0, result.stderr

    text = (tmp_path / "RESULTS.md").read_text()
    assert text.startswith("# Results\n\nwritten by hand\n")
    first = text[text.index("<!-- figure3:begin -->") : text.index("<!-- figure3:end -->")]
    paper = text[text.index("<!-- figure3-paper:begin -->") : text.index("<!-- figure3-paper:end -->")]
    assert "| GoalFourRooms-v0 | TRPO | 2 | 1000 | 0.55 ± 0.05 |" in first and "200000" not in first
    assert "not recorded" in first and "python -m benchmarks plot_figure3 --budgets 1000`" in first
    # pushing's 200000 is not its file's budget (1e6), navigation's is: two benchmark commands
    assert "| GoalPusher-v0 | GCSL | 2 | 200000 |" in paper and "| GoalFourRooms-v0 | TD3-HER (paper) | 2 |" in paper
    assert "CPU X, nproc = 2 (2 runs); CPU Y (2 runs)" in paper and "TRPO" not in paper
    assert "python -m benchmarks figure3 --seeds 2 --eval-freq 100000 --algos td3 --envs GoalFourRooms-v0\n" in paper
    assert "--timesteps 200000 --eval-freq 100000 --algos gcsl --envs GoalPusher-v0\n" in paper
    assert "-n 200000 --save-freq 100000" in paper
    for name in ("figure3_success.png", "figure3_distance.png", "figure3_paper_success.png"):
        assert (tmp_path / "figures" / name).read_bytes()[:4] == b"\x89PNG"

    # The first section is rewritten in place, the paper's kept
    assert _plot(tmp_path, "--budgets", "1000").returncode == 0
    assert (tmp_path / "RESULTS.md").read_text() == text
    assert "has no Figure 3 runs" in _plot(tmp_path, "--budgets", "5").stderr


def test_an_algorithm_has_one_colour_in_every_panel(tmp_path, monkeypatch):
    from benchmarks.paper import plot_figure3

    # TRPO is the second line of the first panel and the third of the second
    rows = [*_rows("gcsl", "GoalFourRooms-v0", 1000), *_rows("trpo", "GoalFourRooms-v0", 1000)]
    rows += [*_rows("gcsl", "GoalPusher-v0", 1000), *_rows("td3_sb3her", "GoalPusher-v0", 1000)]
    rows += _rows("trpo", "GoalPusher-v0", 1000)
    saved = []
    monkeypatch.setattr(plot_figure3, "save_figure", lambda fig, path: saved.append(fig))
    plot_figure3.plot_metric(pd.DataFrame(rows), "success_rate", tmp_path / "success.png")
    (fig,) = saved
    for ax in fig.axes:
        for line in ax.get_lines():
            algo = next(name for name, label in plot_figure3.LABELS.items() if line.get_label().startswith(f"{label} ("))
            assert line.get_color() == plot_figure3.COLORS[algo]
    assert len(set(plot_figure3.COLORS.values())) == len(plot_figure3.ALGOS)


def test_a_command_per_seed_count():
    from benchmarks.paper import plot_figure3

    # GCSL with seeds 0 and 1, TD3-HER with seed 1 only: each command runs exactly the seeds in the table
    rows = _rows("gcsl", "GoalFourRooms-v0", 200000) + _rows("td3", "GoalFourRooms-v0", 200000)
    summary = pd.DataFrame(rows)
    summary = summary[(summary.algo == "gcsl") | (summary.seed == 1)]
    commands, zoo_commands = plot_figure3.benchmark_commands(summary, 10000)
    assert commands == [
        "python -m benchmarks figure3 --seeds 2 --algos gcsl --envs GoalFourRooms-v0",
        "python -m benchmarks figure3 --seeds 1 --first-seed 1 --algos td3 --envs GoalFourRooms-v0",
    ]
    assert [command.split()[4] for command in zoo_commands] == ["gcsl", "td3"]
