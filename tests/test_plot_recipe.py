"""plot_recipe: the screen's cells are the final evaluations of each configuration, merged across its three CSVs."""

from pathlib import Path

import pandas as pd

from benchmarks.offline import plot_recipe


def _write(folder: Path) -> None:
    offline = dict(dataset="pointmaze-medium-navigate-v0", eval_episodes=50)
    pd.DataFrame(
        [
            dict(offline, variant="time-varying-5bins", seed=0, gradient_steps=10_000, overall=0.9),
            dict(offline, variant="time-varying-5bins", seed=0, gradient_steps=25_000, overall=0.3),
            dict(offline, variant="time-varying-5bins", seed=1, gradient_steps=25_000, overall=0.5),
            dict(offline, variant="time-varying-9bins", seed=0, gradient_steps=10_000, overall=0.7),  # not finished
        ]
    ).to_csv(folder / "screen_offline.csv", index=False)
    pd.DataFrame(
        [
            dict(env="FetchReach-v4", variant="5bins", seed=0, budget=20_000, steps=5_000, success_rate=0.2),
            dict(env="FetchReach-v4", variant="5bins", seed=0, budget=20_000, steps=20_000, success_rate=1.0),
        ]
    ).to_csv(folder / "screen_offline_fetchreach.csv", index=False)
    pd.DataFrame(
        [
            dict(algo="screen_gcsl_5bins", env="GoalPusher-v0", seed=0, budget=50_000, timesteps=50_000, success_rate=0.4),
            dict(algo="screen_wgcsl", env="GoalPusher-v0", seed=0, budget=50_000, timesteps=40_000, success_rate=0.6),
        ]
    ).to_csv(folder / "screen_online.csv", index=False)


def test_a_cell_is_the_mean_of_the_final_evaluations_of_each_seed(tmp_path: Path):
    _write(tmp_path)
    table = plot_recipe.screen_table(plot_recipe.final_results(tmp_path)).splitlines()
    assert table[0].startswith("| configuration | medium-navigate, offline 25k |")
    (five_bins,) = (line for line in table if line.startswith("| 5 bins |"))
    # The offline variant, the FetchReach variant and the online algo of 5 bins are one row; the 10k row is not final
    assert five_bins == "| 5 bins | 0.40 ± 0.10 (2) | - | 1.00 (1) | - | 0.40 (1) | - |"
    # Unfinished runs (9 bins at 10k, WGCSL at 40,000 of 50,000 steps) have no cell, and a row with none is left out
    assert not any(line.startswith(("| 9 bins |", "| WGCSL weights |")) for line in table)


def test_the_offline_table_takes_the_budgets_last_step():
    def row(variant: str, seed: int, steps: int, overall: float) -> dict:
        return dict(dataset="pointmaze-medium-navigate-v0", dataset_episodes=1000, batch_size=256, variant=variant,
                    seed=seed, gradient_steps=steps, overall=overall, train_seconds=steps / 100)  # fmt: skip

    defaults = "time-varying-9bins-future-ema"
    ogbench = pd.DataFrame(
        [
            row(defaults, 0, 25_000, 0.9), row(defaults, 0, 40_000, 0.7), row(defaults, 0, 50_000, 0.8),
            row(defaults, 1, 25_000, 0.5), row(defaults, 1, 50_000, 0.6),
            row(defaults, 2, 25_000, 0.99),  # not finished: neither its cell nor its fall
            row("time-varying", 0, 50_000, 0.4), row("time-varying", 0, 60_000, 0.9),  # past the budget: left out
        ]
    )  # fmt: skip
    fetchreach = pd.DataFrame(
        [dict(env="FetchReach-v4", variant="offline-defaults", seed=0, budget=20_000, steps=20_000, success_rate=1.0)]
    )
    table = plot_recipe.offline_table(ogbench, fetchreach).splitlines()
    cells = {line.split(" | ")[0].lstrip("| "): line.split(" | ")[1:] for line in table[2:]}
    assert cells["offline defaults"][0] == "70.0 ± 10.0 (2)" and cells["offline defaults"][-2] == "100.0 (1)"
    assert cells["3 bins, no weights"][0] == "40.0 (1)"
    # the median CPU minutes of the runs that reached the budget: 500 s for each
    assert cells["offline defaults"][-1].strip(" |") == "8" and cells["3 bins, no weights"][-1].strip(" |") == "8"


def test_the_fall_counts_only_evaluations_with_50_episodes_from_25k_on():
    def row(variant: str, seed: int, steps: int, overall: float, episodes: int) -> dict:
        return dict(dataset="pointmaze-medium-navigate-v0", dataset_episodes=1000, batch_size=256, variant=variant,
                    seed=seed, gradient_steps=steps, overall=overall, eval_episodes=episodes)  # fmt: skip

    constant, decay = "time-varying-9bins-future-ema", "time-varying-9bins-future-ema-decay"
    longer = "time-varying-9bins-future-ema9998"
    ogbench = pd.DataFrame(
        [
            row(constant, 0, 10_000, 0.2, 10), row(constant, 0, 25_000, 0.99, 10), row(constant, 0, 30_000, 0.99, 10),
            row(constant, 0, 40_000, 0.99, 10), row(constant, 0, 50_000, 0.7, 50),
            *(row(decay, seed, steps, 0.8 + 0.01 * seed, 50) for seed in (0, 1) for steps in (25_000, 30_000, 40_000)),
            row(decay, 0, 50_000, 0.8, 50), row(decay, 1, 50_000, 0.75, 50),
            row(decay, 2, 25_000, 0.9, 50),  # not finished: no fall
            *(row(longer, 1, steps, 0.6, 50) for steps in (25_000, 30_000, 40_000)), row(longer, 1, 50_000, 0.5, 50),
        ]
    )  # fmt: skip
    # the constant rate's checkpoints re-evaluated with 50 episodes replace its 10-episode evaluations from 25k on
    evaluations = pd.DataFrame([row(constant, 0, steps, 0.8, 50) for steps in (25_000, 30_000, 40_000)])
    falls = plot_recipe.fall_results(ogbench, evaluations)
    constant_runs = falls[falls["variant"] == constant]
    assert constant_runs["success"].round(1).tolist() == [20.0, 80.0, 80.0, 80.0, 70.0]
    table = plot_recipe.fall_table(falls).splitlines()
    cells = {line.split(" | ")[0].lstrip("| "): line.split(" | ")[1] for line in table[2:]}
    assert cells["constant learning rate: at 50k"] == "70.0 (1)"
    assert cells["constant learning rate: fall after 25k (each seed)"] == "10 (10)"
    assert cells["learning rate decaying to 0: at 50k"] == "77.5 ± 2.5 (2)"
    assert cells["learning rate decaying to 0: fall after 25k (each seed)"] == "6 (0, 6)"
    # a seed other than 0, 1, ... is named
    assert cells["constant rate, moving average over 5,000 steps: fall after 25k (each seed)"] == "10 (seed 1: 10)"


def test_the_online_table_takes_the_defaults_runs_by_episode_length(tmp_path: Path):
    def row(algo: str, env: str, seed: int, budget: int, timesteps: int, success: float, cpu: float | None = 10.0):
        return dict(algo=algo, env=env, seed=seed, budget=budget, timesteps=timesteps, success_rate=success, cpu_seconds=cpu)

    pd.DataFrame(
        [
            row("screen_gcsl", "GoalPusher-v0", 0, 100_000, 100_000, 0.6),
            row("screen_gcsl", "GoalPusher-v0", 1, 100_000, 100_000, 0.8, cpu=30.0),
            row("screen_gcsl", "GoalPusher-v0", 2, 100_000, 50_000, 0.1),  # not the budget
            row("screen_gcsl", "PointMaze_UMaze-v3", 0, 100_000, 100_000, 0.2),  # the old defaults' runs: not used
        ]
    ).to_csv(tmp_path / "recipe_online.csv", index=False)
    pd.DataFrame(
        [
            row("wgcsl_half", "PointMaze_UMaze-v3", 0, 100_000, 100_000, 0.9),
            row("gcsl", "PointMaze_UMaze-v3", 0, 100_000, 100_000, 0.5),
        ]
    ).to_csv(tmp_path / "robotics.csv", index=False)
    # The same seed evaluated at 1e5 in a 2e5 and in a 1e6 run: one seed; no CPU column
    summary = [row("gcsl", "GoalPusher-v0", 0, budget, 100_000, 0.7, cpu=None) for budget in (200_000, 1_000_000)]
    pd.DataFrame(summary).drop(columns="cpu_seconds").to_csv(tmp_path / "summary.csv", index=False)

    table = plot_recipe.online_table(plot_recipe.online_results(tmp_path)).splitlines()
    assert table[0] == f"| configuration | {' | '.join(plot_recipe.ONLINE_TASKS)} |"
    cells = {line.split(" | ")[0].removeprefix("| "): line.split(" | ")[1:] for line in table[2:]}
    # GoalPusher-v0 is the second column, PointMaze_UMaze-v3 the fifth
    assert cells["defaults"][1] == "0.70 ± 0.10 (2), 20 s" and cells["defaults"][4] == "0.90 (1), 10 s"
    assert cells["no weights (`advantage_weights=False`)"][4] == "0.50 (1), 10 s"
    assert cells["the paper's configuration (a 2e5 run at 1e5)"][1] == "0.70 (1)"
    assert cells["SAC + SB3 HER"][1] == "-"


def test_the_long_run_table_joins_the_suites_evaluations_to_the_longer_ones():
    def row(steps: int, overall: float, episodes: int, seed: int = 0) -> dict:
        return dict(dataset="pointmaze-medium-navigate-v0", dataset_episodes=1000, batch_size=256, variant="ogbench-gcbc",
                    seed=seed, gradient_steps=steps, overall=overall, eval_episodes=episodes, regenerated=True,
                    machine="m")  # fmt: skip

    ogbench = pd.DataFrame([row(10_000, 0.1, 10), row(50_000, 0.2, 50), row(50_000, 0.9, 50, seed=1)])
    long = pd.DataFrame([row(50_000, 0.2, 50), row(100_000, 0.3, 50)])
    table = plot_recipe.long_run_table(ogbench, long).splitlines()
    assert "10 episodes per task at 10,000 steps, 50 episodes per task at 50,000 and 100,000 steps" in table[0]
    assert table[-3:] == [
        "| variant | seeds | 10,000 steps | 50,000 steps | 100,000 steps |",
        "| --- | --- | --- | --- | --- |",
        "| `ogbench-gcbc` | 1 | 10.0 | 20.0 | 30.0 |",
    ]


def test_the_likelihood_table_has_a_row_per_run_and_measure():
    rows = pd.DataFrame(
        [
            dict(
                dataset="pointmaze-large-navigate-v0",
                variant="v",
                seed=1,
                gradient_steps=steps,
                data=data,
                nll=nll,
                fit=0.1,
                overall=overall,
            )
            for steps, overall in ((10_000, 0.2), (20_000, 0.5))
            for data, nll in (("seen", 4.0 - steps / 1e5), ("held-out", 4.1 - steps / 1e5))
        ]
    )
    assert plot_recipe.likelihood_table(rows).splitlines() == [
        "| run |  | 10k | 20k |",
        "| --- | --- | --- | --- |",
        "| large-navigate, `v`, seed 1 | NLL, seen | 3.900 | 3.800 |",
        "| large-navigate, `v`, seed 1 | NLL, held-out | 4.000 | 3.900 |",
        "| large-navigate, `v`, seed 1 | success (%) | 20 | 50 |",
    ]
