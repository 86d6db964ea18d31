from sb3_gcsl.hgcsl.hgcsl import HGCSL
from sb3_gcsl.hgcsl.policies import HGCSLPolicy

__all__ = ["HGCSL", "HGCSLPolicy"]
