"""Trajectory plots in the style of the paper's Figure 8: the env's layout, (x, y) paths and goal stars."""

from typing import Any

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle


def env_layout(env: gym.Env) -> dict[str, Any]:
    """
    The geometry to draw under trajectories, in the coordinates of the goal.

    Envs with a ``layout()`` method (``GoalLunarLanderEnv``) give it directly. For MuJoCo goal envs
    (``MujocoGoalEnv``: four rooms, pusher) it is read from the model: the box geoms named ``wall*`` are
    drawn as obstacles and the bounds of the plotted goal coordinates (``goal_dims``) as the goal region.

    :param env: a goal env (wrappers allowed; reset it first for envs whose layout is drawn at reset)
    :return: ``walls`` (line segments), ``boxes`` (filled obstacles) and ``regions`` (outlined goal regions)
        as lists (boxes as ``(x_min, y_min, x_max, y_max)``), ``xlim``, ``ylim`` and ``xy_indices`` (the goal
        components plotted as x and y)
    """
    unwrapped = env.unwrapped
    if hasattr(unwrapped, "layout"):
        return {"walls": [], "boxes": [], "regions": [], **unwrapped.layout()}
    if not hasattr(unwrapped, "model") or not hasattr(unwrapped, "goal_dims"):
        raise ValueError(f"Cannot find the layout of {unwrapped}: it has neither layout() nor a MuJoCo model with goal_dims")
    import mujoco

    model = unwrapped.model
    boxes = []
    for geom_id in range(model.ngeom):
        geom = model.geom(geom_id)
        if geom.name.startswith("wall") and model.geom_type[geom_id] == mujoco.mjtGeom.mjGEOM_BOX:
            (x, y), (half_x, half_y) = geom.pos[:2], geom.size[:2]
            boxes.append((x - half_x, y - half_y, x + half_x, y + half_y))
    xy_indices = tuple(range(unwrapped.observation_space["desired_goal"].shape[0]))[unwrapped.goal_dims][:2]
    goal_space = unwrapped.observation_space["desired_goal"]
    low, high = goal_space.low[list(xy_indices)], goal_space.high[list(xy_indices)]
    corners = np.array([b[:2] for b in boxes] + [b[2:] for b in boxes] + [low, high])
    margin = 0.05 * float(np.max(high - low))
    return {
        "walls": [],
        "boxes": boxes,
        "regions": [(low[0], low[1], high[0], high[1])],
        "xlim": (corners[:, 0].min() - margin, corners[:, 0].max() + margin),
        "ylim": (corners[:, 1].min() - margin, corners[:, 1].max() + margin),
        "xy_indices": xy_indices,
    }


def collect_trajectories(
    model: Any, env: gym.Env, n_episodes: int, deterministic: bool = True, seed: int | None = None
) -> tuple[list[np.ndarray], np.ndarray]:
    """
    Roll out ``model`` and keep the (x, y) path of each episode (the achieved goal's ``xy_indices``).

    :param model: anything with SB3's ``predict(obs, state, episode_start, deterministic)``
    :param env: a (non-vectorised) goal env
    :param n_episodes: number of episodes
    :param deterministic: greedy actions
    :param seed: seed of the first reset (later resets continue its random stream)
    :return: the paths (one ``(T + 1, 2)`` array per episode, the start included) and the goals' (x, y),
        shape ``(n_episodes, 2)``
    """
    if n_episodes < 1:
        raise ValueError(f"n_episodes must be at least 1, got {n_episodes}")
    obs, _ = env.reset(seed=seed)
    xy = list(env_layout(env)["xy_indices"])
    paths, goals = [], []
    for episode in range(n_episodes):
        if episode > 0:
            obs, _ = env.reset()
        path, state, episode_start, done = [obs["achieved_goal"][xy]], None, np.ones(1, dtype=bool), False
        goals.append(obs["desired_goal"][xy])
        while not done:
            action, state = model.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
            obs, _, terminated, truncated, _ = env.step(action)
            episode_start, done = np.zeros(1, dtype=bool), terminated or truncated
            path.append(obs["achieved_goal"][xy])
        paths.append(np.array(path))
    return paths, np.array(goals)


def plot_trajectories(
    env_id_or_env: str | gym.Env, trajectories: list[np.ndarray], goals: np.ndarray, path: str, title: str | None = None
) -> None:
    """
    Draw the env's layout, the trajectories (start dot, path) and their goals (stars, same colour), and save a PNG.

    :param env_id_or_env: the env, or its id (made and reset with seed 0 to get the layout)
    :param trajectories: (x, y) paths, one ``(T, 2)`` array each
    :param goals: one (x, y) goal per trajectory, shape ``(len(trajectories), 2)``
    :param path: where to write the PNG
    :param title: figure title (default: the env id)
    """
    goals = np.asarray(goals)
    if goals.shape != (len(trajectories), 2) or any(np.ndim(t) != 2 or np.shape(t)[1] != 2 for t in trajectories):
        raise ValueError(
            f"Expected one (T, 2) trajectory per goal and goals of shape (n, 2), got {len(trajectories)} "
            f"trajectories and goals of shape {goals.shape}"
        )
    env = gym.make(env_id_or_env) if isinstance(env_id_or_env, str) else env_id_or_env
    if isinstance(env_id_or_env, str):
        env.reset(seed=0)
    layout = env_layout(env)
    if title is None:
        title = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
    if isinstance(env_id_or_env, str):
        env.close()

    figure, axes = plt.subplots(figsize=(5, 5))
    for (x0, y0), (x1, y1) in layout["walls"]:
        axes.plot([x0, x1], [y0, y1], color="black", linewidth=2)
    for x_min, y_min, x_max, y_max in layout["boxes"]:
        axes.add_patch(Rectangle((x_min, y_min), x_max - x_min, y_max - y_min, color="dimgray"))
    for x_min, y_min, x_max, y_max in layout["regions"]:
        axes.add_patch(
            Rectangle((x_min, y_min), x_max - x_min, y_max - y_min, fill=False, linestyle="--", edgecolor="tab:gray")
        )
    colours = plt.get_cmap("tab10")
    for i, (trajectory, goal) in enumerate(zip(trajectories, goals, strict=True)):
        colour = colours(i % 10)
        axes.plot(trajectory[:, 0], trajectory[:, 1], color=colour, linewidth=1.5)
        axes.plot(*trajectory[0], "o", color=colour, markersize=4)
        axes.plot(*goal, "*", color=colour, markersize=14, markeredgecolor="black")
    axes.set_xlim(*layout["xlim"])
    axes.set_ylim(*layout["ylim"])
    axes.set_aspect("equal")
    axes.set_title(title)
    figure.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(figure)
