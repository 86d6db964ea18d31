"""OGBench's evaluation protocol: its five tasks per env, greedy actions, success at the episode's end."""

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from sb3_gcsl.envs.ogbench.env import OGBenchGoalEnv, make_ogbench_env
from sb3_gcsl.envs.ogbench.ids import seeded_global_numpy


def _run_episode(model: Any, env: OGBenchGoalEnv, obs: dict[str, np.ndarray], deterministic: bool) -> bool:
    """
    One episode from ``obs``, as OGBench's ``evaluate``: ``predict`` gets the recurrent ``state`` back and
    ``episode_start`` True on the first step (a horizon-conditioned GCSL policy counts its steps there).

    :param model: anything with SB3's ``predict``
    :param env: the env, just reset
    :param obs: the first observation
    :param deterministic: greedy actions (OGBench's), else actions sampled from the policy
    :return: ``info["success"]`` of the last step
    """
    clip = isinstance(env.action_space, spaces.Box)
    state, episode_start, done, info = None, np.ones(1, dtype=bool), False, {}
    while not done:
        action, state = model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
        if clip:
            action = np.clip(action, -1, 1)  # as OGBench's evaluate
        obs, _, terminated, truncated, info = env.step(action)
        episode_start = np.zeros(1, dtype=bool)
        done = terminated or truncated
    return bool(info["success"])


def evaluate_ogbench(
    model: Any,
    name: str,
    episodes_per_task: int = 50,
    task_ids: Sequence[int] | None = None,
    seed: int | None = 0,
    deterministic: bool = True,
) -> dict[str, float]:
    """
    OGBench's evaluation protocol (its ``impls/main.py`` and ``utils/evaluation.py``): for each evaluation task k,
    ``episodes_per_task`` episodes that start with ``reset(options=dict(task_id=k))`` and take greedy actions
    (``model.predict(obs, state, episode_start, deterministic=True)``, clipped to [-1, 1]); an episode ends at the goal
    (``terminate_at_goal=True``) or at the time limit, and succeeds where ``info["success"]`` of its last step is true.
    The overall success rate is the mean of the tasks' rates.

    The env is ``make_ogbench_env(name)``; its first reset gets ``seed``, and NumPy's global RNG, which OGBench draws
    start and goal noise from, is seeded with it for the evaluation (then restored).

    :param model: anything with SB3's ``predict(obs, state=None, episode_start=None, deterministic=True)``, e.g. a
        ``GCSL`` model trained on ``make_ogbench_env(name)``
    :param name: an OGBench env id or dataset name
    :param episodes_per_task: episodes per task (OGBench: 50)
    :param task_ids: the tasks to evaluate (None: all of them, 1 to 5)
    :param seed: seed of the env and of NumPy's global RNG (None: neither is seeded)
    :param deterministic: greedy actions, as OGBench; ``False`` samples them from the policy (torch's RNG)
    :return: the success rate of each task (``"task1"``, ...) and their mean (``"overall"``)
    """
    if not isinstance(episodes_per_task, (int, np.integer)) or episodes_per_task < 1:
        raise ValueError(f"episodes_per_task must be an int >= 1, got {episodes_per_task!r}.")
    env = make_ogbench_env(name)
    try:
        num_tasks = env.unwrapped.num_tasks
        task_ids = list(range(1, num_tasks + 1)) if task_ids is None else list(task_ids)
        bad = [task_id for task_id in task_ids if not isinstance(task_id, (int, np.integer)) or not 1 <= task_id <= num_tasks]
        if not task_ids or bad:
            raise ValueError(f"task_ids must be task numbers from 1 to {num_tasks} for {name!r}, got {task_ids!r}.")
        results: dict[str, float] = {}
        with seeded_global_numpy(seed):
            reset_seed = seed
            for task_id in task_ids:
                successes = []
                for _ in range(episodes_per_task):
                    obs, _ = env.reset(seed=reset_seed, options=dict(task_id=int(task_id)))
                    reset_seed = None
                    successes.append(_run_episode(model, env, obs, deterministic))
                results[f"task{task_id}"] = float(np.mean(successes))
    finally:
        env.close()
    results["overall"] = float(np.mean([results[f"task{task_id}"] for task_id in task_ids]))
    return results
