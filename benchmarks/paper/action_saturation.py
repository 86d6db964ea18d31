"""
Whether a continuous-action policy's greedy actions sit at the bounds of the action space, and whether they still
depend on the goal: the failure of a deterministic actor whose tanh output has saturated (its gradient vanishes
there, so the actor may not come back). Each checkpoint is evaluated with the paper's protocol on
``common.make_eval_env``'s goals (the goals of every evaluation of that seed in ``figure3.py`` and ``figure6.py``),
recording every greedy action:

- ``at bound``: the fraction of action components within 1% of the action space's bound;
- ``mean action``: the mean action over all steps;
- ``goal dependence``: the standard deviation across episodes (goals) of each episode's mean action, averaged over
  the action dimensions (0 when the policy does the same thing for every goal).

    python -m benchmarks action_saturation --algo td3 --env GoalPusher-v0 --seed 0 \\
        logs/figure6/td3_demos_s0_n100000_e10000_demos200_pretrain5000/checkpoints/rl_model_*_steps.zip
"""

import argparse
import re
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import evaluate_model, load_checkpoint, print_table
from sb3_gcsl.common.validation import non_negative_int, positive_int


class ActionRecorder:
    """
    A model's ``predict``, recording the actions it returns.

    :param model: anything with SB3's ``predict``
    """

    def __init__(self, model: Any) -> None:
        self.model = model
        self.episodes: list[list[np.ndarray]] = []

    def predict(self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True) -> Any:
        """SB3's ``predict``; a new list of actions starts where an episode does."""
        if np.any(episode_start) or not self.episodes:
            self.episodes.append([])
        action, state = self.model.predict(observation, state=state, episode_start=episode_start, deterministic=deterministic)
        self.episodes[-1].append(np.asarray(action, dtype=np.float64).reshape(-1))
        return action, state


def checkpoint_step(path: Path) -> int:
    """:return: the step count in a checkpoint's name (``rl_model_N_steps.zip``), -1 if it has none"""
    match = re.search(r"_(\d+)_steps", path.name)
    return int(match.group(1)) if match else -1


def saturation_row(algo: str, path: Path, env_id: str, seed: int, n_episodes: int) -> dict[str, Any]:
    """
    :param algo: zoo algorithm name
    :param path: checkpoint (``.zip``)
    :param env_id: env id
    :param seed: training seed (selects the evaluation goals)
    :param n_episodes: episodes
    :return: the checkpoint's table row
    """
    model, normalization = load_checkpoint(algo, path, env_id, seed)
    high = np.abs(model.action_space.high)
    recorder = ActionRecorder(model)
    result = evaluate_model(recorder, env_id, seed, n_episodes, normalization)
    episodes = [np.stack(actions) for actions in recorder.episodes if actions]
    actions = np.concatenate(episodes)
    return {
        "checkpoint": path.name if checkpoint_step(path) < 0 else checkpoint_step(path),
        "success": f"{result['success_rate']:.2f}",
        "final distance": f"{result['final_distance']:.3f}",
        "at bound": f"{np.mean(np.abs(actions) >= 0.99 * high):.2f}",
        "mean action": np.array2string(actions.mean(axis=0), precision=2, separator=", "),
        "goal dependence": f"{np.mean(np.std([episode.mean(axis=0) for episode in episodes], axis=0)):.3f}",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("checkpoints", type=Path, nargs="+", help="model .zip files (in step order if numbered)")
    parser.add_argument("--algo", required=True, help="zoo algorithm name of the checkpoints (td3, gcsl, ...)")
    parser.add_argument("--env", required=True, help="env id they were trained on")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="their training seed (selects the evaluation goals)")
    parser.add_argument("--episodes", type=positive_int, default=50, help="greedy episodes per checkpoint")
    args = parser.parse_args()

    paths = sorted(args.checkpoints, key=checkpoint_step)
    rows = [saturation_row(args.algo, path, args.env, args.seed, args.episodes) for path in paths]
    print_table(rows, list(rows[0]))


if __name__ == "__main__":
    main()
