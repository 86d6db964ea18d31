"""benchmarks/paper/figure6.py: the Appendix A.5 initialisation of TD3-HER and the rows of one run."""

import argparse
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th
from stable_baselines3 import TD3
from torch.nn import functional as F

import sb3_gcsl.envs  # noqa: F401
from benchmarks import common
from benchmarks.paper import figure6
from sb3_gcsl import GCSLReplayBuffer
from sb3_gcsl.baselines import PaperHerReplayBuffer
from sb3_gcsl.demonstrations import rollout_episodes
from sb3_gcsl.envs.scripted import PusherScriptedPolicy


def bc_loss(model: TD3, demos: list[dict]) -> float:
    relabeler = GCSLReplayBuffer(200, model.observation_space, model.action_space, device="cpu")
    relabeler.add_episodes([(episode["observations"], model.policy.scale_action(episode["actions"])) for episode in demos])
    np.random.seed(0)
    batch = relabeler.sample(512)
    with th.no_grad():
        return F.mse_loss(model.actor(batch.observations), batch.actions).item()


def test_td3_initialisation_clones_the_expert_and_fills_the_buffer():
    env = gym.make("GoalPusher-v0")
    model = TD3(
        "MultiInputPolicy",
        env,
        replay_buffer_class=PaperHerReplayBuffer,
        policy_kwargs=dict(net_arch=[32]),
        batch_size=64,
        learning_starts=0,
        seed=0,
        device="cpu",
    )
    demos = rollout_episodes(env, PusherScriptedPolicy(), 2, seed=0)
    uniform = rollout_episodes(env, None, 2, seed=1)
    critic_before = [p.detach().clone() for p in model.critic.parameters()]
    loss_before = bc_loss(model, demos)
    figure6.initialize_td3(model, demos, uniform, steps=200)
    assert bc_loss(model, demos) < 0.6 * loss_before
    # the target actor is the cloned one, the critics moved, all four episodes are in TD3-HER's buffer, whole
    for target, actor in zip(model.actor_target.parameters(), model.actor.parameters(), strict=True):
        assert th.equal(target, actor)
    assert any(not th.equal(before, after) for before, after in zip(critic_before, model.critic.parameters(), strict=True))
    buffer = model.replay_buffer
    assert buffer.pos == 200 and buffer.ep_length[:200, 0].tolist() == [50] * 200
    np.testing.assert_allclose(buffer.actions[:50, 0], model.policy.scale_action(demos[0]["actions"]), rtol=1e-6)
    model.learn(20)  # and TD3-HER goes on from there
    assert model.num_timesteps == 20 and buffer.pos == 220


def test_zoo_kwargs_follow_the_hyperparameter_files():
    gcsl = common.zoo_model_kwargs("gcsl", figure6.ENV_ID, 2000)
    assert gcsl["policy_kwargs"] == {"net_arch": [400, 300], "n_bins": 3, "horizon_conditioned": False}
    assert (gcsl["random_exploration_steps"], gcsl["learning_starts"]) == (200, 100)  # scaled to the budget
    td3 = common.zoo_model_kwargs("td3", figure6.ENV_ID, 100_000)
    assert td3["replay_buffer_class"] is PaperHerReplayBuffer and td3["learning_starts"] == 1000
    np.testing.assert_allclose(td3["action_noise"]._sigma, [0.2, 0.2])


def test_a_stopped_run_resumes_after_its_initialisation(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, interrupt_training):
    from benchmarks import resumable_train
    from sb3_gcsl import GCSL

    args = argparse.Namespace(timesteps=300, eval_freq=100, demos=2, pretrain_steps=5, eval_episodes=2, state_dir=tmp_path)
    initialisations = []
    train_offline = GCSL.train_offline
    monkeypatch.setattr(GCSL, "train_offline", lambda self, *a, **k: initialisations.append(1) or train_offline(self, *a, **k))
    interrupt_training(150)  # the first segment stops once it has passed its first resume point, at step 100
    with pytest.raises(KeyboardInterrupt):
        figure6.run("gcsl_demos", 0, args)
    (state_dir,) = tmp_path.iterdir()
    assert (state_dir / "state.json").is_file() and not (state_dir / "final.json").exists()
    interrupt_training(None)

    rows = figure6.run("gcsl_demos", 0, args)
    assert initialisations == [1]  # the second segment resumed from step 100: no second initialisation
    assert [row["timesteps"] for row in rows] == [0, 100, 200, 300]
    assert GCSL.load(resumable_train.checkpoint_path(state_dir, 300)).num_timesteps == 300
    assert figure6.run("gcsl_demos", 0, args) == rows  # a finished run is not trained again, only evaluated


def test_penalised_rows_train_with_the_action_penalty_after_a_resume(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, interrupt_training
):
    from sb3_gcsl.baselines import ActionL2Penalty

    args = argparse.Namespace(
        timesteps=200, eval_freq=100, demos=2, pretrain_steps=5, eval_episodes=2, state_dir=tmp_path, action_penalty=0.3
    )
    penalties = []  # the penalty weights of the actor at the start of every training segment
    learn = TD3.learn
    monkeypatch.setattr(
        TD3,
        "learn",
        lambda self, *a, **k: (
            penalties.append([m.weight for m in self.actor.mu if isinstance(m, ActionL2Penalty)]) or learn(self, *a, **k)
        ),
    )
    interrupt_training(150)
    with pytest.raises(KeyboardInterrupt):
        figure6.run("td3_demos_l2", 0, args)
    interrupt_training(None)
    rows = figure6.run("td3_demos_l2", 0, args)
    assert penalties == [[0.3], [0.3]] and [row["timesteps"] for row in rows] == [0, 100, 200]
    (state_dir,) = tmp_path.iterdir()
    assert state_dir.name == "td3_demos_l2_s0_n200_e100_demos2_pretrain5_penalty0.3"
