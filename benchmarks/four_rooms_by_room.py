"""
Where a GoalFourRooms-v0 policy fails: the success rate of saved models by the room of the goal. Each model is
evaluated with the paper's protocol on ``common.make_eval_env``'s goals (greedy episodes, success = final distance
under 0.08 m), and every episode is also classified by the goal's room (the start is in the bottom-left room; the
top-right room is two doorways away) and by whether the agent came within the success radius at any step (so a
failure that reached the goal and left it is told apart from one that never got there). ``--sampled`` also evaluates
each model with actions sampled from its policy instead of its most likely actions.

    python benchmarks/four_rooms_by_room.py --algo gcsl --seed 0 --episodes 200 --sampled \\
        logs/figure3/gcsl_GoalFourRooms-v0_seed0_n200000/gcsl/GoalFourRooms-v0_1/rl_model_*_steps.zip
"""

import argparse
from pathlib import Path
from typing import Any

import numpy as np
from common import make_eval_env, print_table

ROOMS = ("bottom-left (start)", "bottom-right", "top-left", "top-right")
SUCCESS_RADIUS = 0.08


def room(goal: np.ndarray) -> str:
    """:return: the name of the room of a goal position (x, y)"""
    return ROOMS[int(goal[0] > 0) + 2 * int(goal[1] > 0)]


def episodes(model: Any, seed: int, n_episodes: int, deterministic: bool = True) -> list[dict[str, Any]]:
    """
    :param model: anything with SB3's ``predict``
    :param seed: training seed (selects the evaluation goals)
    :param n_episodes: episodes
    :param deterministic: greedy actions (the paper's protocol) instead of samples of the policy
    :return: per episode: the goal's room, the final and the smallest distance to the goal
    """
    env = make_eval_env("GoalFourRooms-v0", seed)
    results = []
    for _ in range(n_episodes):
        obs, _ = env.reset()  # the goals of evaluate_model, which also resets before each episode
        goal, distances, state, done, start = obs["desired_goal"].copy(), [], None, False, True
        while not done:
            action, state = model.predict(obs, state=state, episode_start=np.array([start]), deterministic=deterministic)
            obs, _, terminated, truncated, _ = env.step(action)
            distances.append(float(np.linalg.norm(obs["achieved_goal"] - goal)))
            done, start = terminated or truncated, False
        results.append({"room": room(goal), "final": distances[-1], "closest": min(distances)})
    env.close()
    return results


def table_rows(label: str, results: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """:return: one table row per room (and one for all goals) of a model's episodes"""
    rows = []
    for name in (*ROOMS, "all"):
        group = [result for result in results if name in ("all", result["room"])]
        if not group:
            continue
        final = np.array([result["final"] for result in group])
        closest = np.array([result["closest"] for result in group])
        rows.append(
            {
                "model": label,
                "goal room": name,
                "goals": len(group),
                "success": f"{np.mean(final < SUCCESS_RADIUS):.2f}",
                "reached, then left": f"{np.mean((closest < SUCCESS_RADIUS) & (final >= SUCCESS_RADIUS)):.2f}",
                "final distance": f"{final.mean():.3f}",
                "closest distance": f"{closest.mean():.3f}",
            }
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("models", nargs="+", type=Path, help="saved models (.zip)")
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
        env = make_eval_env("GoalFourRooms-v0", args.seed)  # HerReplayBuffer models (TD3-HER) load only with an env
        model = ALGOS[args.algo].load(path, env=env, device="cpu", custom_objects={"buffer_size": 1})
        env.close()
        for deterministic in (True, False) if args.sampled else (True,):
            label = f"{name} ({model.num_timesteps} steps, {'greedy' if deterministic else 'sampled'})"
            rows += table_rows(label, episodes(model, args.seed, args.episodes, deterministic))
    print_table(rows, list(rows[0]))


if __name__ == "__main__":
    main()
