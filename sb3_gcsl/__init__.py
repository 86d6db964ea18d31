"""Goal-Conditioned Supervised Learning (GCSL) for Stable-Baselines3."""

from sb3_gcsl.buffers import GCSLReplayBuffer, GCSLReplayBufferSamples
from sb3_gcsl.common.evaluation import GoalEvalCallback
from sb3_gcsl.export import export_onnx
from sb3_gcsl.gcsl import GCSL
from sb3_gcsl.policies import GCSLPolicy, MultiInputPolicy
from sb3_gcsl.version import __version__

__all__ = [
    "GCSL",
    "GCSLPolicy",
    "GCSLReplayBuffer",
    "GCSLReplayBufferSamples",
    "GoalEvalCallback",
    "MultiInputPolicy",
    "__version__",
    "export_onnx",
]
