"""Goal-Conditioned Supervised Learning (GCSL) for Stable-Baselines3."""

from sb3_gcsl.buffers import GCSLNextSamples, GCSLReplayBuffer, GCSLReplayBufferSamples
from sb3_gcsl.common.evaluation import GoalEvalCallback
from sb3_gcsl.export import export_onnx
from sb3_gcsl.gcsl import GCSL
from sb3_gcsl.gcsl.policies import GCSLPolicy, MultiInputPolicy
from sb3_gcsl.hgcsl import HGCSL, HGCSLPolicy
from sb3_gcsl.version import __version__
from sb3_gcsl.wgcsl import WGCSL, WGCSLPolicy

__all__ = [
    "GCSL",
    "HGCSL",
    "WGCSL",
    "GCSLNextSamples",
    "GCSLPolicy",
    "GCSLReplayBuffer",
    "GCSLReplayBufferSamples",
    "GoalEvalCallback",
    "HGCSLPolicy",
    "MultiInputPolicy",
    "WGCSLPolicy",
    "__version__",
    "export_onnx",
]
