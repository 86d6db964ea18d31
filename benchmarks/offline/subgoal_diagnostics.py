"""
Where HGCSL's subgoals go, for trained HGCSL runs of ``ogbench_offline`` (their checkpoints in ``--log-dir``): OGBench's
evaluation episodes (greedy, as ``evaluate_ogbench``), recording at every step the subgoal the high level commands.
Per run, one row in ``--output``:

- ``subgoal_to_data``: the median distance from a commanded subgoal to the nearest reached goal of the dataset (a
  sample of ``--data-goals``): how far subgoals are from states the data reached;
- ``subgoal_distance``: the median distance from the agent to its subgoal;
- ``reached``: the fraction of steps whose subgoal the agent comes within ``--reach-distance`` of during the next
  ``subgoal_steps`` steps: how often the low level reaches what it is told;
- ``overall``: OGBench's overall success of these episodes.

::

    python -m benchmarks subgoal_diagnostics --datasets pointmaze-large-navigate-v0 --variants hgcsl --seeds 0 \\
        --steps 50000
"""

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import EVAL_SEED_OFFSET, RESULTS_DIR, describe_machine, merge_csv_rows, print_table
from benchmarks.offline.ogbench_offline import add_run_arguments, checkpoint_path, read_rows
from sb3_gcsl.common.validation import positive_int

COLUMNS = (
    "dataset", "variant", "seed", "gradient_steps", "episodes_per_task", "subgoal_steps", "subgoal_to_data",
    "subgoal_distance", "reached", "overall", "machine",
)  # fmt: skip


class SubgoalRecorder:
    """
    Acts as the model does (greedy ``predict``) and records each step's achieved goal and commanded subgoal.

    :param model: a trained ``HGCSL`` model
    """

    def __init__(self, model: Any):
        self.model = model
        self.episodes: list[tuple[list[np.ndarray], list[np.ndarray]]] = []

    def predict(
        self, obs: dict[str, np.ndarray], state: Any = None, episode_start: Any = None, deterministic: bool = True
    ) -> tuple[np.ndarray, Any]:
        """The model's greedy action (as ``evaluate_ogbench`` asks), after recording the subgoal it commands."""
        import torch as th

        if episode_start is not None and np.asarray(episode_start).any():
            self.episodes.append(([], []))
        policy = self.model.acting_policy
        obs_tensor, _ = policy.obs_to_tensor(obs)
        steps_taken = np.array([len(self.episodes[-1][0])])  # one env: the steps of the episode recorded so far
        horizons = policy.remaining_horizons(steps_taken) if policy.horizon_conditioned else None
        with th.no_grad():
            low_obs = policy.towards_subgoals(obs_tensor, horizons, deterministic=True)
        self.episodes[-1][0].append(np.asarray(obs["achieved_goal"], dtype=np.float64).reshape(-1))
        self.episodes[-1][1].append(low_obs["desired_goal"].cpu().numpy().astype(np.float64).reshape(-1))
        return self.model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)


def subgoal_statistics(
    episodes: Sequence[tuple[Sequence[np.ndarray], Sequence[np.ndarray]]],
    data_goals: np.ndarray,
    subgoal_steps: int,
    reach_distance: float,
) -> dict[str, float]:
    """
    :param episodes: per episode, the achieved goal and the commanded subgoal of every step
    :param data_goals: reached goals of the dataset, shape (n, goal_dim)
    :param subgoal_steps: the steps a subgoal has to be reached in
    :param reach_distance: how near counts as reaching a subgoal
    :return: ``subgoal_to_data``, ``subgoal_distance`` (medians) and ``reached`` (a fraction) over all steps
    """
    to_data, distance, reached = [], [], []
    for positions, subgoals in episodes:
        positions, subgoals = np.asarray(positions), np.asarray(subgoals)
        to_data.append(np.sqrt(((subgoals[:, None] - data_goals[None]) ** 2).sum(axis=2)).min(axis=1))
        distance.append(np.linalg.norm(positions - subgoals, axis=1))
        for step, subgoal in enumerate(subgoals):
            later = positions[step + 1 : step + 1 + subgoal_steps]
            reached.append(len(later) > 0 and np.linalg.norm(later - subgoal, axis=1).min() <= reach_distance)
    return {
        "subgoal_to_data": float(np.median(np.concatenate(to_data))),
        "subgoal_distance": float(np.median(np.concatenate(distance))),
        "reached": float(np.mean(reached)),
    }


def diagnose(dataset: str, variant: str, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    """:return: the row of one run (see the module docstring)"""
    import torch as th

    from sb3_gcsl import HGCSL
    from sb3_gcsl.envs.ogbench import evaluate_ogbench, load_ogbench_dataset

    th.set_num_threads(1)
    run = f"{dataset}_{variant}_seed{seed}_batch{args.batch_size}_episodes{args.dataset_episodes}"
    path = checkpoint_path(args.log_dir / run, args.steps)
    if not path.is_file():
        raise SystemExit(f"{path} is missing: train the run first (python -m benchmarks suite hierarchical)")
    model = HGCSL.load(path, device="cpu")
    episodes = load_ogbench_dataset(args.data_dir / f"{dataset}.npz", max_episodes=args.dataset_episodes)
    goal_dim = int(np.prod(model.policy.goal_shape))
    goals = np.concatenate([episode["observations"]["achieved_goal"] for episode in episodes]).reshape(-1, goal_dim)
    rng = np.random.default_rng(seed)
    data_goals = goals[rng.choice(len(goals), size=min(args.data_goals, len(goals)), replace=False)].astype(np.float64)
    recorder = SubgoalRecorder(model)
    result = evaluate_ogbench(recorder, dataset, episodes_per_task=args.episodes_per_task, seed=EVAL_SEED_OFFSET + seed)
    row = dict(dataset=dataset, variant=variant, seed=seed, gradient_steps=args.steps)
    row.update(episodes_per_task=args.episodes_per_task)
    row.update(subgoal_steps=model.subgoal_steps, overall=round(result["overall"], 4), machine=describe_machine())
    stats = subgoal_statistics(recorder.episodes, data_goals, model.subgoal_steps, args.reach_distance)
    row.update({name: round(value, 4) for name, value in stats.items()})
    return row


def main(argv: Sequence[str] | None = None) -> None:
    """
    Diagnose the runs (see the module docstring).

    :param argv: the arguments (None: the command line's)
    """
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser)
    parser.add_argument("--variants", nargs="+", default=["hgcsl"], help="HGCSL variants of ogbench_offline")
    parser.add_argument("--steps", type=positive_int, default=50_000, help="the checkpoint's gradient steps")
    parser.add_argument("--episodes-per-task", type=positive_int, default=5)
    parser.add_argument("--reach-distance", type=float, default=0.5, help="OGBench's point-maze goal tolerance")
    parser.add_argument("--data-goals", type=positive_int, default=20_000, help="dataset goals to measure against")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "subgoal_diagnostics.csv")
    args = parser.parse_args(argv)
    rows = [
        diagnose(dataset, variant, seed, args) for dataset in args.datasets for variant in args.variants for seed in args.seeds
    ]
    key = ("dataset", "variant", "seed", "gradient_steps", "episodes_per_task")

    def row_key(row: dict[str, Any]) -> tuple[str, ...]:
        return tuple(str(row[name]) for name in key)

    merge_csv_rows(rows, args.output, read_rows, row_key, row_key, COLUMNS)
    print_table([dict(row) for row in read_rows(args.output)], list(COLUMNS[:-1]))


if __name__ == "__main__":
    main()
