"""
OGBench (Park et al., ICLR 2025, "OGBench: Benchmarking Offline Goal-Conditioned RL") for GCSL: its state-based tasks as
goal envs (:mod:`.env`), its ``.npz`` datasets as episodes for ``GCSL.add_demonstrations`` (:mod:`.datasets`), its
evaluation protocol (:mod:`.evaluation`), and a generator that rebuilds its datasets offline with the package's own
oracles, following its ``data_gen_scripts`` (:mod:`.generation`, and ``python -m sb3_gcsl.envs.ogbench generate``).

The ``ogbench`` package is optional (``pip install "sb3-gcsl[ogbench]"``): these modules import it only when a function
needs it.

Goals. OGBench conditions its agents (e.g. GCBC) on a goal *observation*: ``info["goal"]`` of ``reset``, a full
observation of the goal state. ``OGBenchGoalEnv`` keeps that choice for every family: ``observation`` and
``achieved_goal`` are both OGBench's observation and ``desired_goal`` is the goal observation, so GCSL's relabeled goals
(future observations) are what the evaluation commands. ``compute_reward`` reads, out of the two full observations,
what OGBench's success test looks at:

- maze families (``pointmaze``, ``antmaze``, ``humanoidmaze``): the agent's x-y (the first two entries) within the
  env's goal tolerance (``env.unwrapped._goal_tol``: 1.0 for the point mass, 0.5 for the ant and the humanoid);
  ``antsoccer``: the ball's x-y within the same tolerance
- ``cube-*``: every cube within 0.04 m of its goal position (positions decoded from the observation)
- ``scene``: the cube as above, every button in its goal state, the drawer and the window within 0.04 of their goal
  positions
- ``puzzle-*``: every button in its goal state (the one-hot button states of the observation)

For the mazes this is OGBench's test exactly (the goal observation holds the goal x-y), with OGBench's default
``success_timing="post"`` (success of the state after the step) and except on a teleport maze's step that teleports the
agent (OGBench tests success before it). For the manipulation families
OGBench compares the objects with its internal targets, while the goal observation shows them after the two (``puzzle``:
five) settling steps OGBench takes to render it: the cube, drawer and window positions of the goal observation may
differ from the targets by these steps' drift (far below the 0.04 tolerance), so ``compute_reward`` can disagree with
``info["success"]`` only at the tolerance's edge. ``info["is_success"]`` is always OGBench's ``info["success"]``.

Registered ids (on import, so that the RL Zoo can use ``--gym-packages sb3_gcsl.envs.ogbench``): ``OGBench-<env id>``
for the state-based goal-conditioned envs of ``OGBENCH_ENV_STEPS``, e.g. ``OGBench-pointmaze-medium-v0``,
``OGBench-antmaze-large-v0``, ``OGBench-cube-single-v0``, ``OGBench-scene-v0``, ``OGBench-puzzle-3x3-v0``, each with
OGBench's time limit. ``gym.make("OGBench-pointmaze-medium-v0", terminate_at_goal=False)`` passes keyword arguments to
OGBench's env.

Command line (no internet needed)::

    python -m sb3_gcsl.envs.ogbench generate pointmaze-medium-navigate-v0 --out data/pointmaze-medium-navigate-v0.npz
"""

from sb3_gcsl.envs.ogbench.datasets import load_ogbench_dataset
from sb3_gcsl.envs.ogbench.env import OGBenchGoalEnv, make_ogbench_env
from sb3_gcsl.envs.ogbench.evaluation import evaluate_ogbench
from sb3_gcsl.envs.ogbench.generation import DatasetRecipe, dataset_recipe, generate_dataset, main
from sb3_gcsl.envs.ogbench.ids import OGBENCH_ENV_STEPS, ogbench_env_id

__all__ = [
    "OGBENCH_ENV_STEPS",
    "DatasetRecipe",
    "OGBenchGoalEnv",
    "dataset_recipe",
    "evaluate_ogbench",
    "generate_dataset",
    "load_ogbench_dataset",
    "main",
    "make_ogbench_env",
    "ogbench_env_id",
]
