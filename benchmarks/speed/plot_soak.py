"""
Plot the soak run (``benchmarks/speed/soak.py``, ``benchmarks/results/soak_rss.csv``): the RSS against env steps with
the step where the buffer became full, in ``docs/figures/soak_rss.png``, and its summary table (steps, time, the RSS
when the buffer is full and its spread after) between ``<!-- soak-table:begin -->`` and ``<!-- soak-table:end -->``
of ``docs/reliability.md``::

    python -m benchmarks plot_soak
"""

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd

from benchmarks.common import generator_parser, markdown_table, save_figure, write_between_markers

BEGIN, END = "<!-- soak-table:begin -->", "<!-- soak-table:end -->"


def plot(rows: pd.DataFrame, path: Path) -> None:
    """
    :param rows: the rows of ``soak_rss.csv``
    :param path: the PNG file
    """
    buffer_size = int(rows["buffer_size"].iloc[0])
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(rows["step"], rows["rss_mib"], lw=1.5)
    ax.axvline(buffer_size, color="grey", ls="--", lw=1, label=f"buffer full ({buffer_size:,} steps)")
    ax.set_xlabel("env steps")
    ax.set_ylabel("RSS (MiB)")
    ax.set_ylim(0, rows["rss_mib"].max() * 1.15)
    ax.set_title("GCSL soak on GoalFourRooms-v0: resident memory")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def table(rows: pd.DataFrame) -> str:
    """
    :param rows: the rows of ``soak_rss.csv``
    :return: the summary: steps, seconds, steps/s, the RSS at the first record with a full buffer, its range and its
        spread (range / median) from then on, and the machine
    """
    full = rows.loc[rows["buffer_full"].astype(bool), "rss_mib"]
    last = rows.iloc[-1]
    summary = {
        "steps": f"{int(last['step']):,}",
        "seconds": f"{last['seconds']:.0f}",
        "steps/s": f"{last['step'] / last['seconds']:.0f}",
        "RSS when full (MiB)": f"{full.iloc[0]:.1f}",
        "RSS min-max after full (MiB)": f"{full.min():.1f}-{full.max():.1f}",
        "spread / median": f"{(full.max() - full.min()) / full.median():.2%}",
    }
    return f"Machine: {last['machine']}.\n\n{markdown_table([summary], list(summary))}"


def main(argv: Sequence[str] | None = None) -> None:
    """
    Plot ``soak_rss.csv`` and write its table.

    :param argv: the arguments (None: the command line's)
    """
    parser = generator_parser(__doc__, "soak_rss.csv", "soak_rss.png", "reliability.md")
    args = parser.parse_args(argv)
    rows = pd.read_csv(args.csv)
    if not rows["buffer_full"].astype(bool).any():
        parser.error(f"{args.csv} has no record with a full buffer: the run stopped before it filled")
    plot(rows, args.figure)
    text = table(rows)
    write_between_markers(text, args.doc, BEGIN, END)
    print(text)


if __name__ == "__main__":
    main()
