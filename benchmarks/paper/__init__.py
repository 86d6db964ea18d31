"""
The paper's experiments: Figure 3 (also the runner of the gymnasium-robotics rows), Figures 4-7, and the checks behind
their pages.
"""
