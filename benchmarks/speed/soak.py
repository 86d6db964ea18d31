"""Soak test (not CI): train GCSL for a long run with a replay buffer that fills and wraps, and record the RSS.

The buffer is allocated with ``np.zeros``, whose pages the OS maps lazily, so the RSS grows while the buffer fills;
once it is full (and overwrites its oldest transitions) the RSS must stay flat. The script writes the RSS curve to a
CSV and a PNG and prints the spread of the RSS after the buffer is full.

To reach 1M steps on a small CPU, it trains a small net ([64, 64]) with one gradient step per episode (50 env steps)
instead of the default one per env step, on ``GoalFourRooms-v0`` (the paper's four-rooms navigation, no physics
engine).

Usage: ``nice -n 10 python -m benchmarks soak [--steps 1000000] [--buffer-size 100000]``
"""

import argparse
import time
from pathlib import Path

import numpy as np
import torch as th
from stable_baselines3.common.callbacks import BaseCallback

import sb3_gcsl.envs  # noqa: F401  (registers GoalFourRooms-v0)
from benchmarks.common import REPO, RESULTS_DIR, save_figure, write_csv
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import positive_int

COLUMNS = ("step", "seconds", "rss_mib", "buffer_full")


def rss_mib() -> float:
    """The resident set size of this process in MiB (``VmRSS`` of /proc/self/status)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("No VmRSS in /proc/self/status")


class RSSRecorder(BaseCallback):
    """
    Record (step, seconds, RSS in MiB, buffer full) every ``every`` steps, and write the rows to ``path`` as they come.

    :param every: recording period in env steps
    :param path: CSV file
    """

    def __init__(self, every: int, path: Path):
        super().__init__()
        self.every = every
        self.path = path
        self.rows: list[tuple[int, float, float, bool]] = []
        self.start = time.perf_counter()

    def _on_training_start(self) -> None:
        write_csv([], self.path, COLUMNS)
        self._record()

    def _record(self) -> None:
        row = (self.num_timesteps, time.perf_counter() - self.start, rss_mib(), self.model.replay_buffer.full)
        self.rows.append(row)
        written = (row[0], f"{row[1]:.1f}", f"{row[2]:.2f}", int(row[3]))
        write_csv([dict(zip(COLUMNS, written, strict=True))], self.path, COLUMNS, append=True)

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            self._record()
        return True


def plot(rows: list[tuple[int, float, float, bool]], buffer_size: int, path: Path) -> None:
    """
    Plot the RSS against env steps, with the step where the buffer became full.

    :param rows: rows of ``RSSRecorder``
    :param buffer_size: replay buffer size (steps at which it is full, one env)
    :param path: PNG file
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps, _, rss, _ = zip(*rows, strict=True)
    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(steps, rss, lw=1.5)
    ax.axvline(buffer_size, color="grey", ls="--", lw=1, label=f"buffer full ({buffer_size:,} steps)")
    ax.set_xlabel("env steps")
    ax.set_ylabel("RSS (MiB)")
    ax.set_ylim(0, max(rss) * 1.15)
    ax.set_title("GCSL soak on GoalFourRooms-v0: resident memory")
    ax.legend(loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=positive_int, default=1_000_000)
    parser.add_argument("--buffer-size", type=positive_int, default=100_000)
    parser.add_argument("--every", type=positive_int, default=10_000, help="RSS recording period in steps")
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / "soak_rss.csv")
    parser.add_argument("--png", type=Path, default=REPO / "docs/figures/soak_rss.png")
    args = parser.parse_args()

    th.set_num_threads(1)
    model = GCSL(
        "MultiInputPolicy",
        "GoalFourRooms-v0",
        buffer_size=args.buffer_size,
        gradient_steps=1,
        policy_kwargs=dict(net_arch=[64, 64]),
        seed=0,
        device="cpu",
    )
    recorder = RSSRecorder(args.every, args.csv)
    model.learn(args.steps, callback=recorder)
    plot(recorder.rows, args.buffer_size, args.png)

    full_rss = np.array([rss for step, _, rss, _ in recorder.rows if step >= args.buffer_size])
    spread = (full_rss.max() - full_rss.min()) / np.median(full_rss)
    seconds = recorder.rows[-1][1]
    print("| steps | seconds | steps/s | RSS when full (MiB) | RSS min-max (MiB) | spread / median |")
    print("| --- | --- | --- | --- | --- | --- |")
    print(
        f"| {model.num_timesteps:,} | {seconds:.0f} | {model.num_timesteps / seconds:.0f} | {full_rss[0]:.1f} "
        f"| {full_rss.min():.1f}-{full_rss.max():.1f} | {spread:.2%} |"
    )


if __name__ == "__main__":
    main()
