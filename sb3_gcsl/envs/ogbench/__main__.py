"""``python -m sb3_gcsl.envs.ogbench generate ...``: regenerate an OGBench dataset offline (``generation.main``)."""

from sb3_gcsl.envs.ogbench.generation import main

main()
