"""Training process of tests/test_resume.py: GCSL on PointGoal-v0 with checkpoints, slowed down so it can be killed.

Usage, from the repository root: ``python -m tests.resume_worker CHECKPOINT_DIR TOTAL_STEPS SAVE_FREQ SLEEP_SECONDS``
"""

import sys
import time

import torch as th
from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback

from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs  # importing tests.goal_envs registers PointGoal-v0

# Shared with tests/test_resume.py, which rebuilds the same run
GCSL_KWARGS = small_gcsl_kwargs(seed=0, random_exploration_steps=100, batch_size=16, device="cpu")
PREFIX = "gcsl"


class SleepCallback(BaseCallback):
    """
    Sleep after every env step.

    :param seconds: sleep duration
    """

    def __init__(self, seconds: float):
        super().__init__()
        self.seconds = seconds

    def _on_step(self) -> bool:
        time.sleep(self.seconds)
        return True


def main(checkpoint_dir: str, total_steps: int, save_freq: int, sleep: float) -> None:
    th.set_num_threads(1)
    checkpoints = CheckpointCallback(save_freq, checkpoint_dir, name_prefix=PREFIX, save_replay_buffer=True)
    GCSL("MultiInputPolicy", "PointGoal-v0", **GCSL_KWARGS).learn(total_steps, callback=[checkpoints, SleepCallback(sleep)])


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]))
