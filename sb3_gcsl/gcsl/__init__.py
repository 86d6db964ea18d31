from sb3_gcsl.gcsl.gcsl import GCSL
from sb3_gcsl.gcsl.policies import GCSLPolicy, MultiInputPolicy

__all__ = ["GCSL", "GCSLPolicy", "MultiInputPolicy"]
