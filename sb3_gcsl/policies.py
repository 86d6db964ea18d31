"""Where ``GCSLPolicy`` was before it moved to :mod:`sb3_gcsl.gcsl.policies`: models saved then refer to this path."""

from sb3_gcsl.gcsl.policies import HORIZON_ENCODINGS, GCSLPolicy, MultiInputPolicy

__all__ = ["HORIZON_ENCODINGS", "GCSLPolicy", "MultiInputPolicy"]
