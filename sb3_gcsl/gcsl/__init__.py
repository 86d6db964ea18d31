from sb3_gcsl.gcsl.gcsl import GCSL

__all__ = ["GCSL"]
