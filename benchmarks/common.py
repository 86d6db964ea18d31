"""Setup shared by the benchmark scripts: the machine description, medians, a markdown table and CSV output."""

import csv
import os
import platform
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch as th

RESULTS_DIR = Path(__file__).resolve().parent / "results"


def cpu_model() -> str:
    """The CPU model name from ``/proc/cpuinfo`` (``platform.processor()`` elsewhere)."""
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def machine_info() -> dict[str, Any]:
    """CPU count and model, the 1-minute load average, torch's intra-op thread count and library versions."""
    return {
        "nproc": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "cpu": cpu_model(),
        "loadavg_1min": round(os.getloadavg()[0], 2),
        "torch_threads": th.get_num_threads(),
        "torch": th.__version__,
        "python": platform.python_version(),
    }


def median(values: Sequence[float]) -> float:
    """:return: the median of ``values``"""
    return float(np.median(np.asarray(values, dtype=np.float64)))


def format_value(value: Any) -> str:
    """Floats with 3 significant digits (4 from 1000 on), everything else as ``str``."""
    if isinstance(value, float):
        return f"{value:.0f}" if abs(value) >= 1000 else f"{value:.3g}"
    return str(value)


def print_table(rows: Sequence[dict[str, Any]], columns: Sequence[str]) -> None:
    """
    Print rows as a markdown table.

    :param rows: one dict per row
    :param columns: the keys to print, in order
    """
    print("| " + " | ".join(columns) + " |")
    print("|" + "|".join(" --- " for _ in columns) + "|")
    for row in rows:
        print("| " + " | ".join(format_value(row[column]) for column in columns) + " |")


def write_csv(rows: Sequence[dict[str, Any]], name: str) -> Path:
    """
    Write rows to ``benchmarks/results/<name>``; every row must have the keys of the first one.

    :param rows: one dict per row
    :param name: file name
    :return: the path written
    """
    RESULTS_DIR.mkdir(exist_ok=True)
    path = RESULTS_DIR / name
    with open(path, "w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path
