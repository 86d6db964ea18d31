"""Offline training: recorded datasets of the paper's tasks and OGBench's datasets."""
