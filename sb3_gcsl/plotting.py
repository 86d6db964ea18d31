"""Trajectory plots in the style of the paper's Figure 8: the env's layout, (x, y) paths and goal stars.

Figures are drawn with matplotlib's object-oriented API straight into PNG files: importing this module neither
chooses a backend nor opens a window.
"""

from typing import Any

import gymnasium as gym
import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle


def env_layout(env: gym.Env) -> dict[str, Any]:
    """
    The geometry to draw under trajectories, in the coordinates of the goal: the env's ``layout()``
    (every env of :mod:`sb3_gcsl.envs` has one), with empty lists for what it leaves out.

    :param env: a goal env (wrappers allowed; reset it first for envs whose layout is drawn at reset)
    :return: ``walls`` (line segments), ``boxes`` (filled obstacles) and ``regions`` (outlined goal regions)
        as lists (boxes as ``(x_min, y_min, x_max, y_max)``), ``xlim``, ``ylim`` and ``xy_indices`` (the goal
        components plotted as x and y)
    """
    unwrapped = env.unwrapped
    if not hasattr(unwrapped, "layout"):
        raise ValueError(f"Cannot plot {unwrapped}: it has no layout() method giving its walls and goal region")
    return {"walls": [], "boxes": [], "regions": [], **unwrapped.layout()}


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

    figure = Figure(figsize=(5, 5))
    axes = figure.subplots()
    for (x0, y0), (x1, y1) in layout["walls"]:
        axes.plot([x0, x1], [y0, y1], color="black", linewidth=2)
    for x_min, y_min, x_max, y_max in layout["boxes"]:
        axes.add_patch(Rectangle((x_min, y_min), x_max - x_min, y_max - y_min, color="dimgray"))
    for x_min, y_min, x_max, y_max in layout["regions"]:
        axes.add_patch(
            Rectangle((x_min, y_min), x_max - x_min, y_max - y_min, fill=False, linestyle="--", edgecolor="tab:gray")
        )
    colours = colormaps["tab10"]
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
