"""Soak test (not CI): train GCSL for a long run with a replay buffer that fills and wraps, and record the RSS.

The buffer is allocated with ``np.zeros``, whose pages the OS maps lazily, so the RSS grows while the buffer fills;
once it is full (and overwrites its oldest transitions) the RSS must stay flat. The script writes the RSS curve to a
CSV as it goes (with the machine and the buffer size); ``plot_soak`` makes the figure and the table from it.

To reach 1M steps on a small CPU, it trains a small net ([64, 64]) with one gradient step per episode (50 env steps)
instead of the default one per env step, on ``GoalFourRooms-v0`` (the paper's four-rooms navigation, no physics
engine).

Usage: ``nice -n 10 python -m benchmarks soak [--steps 1000000] [--buffer-size 100000]``
"""

import argparse
import time
from pathlib import Path

import torch as th
from stable_baselines3.common.callbacks import BaseCallback

import sb3_gcsl.envs  # noqa: F401  (registers GoalFourRooms-v0)
from benchmarks.common import RESULTS_DIR, describe_machine, write_csv
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import positive_int

COLUMNS = ("step", "seconds", "rss_mib", "buffer_full", "buffer_size", "machine")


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
        self.start = time.perf_counter()
        self.machine = describe_machine()

    def _on_training_start(self) -> None:
        write_csv([], self.path, COLUMNS)
        self._record()

    def _record(self) -> None:
        buffer = self.model.replay_buffer
        row = (
            self.num_timesteps,
            f"{time.perf_counter() - self.start:.1f}",
            f"{rss_mib():.2f}",
            int(buffer.full),
            buffer.buffer_size,
            self.machine,
        )
        write_csv([dict(zip(COLUMNS, row, strict=True))], self.path, COLUMNS, append=True)

    def _on_step(self) -> bool:
        if self.num_timesteps % self.every == 0:
            self._record()
        return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=positive_int, default=1_000_000)
    parser.add_argument("--buffer-size", type=positive_int, default=100_000)
    parser.add_argument("--every", type=positive_int, default=10_000, help="RSS recording period in steps")
    parser.add_argument("--csv", type=Path, default=RESULTS_DIR / "soak_rss.csv")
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
    model.learn(args.steps, callback=RSSRecorder(args.every, args.csv))
    print(f"wrote {args.csv}; the figure and the table: python -m benchmarks plot_soak")


if __name__ == "__main__":
    main()
