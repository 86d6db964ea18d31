"""The paper's ablations (Appendix A.4, Figure 7) as ``benchmarks/ablation.py`` configures them: each does what it says."""

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from sb3_gcsl import GCSL
from tests import goal_envs  # noqa: F401  (registers PointGoal-v0)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import ablation


def make_model(variant: str, env: gym.Env | str = "PointGoal-v0", **overrides) -> GCSL:
    """The ablation runner's settings of ``variant`` (on top of the library defaults) on a small network."""
    changes, env_kwargs = ablation.VARIANTS[variant]
    assert not env_kwargs and "algo" not in changes
    settings = {**changes, "policy_kwargs": {**changes.get("policy_kwargs", {}), "net_arch": [32]}}
    settings.setdefault("random_exploration_steps", 100)
    return GCSL("MultiInputPolicy", env, learning_starts=100, batch_size=64, seed=0, **{**settings, **overrides})


def test_figure7_variants_are_runner_variants():
    assert set(ablation.FIGURE7_VARIANTS) <= set(ablation.VARIANTS)
    assert ablation.FIGURE7_VARIANTS[0] == "sampled (paper's text)"


def test_inverse_model_relabels_only_the_next_state():
    model = make_model("inverse model (h = 1)").learn(400)
    batch = model.replay_buffer.sample(256)
    assert th.all(batch.horizons == 1)


class RecordObservations(gym.Wrapper):
    """Keep every observation the env returns, episode by episode."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.episodes: list[list[np.ndarray]] = []

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.episodes.append([obs["observation"].copy()])
        return obs, info

    def step(self, action):
        obs, *rest = self.env.step(action)
        self.episodes[-1].append(obs["observation"].copy())
        return obs, *rest


def test_on_policy_keeps_only_the_latest_transitions():
    env = RecordObservations(gym.make("PointGoal-v0"))
    model = make_model("on-policy (latest 10,000 transitions)", env=env, buffer_size=200).learn(1010)
    buffer = model.replay_buffer
    assert buffer.full and buffer.buffer_size == 200
    # Stored: every observation an action was taken at (all but each episode's last), the oldest overwritten first
    acted_at = np.concatenate([episode[:-1] for episode in env.episodes if len(episode) > 1])
    in_order = np.roll(buffer.observations["observation"][:, 0], -buffer.pos, axis=0)
    np.testing.assert_array_equal(in_order, acted_at[-200:])
    batch = buffer.sample(256)
    assert th.all(batch.horizons >= 1) and th.all(batch.horizons <= 20)


def test_on_policy_configuration_is_the_papers_size():
    changes, _ = ablation.VARIANTS["on-policy (latest 10,000 transitions)"]
    assert changes["buffer_size"] == 10_000


def test_fixed_data_collection_never_acts_with_the_policy(monkeypatch: pytest.MonkeyPatch):
    model = make_model("fixed data collection (uniform random actions)")
    assert model.random_exploration_steps >= 10**9

    def act(*args, **kwargs):
        raise AssertionError("the policy acted during data collection")

    monkeypatch.setattr(model.policy, "act", act)
    model.learn(400)
    assert model._n_updates > 0  # it still trains on the random data


def test_ablation_run_resumes_after_a_stop(tmp_path: Path, interrupt_training):
    import resumable_train

    def make_model():
        return make_model_calls.append(1) or GCSL(
            "MultiInputPolicy", "PointGoal-v0", learning_starts=50, batch_size=32, policy_kwargs=dict(net_arch=[16]), seed=0
        )

    def load_model(path):
        return GCSL.load(path, env=gym.make("PointGoal-v0"))

    make_model_calls: list[int] = []
    state_dir = tmp_path / "run"
    interrupt_training(260)  # the first segment stops once it has passed its first resume point, at step 200
    with pytest.raises(KeyboardInterrupt):
        resumable_train.train_resumably(state_dir, 600, 200, 0, make_model, load_model)
    assert (state_dir / "state.json").is_file() and not (state_dir / "final.json").exists()
    interrupt_training(None)

    final = resumable_train.train_resumably(state_dir, 600, 200, 0, make_model, load_model)
    assert final["num_timesteps"] == 600 and make_model_calls == [1]  # the second segment resumed, built nothing
    assert sorted(path.name for path in (state_dir / "checkpoints").glob("*.zip")) == [
        f"rl_model_{step}_steps.zip" for step in (200, 400, 600)
    ]
    assert GCSL.load(resumable_train.checkpoint_path(state_dir, 600)).num_timesteps == 600
    assert not list(state_dir.glob("resume_*"))  # the resume point is gone once the run is finished
    # A finished run is not trained again
    assert resumable_train.train_resumably(state_dir, 600, 200, 0, make_model, load_model) == final
    assert make_model_calls == [1]


def test_a_worker_registers_gymnasium_robotics_envs(tmp_path: Path):
    # ablation.py's runs go to fresh worker processes, where only what run() imports is registered
    import subprocess

    code = (
        "import sys, pathlib; sys.path.insert(0, 'benchmarks'); import ablation; "
        f"rows = ablation.run('FetchReach-v4', \"sampled (paper's text)\", 0, 50, 50, pathlib.Path({str(tmp_path)!r})); "
        "print(rows[-1]['eval_timesteps'])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(ablation.__file__).parents[1])
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-1] == "50"
