"""The paper's ablations (Appendix A.4, Figure 7) as ``benchmarks.paper.ablation`` configures them: each does what it says."""

import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch as th

from benchmarks.paper import ablation
from sb3_gcsl import GCSL
from tests import goal_envs  # noqa: F401  (registers PointGoal-v0)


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
    from benchmarks import resumable_train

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
        "import pathlib; from benchmarks.paper import ablation; "
        f"rows = ablation.run('FetchReach-v4', \"sampled (paper's text)\", 0, 50, 50, pathlib.Path({str(tmp_path)!r})); "
        "print(rows[-1]['eval_timesteps'])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(__file__).resolve().parents[1])
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[-1] == "50"


def write_summary(path: Path, rows: list[tuple]) -> Path:
    """A ``figure3.py`` ``summary.csv`` with ``(algo, env, seed, budget, eval step, success rate)`` rows."""
    header = "algo,env,seed,budget,timesteps,success_rate,final_distance,wall_seconds,machine\n"
    path.write_text(header + "".join(f"{','.join(map(str, row))},0.1,10.0,\n" for row in rows))
    return path


def test_the_papers_gcsl_entries_are_the_baseline():
    for env_id in ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0", "GoalLunarLanderContinuous-v0"):
        assert ablation.is_baseline_entry(env_id), env_id
    # The library's defaults (gymnasium-robotics entries, unlisted envs) are time-varying: not the baseline
    assert not ablation.is_baseline_entry("FetchReach-v4")
    assert not ablation.is_baseline_entry("PointGoal-v0")


def test_figure3_runs_of_the_baselines_settings_stand_for_it(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    # algo, env, seed, budget, eval step, success: a full-budget GCSL run (kept), a small-budget one whose warm-up
    # figure3.py scaled down (dropped), another algorithm (dropped), an env whose entry is not the baseline
    rows = [
        ("gcsl", "GoalFourRooms-v0", 1, 200000, 100000, 0.5),
        ("gcsl", "GoalFourRooms-v0", 1, 200000, 200000, 0.5),
        ("gcsl", "GoalFourRooms-v0", 0, 15000, 15000, 0.5),
        ("td3", "GoalFourRooms-v0", 1, 200000, 200000, 0.5),
        ("gcsl", "FetchReach-v4", 0, 200000, 200000, 0.5),
    ]
    summary = write_summary(tmp_path / "summary.csv", rows)
    baseline = ablation.figure3_baseline(summary)
    assert list(baseline.columns) == list(ablation.FIELDS)
    assert baseline[["env", "variant", "seed", "timesteps", "eval_timesteps"]].values.tolist() == [
        ["GoalFourRooms-v0", ablation.BASELINE, 1, 200000, 100000],
        ["GoalFourRooms-v0", ablation.BASELINE, 1, 200000, 200000],
    ]
    assert ablation.figure3_baseline(tmp_path / "missing.csv").empty

    # ablation.py does not train the baseline where figure3.py has: only the other variant's run is trained
    trained = []

    def run(env_id, variant, seed, timesteps, eval_freq, state_root):
        trained.append((variant, seed))
        return [dict(zip(ablation.FIELDS, (env_id, variant, seed, timesteps, timesteps, 0.25, 0.2, 1.0), strict=True))]

    output = tmp_path / "variants.csv"
    monkeypatch.setattr(ablation, "run", run)
    monkeypatch.setattr(ablation, "run_as_completed", lambda function, jobs, n_workers: (function(*job) for job in jobs))
    argv = ["ablation.py", "--seeds", "2", "--timesteps", "200000", "--jobs", "1", "--output", str(output)]
    variants = ["--variants", ablation.BASELINE, "inverse model (h = 1)"]
    monkeypatch.setattr(sys, "argv", [*argv, "--figure3-summary", str(summary), *variants])
    ablation.main()
    assert sorted(trained) == [("inverse model (h = 1)", 0), ("inverse model (h = 1)", 1), (ablation.BASELINE, 0)]
    # --first-seed picks the seeds; seed 1's baseline is figure3.py's run
    trained.clear()
    argv = [*argv[:-2], "--output", str(tmp_path / "seed1.csv"), "--seeds", "1", "--first-seed", "1"]
    monkeypatch.setattr(sys, "argv", [*argv, "--figure3-summary", str(summary), *variants])
    ablation.main()
    assert trained == [("inverse model (h = 1)", 1)]


def test_figure7_plot_draws_the_baseline_from_figure3(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys):
    from benchmarks.paper import plot_ablation

    variants, figure = tmp_path / "variants.csv", tmp_path / "figure7.png"
    rows = [("gcsl", "GoalFourRooms-v0", 0, 200000, 100000, 0.6), ("gcsl", "GoalFourRooms-v0", 0, 200000, 200000, 0.8)]
    summary = write_summary(tmp_path / "summary.csv", rows)
    variants.write_text(
        ",".join(ablation.FIELDS) + "\n"
        'GoalFourRooms-v0,"inverse model (h = 1)",0,200000,100000,0.2,0.3,10.0\n'
        'GoalFourRooms-v0,"inverse model (h = 1)",0,200000,200000,0.3,0.3,20.0\n'
    )
    argv = ["plot_ablation.py", "--csv", str(variants), "--figure3-summary", str(summary), "--output", str(figure)]
    monkeypatch.setattr(sys, "argv", [*argv, "--envs", "GoalFourRooms-v0"])
    plot_ablation.main()
    out = capsys.readouterr().out
    assert figure.is_file()
    assert f"| GoalFourRooms-v0 | 200000 | {ablation.BASELINE} | 0.80 ± 0.00 | 1 |" in out
    assert "| GoalFourRooms-v0 | 200000 | inverse model (h = 1) | 0.30 ± 0.00 | 1 |" in out


def test_figure7_plot_keeps_a_variant_colour_and_legend_across_panels(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    import pandas as pd

    from benchmarks.paper import plot_ablation

    thermometer = "sampled, time-varying, thermometer horizon (authors' encoding)"
    rows = [
        ("GoalFourRooms-v0", "inverse model (h = 1)"),
        ("GoalPusher-v0", "on-policy (latest 10,000 transitions)"),
        ("GoalPusher-v0", thermometer),
    ]
    results = pd.DataFrame(
        [(env_id, variant, 0, 20000, step, 0.5, 0.1, 1.0) for env_id, variant in rows for step in (10000, 20000)],
        columns=ablation.FIELDS,
    )
    saved = []
    monkeypatch.setattr(plot_ablation, "save_figure", lambda fig, path: saved.append(fig))
    variants = list(ablation.FIGURE7_VARIANTS)
    plot_ablation.plot(results, ["GoalFourRooms-v0", "GoalPusher-v0"], variants, {}, tmp_path / "figure7.png")
    (fig,) = saved
    # the legend lists the variants of every panel, not only the first panel's
    assert [text.get_text() for text in fig.legends[0].get_texts()] == [variant for _, variant in rows]
    # a variant has the same colour wherever it is drawn: its index in the variant list
    colours = {line.get_label(): line.get_color() for ax in fig.axes for line in ax.get_lines()}
    assert colours == {variant: f"C{variants.index(variant)}" for _, variant in rows}
