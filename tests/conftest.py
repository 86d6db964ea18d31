import sys
from pathlib import Path

import torch as th

# Test-only goal envs (tests/goal_envs.py) register themselves on import
sys.path.insert(0, str(Path(__file__).parent))
import goal_envs  # noqa: F401

# Tests run side by side on small machines: one thread per process is faster than contention
th.set_num_threads(1)
