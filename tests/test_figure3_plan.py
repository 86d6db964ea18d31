"""``benchmarks/paper/figure3.py``'s rows: a variant row trains another row's hyperparameter file with overrides."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_a_variant_row_runs_another_rows_file_with_its_overrides(tmp_path):
    from benchmarks.paper import figure3

    (run,) = figure3.plan_runs(["gcsl_5bins"], ["PointMaze_UMaze-v3"], [0], 100_000)
    command = figure3.zoo_command(run, 10_000, tmp_path)
    assert command[command.index("--algo") + 1] == "gcsl"
    assert command[command.index("-conf") + 1] == "zoo_hyperparams/gcsl.yml"
    assert command[command.index("-params") + 1] == "policy_kwargs:dict(n_bins=5)"
    # several overrides: each its own -params item
    (half,) = figure3.plan_runs(["wgcsl_half"], ["PointMaze_UMaze-v3"], [0], 100_000)
    command = figure3.zoo_command(half, 10_000, tmp_path)
    assert command[command.index("-conf") + 1] == "zoo_hyperparams/wgcsl.yml"
    assert command[command.index("-params") + 1 :][:2] == ["train_freq:2", "gradient_steps:1"]
    # its own folder and CSV rows, apart from the defaults' run
    assert figure3.run_folder(run, tmp_path).name == "gcsl_5bins_PointMaze_UMaze-v3_seed0_n100000"
    # the paper's envs have no variant run unless asked for, and Figure 3 runs its four rows by default
    assert figure3.FIGURE3_ALGOS == ("gcsl", "td3", "td3_sb3her", "trpo")


def test_sac_row_uses_its_own_file():
    from benchmarks.paper import figure3

    runs = figure3.plan_runs(["sac_sb3her"], ["GoalFourRooms-v0", "PointMaze_UMaze-v3"], [0], None)
    assert [(run.env_id, run.timesteps, run.overrides) for run in runs] == [("PointMaze_UMaze-v3", 100_000, ())]


def test_an_evaluation_row_evaluates_the_runs_of_its_row_with_sampled_actions(tmp_path, monkeypatch):
    from benchmarks.paper import figure3

    (run,) = figure3.plan_runs(["gcsl_sampled"], ["PointMaze_UMaze-v3"], [0], 20_000)
    (trained,) = figure3.plan_runs(["gcsl"], ["PointMaze_UMaze-v3"], [0], 20_000)
    # the defaults' training: the same command and folder
    assert figure3.zoo_command(run, 10_000, tmp_path) == figure3.zoo_command(trained, 10_000, tmp_path)
    folder = figure3.run_folder(run, tmp_path)
    assert folder == figure3.run_folder(trained, tmp_path)
    # a finished run: two checkpoints; the evaluation is recorded, not run
    checkpoints = folder / figure3.STATE_DIR / "checkpoints"
    checkpoints.mkdir(parents=True)
    for step in (10_000, 20_000):
        (checkpoints / f"rl_model_{step}_steps.zip").touch()
        times = f'"wall_seconds": {step / 100}' + (f', "cpu_seconds": {step / 200}' if step > 10_000 else "")
        (checkpoints / f"rl_model_{step}_steps.json").write_text("{" + times + "}")
    monkeypatch.setattr(figure3, "train", lambda run, eval_freq, log_folder: folder / figure3.STATE_DIR)
    calls = []

    def evaluate_checkpoint(algo, path, env_id, seed, n_eval_episodes, deterministic):
        calls.append((algo, path.name, deterministic))
        return 0, {"success_rate": 0.5, "final_distance": 0.25}

    monkeypatch.setattr(figure3, "evaluate_checkpoint", evaluate_checkpoint)
    rows = figure3.evaluate_run(run, 10_000, tmp_path, 2)
    assert calls == [("gcsl", "rl_model_10000_steps.zip", False), ("gcsl", "rl_model_20000_steps.zip", False)]
    # (the first checkpoint's JSON, of older code, has no CPU time)
    assert [(row["algo"], row["timesteps"], row["wall_seconds"], row["cpu_seconds"]) for row in rows] == [
        ("gcsl_sampled", 10_000, 100.0, ""),
        ("gcsl_sampled", 20_000, 200.0, 100.0),
    ]
    # its own evaluations file beside the defaults' (which it leaves alone)
    assert (folder / "evaluations_gcsl_sampled.json").is_file() and not (folder / figure3.EVALUATIONS_FILE).exists()
    assert figure3.evaluate_run(run, 10_000, tmp_path, 2) == rows and len(calls) == 2
