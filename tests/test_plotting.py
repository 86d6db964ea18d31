import gymnasium as gym
import numpy as np
import pytest

import sb3_gcsl.envs  # noqa: F401
from sb3_gcsl.envs.scripted import LunarLanderScriptedPolicy
from sb3_gcsl.plotting import collect_trajectories, env_layout, plot_trajectories


def test_collect_and_plot_lunar_lander(tmp_path):
    env = gym.make("GoalLunarLander-v0")
    paths, goals = collect_trajectories(LunarLanderScriptedPolicy(continuous=False), env, n_episodes=3, seed=0)
    assert len(paths) == 3 and all(path.shape == (51, 2) for path in paths) and goals.shape == (3, 2)
    plot_trajectories(env, paths, goals, str(tmp_path / "lander.png"))
    assert (tmp_path / "lander.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("env_id, xy_indices, n_boxes", [("GoalFourRooms-v0", (0, 1), 12), ("GoalPusher-v0", (2, 3), 4)])
def test_mujoco_layouts(tmp_path, env_id, xy_indices, n_boxes):
    layout = env_layout(gym.make(env_id))
    assert layout["xy_indices"] == xy_indices and len(layout["boxes"]) == n_boxes
    path = tmp_path / "plot.png"
    plot_trajectories(env_id, [np.zeros((5, 2))], np.zeros((1, 2)), str(path))
    assert path.exists()


def test_plot_rejects_mismatched_goals(tmp_path):
    with pytest.raises(ValueError, match="one \\(T, 2\\) trajectory per goal"):
        plot_trajectories("GoalFourRooms-v0", [np.zeros((5, 2))], np.zeros((2, 2)), str(tmp_path / "x.png"))
