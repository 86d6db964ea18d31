"""``benchmarks.speed.soak`` and ``plot_soak``: a short soak writes its CSV as it goes; the plot and the table come from it."""

import subprocess
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]


def test_a_short_soak_records_the_rss_and_the_table_comes_from_its_csv(tmp_path):
    csv, doc, figure = tmp_path / "soak.csv", tmp_path / "reliability.md", tmp_path / "soak.png"
    lab = [sys.executable, "-m", "benchmarks"]
    soak = [*lab, "soak", "--steps", "400", "--buffer-size", "200", "--every", "100", "--csv", str(csv)]
    subprocess.run(soak, check=True, cwd=ROOT, capture_output=True, timeout=300)
    rows = pd.read_csv(csv)
    # the buffer fills (it stores an episode when it ends) and stays full
    assert list(rows["step"]) == [0, 100, 200, 300, 400] and rows["buffer_full"].is_monotonic_increasing
    assert list(rows["buffer_full"])[:2] == [0, 0] and list(rows["buffer_full"])[-2:] == [1, 1]
    assert (rows["buffer_size"] == 200).all() and rows["machine"].notna().all()
    doc.write_text("<!-- soak-table:begin -->\nold\n<!-- soak-table:end -->\n")
    plot = [*lab, "plot_soak", "--csv", str(csv), "--doc", str(doc), "--figure", str(figure)]
    subprocess.run(plot, check=True, cwd=ROOT, capture_output=True, timeout=300)
    assert "| 400 |" in doc.read_text() and "old" not in doc.read_text() and figure.stat().st_size > 0
