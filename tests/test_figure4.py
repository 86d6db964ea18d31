"""benchmarks/paper/figure4.py: the models of the paper's Figure 4 and the rows of one run (tiny networks and budgets)."""

import pytest
from stable_baselines3 import TD3

from benchmarks.paper import figure4
from sb3_gcsl import GCSL
from sb3_gcsl.baselines import PaperHerReplayBuffer
from sb3_gcsl.common.torch_layers import GoalImageExtractor

# Lunar Lander renders with pygame: no OpenGL needed
ENV_ID = "GoalLunarLanderContinuousImage-v0"


def test_models_share_the_paper_encoder():
    gcsl = figure4.make_model(ENV_ID, "gcsl", seed=0, timesteps=1000, net_arch=[8])
    assert isinstance(gcsl, GCSL) and isinstance(gcsl.policy.features_extractor, GoalImageExtractor)
    assert gcsl.replay_buffer.achieved_goal_key == "observation"  # each image stored once
    assert not gcsl.policy.horizon_conditioned  # the paper's time-invariant policy (gcsl.yml)
    td3 = figure4.make_model(ENV_ID, "td3", seed=0, timesteps=1000)
    assert isinstance(td3, TD3) and isinstance(td3.replay_buffer, PaperHerReplayBuffer)
    assert isinstance(td3.actor.features_extractor, GoalImageExtractor)
    assert isinstance(td3.critic.features_extractor, GoalImageExtractor)
    assert td3.actor.net_arch == [400, 300] and td3.batch_size == 256
    # buffers capped at the budget; warm-up scaled to it, but at least one episode (HER samples finished episodes)
    assert gcsl.buffer_size == td3.buffer_size == 1000
    assert gcsl.learning_starts == td3.learning_starts == figure4.HORIZON
    for model in (gcsl, td3):
        model.env.close()
    with pytest.raises(ValueError, match="continuous actions"):
        figure4.make_model("GoalLunarLanderImage-v0", "td3", seed=0, timesteps=1000)


@pytest.mark.parametrize("method", figure4.METHODS)
def test_run_returns_one_row_per_evaluation(method, tmp_path):
    rows = figure4.run(
        ENV_ID, method, seed=0, timesteps=70, eval_freq=35, eval_episodes=1, net_arch=[8], batch_size=4, state_root=tmp_path
    )
    assert [tuple(row) for row in rows] == [figure4.FIELDS] * 2
    assert [row["eval_timesteps"] for row in rows] == [35, 70]
    assert {(row["env"], row["method"], row["seed"], row["timesteps"]) for row in rows} == {(ENV_ID, method, 0, 70)}
    assert all(0.0 <= row["success_rate"] <= 1.0 and row["final_distance"] >= 0.0 for row in rows)
    assert 0.0 < rows[0]["train_cpu_seconds"] <= rows[1]["train_cpu_seconds"]
