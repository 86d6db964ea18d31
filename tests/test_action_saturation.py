"""benchmarks/paper/action_saturation.py: greedy actions at the action bounds, and whether they depend on the goal."""

import gymnasium as gym
import torch as th
from stable_baselines3 import TD3

import sb3_gcsl.envs  # noqa: F401
from benchmarks.paper import action_saturation


def test_a_saturated_actor_is_at_the_bound_for_every_goal(tmp_path):
    model = TD3("MultiInputPolicy", gym.make("GoalFourRooms-v0"), buffer_size=10, seed=0, device="cpu")
    free = tmp_path / "rl_model_0_steps.zip"
    model.save(free)
    with th.no_grad():  # the last layer's bias far beyond tanh's range: +1 in every dimension, whatever the input
        model.actor.mu[-2].bias.fill_(100.0)
    saturated = tmp_path / "rl_model_10_steps.zip"
    model.save(saturated)

    rows = [action_saturation.saturation_row("td3", path, "GoalFourRooms-v0", 0, 5) for path in (free, saturated)]
    assert [row["checkpoint"] for row in rows] == [0, 10]
    assert float(rows[0]["at bound"]) < 0.5 and float(rows[0]["goal dependence"]) > 0.01
    assert rows[1]["at bound"] == "1.00" and rows[1]["goal dependence"] == "0.000" and rows[1]["mean action"] == "[1., 1.]"
