"""
Where a policy fails: the success rate of saved models by the kind of goal. Each model is evaluated with the paper's
protocol on ``common.make_eval_env``'s goals (greedy episodes, success = final distance under the env's
``distance_threshold``), and every episode is also classified by its goal (``GROUPS``) and by whether the agent came
within the success radius at any step (so a failure that reached the goal and left it is told apart from one that
never got there). ``--sampled`` also evaluates each model with actions sampled from its policy instead of its most
likely actions. The goal groups:

- GoalFourRooms-v0: the goal's room (the start is in the bottom-left room; the top-right room is two doorways away);
- GoalLunarLander-v0 and GoalLunarLanderContinuous-v0: landed goals (both legs down on the ground) and goals
  hovering above the pad, half of each.

    python benchmarks/success_by_goal.py --algo gcsl --seed 0 --episodes 200 --sampled \\
        logs/figure3/gcsl_GoalFourRooms-v0_seed0_n200000/run_state/checkpoints/rl_model_200000_steps.zip
    python benchmarks/success_by_goal.py --env GoalLunarLander-v0 --algo gcsl --seed 0 --episodes 200 \\
        logs/figure3/gcsl_GoalLunarLander-v0_seed0_n200000/run_state/checkpoints/rl_model_200000_steps.zip
"""

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from common import make_eval_env, print_table

ROOMS = ("bottom-left (start)", "bottom-right", "top-left", "top-right")
LANDER_GOALS = ("landed", "hovering")


def room(goal: np.ndarray) -> str:
    """:return: the name of the room of a GoalFourRooms-v0 goal position (x, y)"""
    return ROOMS[int(goal[0] > 0) + 2 * int(goal[1] > 0)]


def lander_goal(goal: np.ndarray) -> str:
    """:return: whether a Lunar Lander goal (x, y, angle, left contact, right contact) is landed or hovering"""
    return LANDER_GOALS[0] if goal[3] > 0.5 else LANDER_GOALS[1]


# env id -> (the groups in table order, the group of a goal)
GROUPS: dict[str, tuple[tuple[str, ...], Callable[[np.ndarray], str]]] = {
    "GoalFourRooms-v0": (ROOMS, room),
    "GoalLunarLander-v0": (LANDER_GOALS, lander_goal),
    "GoalLunarLanderContinuous-v0": (LANDER_GOALS, lander_goal),
}


def episodes(model: Any, env_id: str, seed: int, n_episodes: int, deterministic: bool = True) -> list[dict[str, Any]]:
    """
    :param model: anything with SB3's ``predict``
    :param env_id: a key of :data:`GROUPS`
    :param seed: training seed (selects the evaluation goals)
    :param n_episodes: episodes
    :param deterministic: greedy actions (the paper's protocol) instead of samples of the policy
    :return: per episode: the goal's group, the final and the smallest distance to the goal, and whether it came
        within the success radius at the last step and at any step
    """
    env = make_eval_env(env_id, seed)
    group_of, threshold = GROUPS[env_id][1], env.unwrapped.distance_threshold
    results = []
    for _ in range(n_episodes):
        obs, _ = env.reset()  # the goals of evaluate_model, which also resets before each episode
        goal, distances, state, done, start = obs["desired_goal"].copy(), [], None, False, True
        while not done:
            action, state = model.predict(obs, state=state, episode_start=np.array([start]), deterministic=deterministic)
            obs, _, terminated, truncated, info = env.step(action)
            distances.append(float(info["distance"]))
            done, start = terminated or truncated, False
        final, closest = distances[-1], min(distances)
        results.append(
            {"group": group_of(goal), "final": final, "closest": closest, "success": final < threshold,
             "reached": closest < threshold}
        )  # fmt: skip
    env.close()
    return results


def table_rows(label: str, groups: tuple[str, ...], results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """:return: one table row per goal group (and one for all goals) of a model's episodes"""
    rows = []
    for name in (*groups, "all"):
        group = [result for result in results if name in ("all", result["group"])]
        if not group:
            continue
        success = np.array([result["success"] for result in group])
        reached = np.array([result["reached"] for result in group])
        rows.append(
            {
                "model": label,
                "goals": name,
                "episodes": len(group),
                "success": f"{success.mean():.2f}",
                "reached, then left": f"{np.mean(reached & ~success):.2f}",
                "final distance": f"{np.mean([result['final'] for result in group]):.3f}",
                "closest distance": f"{np.mean([result['closest'] for result in group]):.3f}",
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="+", type=Path, help="saved models (.zip)")
    parser.add_argument("--env", default="GoalFourRooms-v0", choices=list(GROUPS), help="the models' env")
    parser.add_argument("--algo", default="gcsl", help="zoo algorithm name of the models")
    parser.add_argument("--seed", type=int, default=0, help="training seed (evaluation goals)")
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--sampled", action="store_true", help="also evaluate with actions sampled from the policy")
    parser.add_argument("--labels", nargs="+", help="a name for each model in the table (default: the file names)")
    args = parser.parse_args()

    import torch as th
    from rl_zoo3.utils import ALGOS  # with gcsl and wgcsl, added by sb3_gcsl's import hook

    th.set_num_threads(1)
    labels = args.labels or [path.stem for path in args.models]
    if len(labels) != len(args.models):
        parser.error(f"--labels needs one name per model ({len(args.models)}), got {len(labels)}")
    rows = []
    for path, name in zip(args.models, labels, strict=True):
        env = make_eval_env(args.env, args.seed)  # HerReplayBuffer models (TD3-HER) load only with an env
        model = ALGOS[args.algo].load(path, env=env, device="cpu", custom_objects={"buffer_size": 1})
        env.close()
        for deterministic in (True, False) if args.sampled else (True,):
            label = f"{name} ({model.num_timesteps} steps, {'greedy' if deterministic else 'sampled'})"
            rows += table_rows(label, GROUPS[args.env][0], episodes(model, args.env, args.seed, args.episodes, deterministic))
    print_table(rows, list(rows[0]))


if __name__ == "__main__":
    main()
