from sb3_gcsl.wgcsl.policies import WGCSLPolicy
from sb3_gcsl.wgcsl.wgcsl import WGCSL

__all__ = ["WGCSL", "WGCSLPolicy"]
