"""
Every published run, listed once, as OGBench's ``hyperparameters.sh`` lists its runs: per suite, the command lines of
its runs and of the tables and figures made from their CSVs (each a module of this package and its arguments, run as
``python -m benchmarks MODULE ARGS``). Each run module is resumable and skips what its CSV already holds, so a suite's
command can be given again after an interruption; ``--rerun`` in a module's own options (where it has one) or another
``--output`` runs rows again.
"""

from dataclasses import dataclass, field

Command = tuple[str, ...]

PAPER_ENVS = ("GoalFourRooms-v0", "GoalLunarLanderContinuous-v0", "GoalLunarLander-v0")
FIGURE7_ENVS = ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0")
# The rows of benchmarks/results/robotics.csv: env -> (budget, {algo: seeds})
ROBOTICS_RUNS = {
    "PointMaze_UMaze-v3": (
        "100000",
        {
            "gcsl": 3,
            "td3_sb3her": 3,
            "wgcsl": 3,
            "wgcsl_half": 3,
            "gcsl_sampled": 3,
            "gcsl_gaussian": 2,
            "gcsl_5bins": 1,
            "gcsl_argmax": 1,
            "wgcsl_gaussian": 1,
            "sac_sb3her": 1,
        },
    ),
    "PointMaze_Medium-v3": ("200000", {"gcsl": 3, "td3_sb3her": 3, "wgcsl_half": 3, "sac_sb3her": 1}),
    "FetchPush-v4": ("200000", {"gcsl": 3, "td3_sb3her": 3, "wgcsl_half": 3, "sac_sb3her": 1}),
}
# The online candidates for the defaults (benchmarks/figure3.py's screen_* rows)
SCREEN_ONLINE = (
    "screen_gcsl",
    "screen_gcsl_sampled",
    "screen_wgcsl",
    "screen_wgcsl_sampled",
    "screen_gcsl_5bins",
    "screen_wgcsl_5bins",
    "screen_gcsl_future",
)


@dataclass(frozen=True)
class Suite:
    """
    One question's runs and tables.

    :param question: what the suite measures, and the page that answers it
    :param runs: the command lines of its runs (module, then arguments)
    :param tables: the command lines that make its tables and figures from the CSVs
    """

    question: str
    runs: tuple[Command, ...] = ()
    tables: tuple[Command, ...] = field(default=())


def _robotics_runs() -> tuple[Command, ...]:
    """:return: one command per row group of robotics.csv (one seed each: the runs of a seed resume on their own)"""
    return tuple(
        (
            "figure3",
            "--seeds",
            "1",
            "--first-seed",
            str(seed),
            "--timesteps",
            budget,
            "--eval-freq",
            "10000",
            "--algos",
            algo,
            "--envs",
            env,
            "--jobs",
            "1",
            "--log-folder",
            "logs/robotics",
            "--output",
            "benchmarks/results/robotics.csv",
        )
        for env, (budget, seeds) in ROBOTICS_RUNS.items()
        for algo, n_seeds in seeds.items()
        for seed in range(n_seeds)
    )


SUITES: dict[str, Suite] = {
    "figure3": Suite(
        "The paper's Figure 3 at its budgets: GCSL, TD3-HER (paper), TD3 + SB3 HER and TRPO, 3 seeds (docs/RESULTS.md)",
        runs=(
            ("figure3", "--seeds", "3", "--jobs", "2", "--algos", "gcsl", "td3", "trpo", "--envs", *PAPER_ENVS),
            (
                "figure3",
                "--seeds",
                "3",
                "--jobs",
                "2",
                "--algos",
                "td3_sb3her",
                "trpo",
                "--timesteps",
                "200000",
                "--envs",
                "GoalFourRooms-v0",
                "GoalPusher-v0",
                "GoalLunarLanderContinuous-v0",
            ),
            ("figure3", "--seeds", "3", "--jobs", "2", "--algos", "gcsl", "--envs", "GoalPusher-v0"),
            ("figure3", "--seeds", "1", "--jobs", "2", "--algos", "td3", "--envs", "GoalPusher-v0"),
        ),
        tables=(("plot_figure3", "--budgets", "200000", "1000000", "--tag", "paper"),),
    ),
    "figure3-small": Suite(
        "Figure 3's comparison at 15,000 steps, 3 seeds (docs/RESULTS.md)",
        runs=(
            (
                "figure3",
                "--seeds",
                "3",
                "--timesteps",
                "15000",
                "--eval-freq",
                "2500",
                "--jobs",
                "2",
                "--algos",
                "gcsl",
                "td3_sb3her",
                "trpo",
            ),
        ),
        tables=(("plot_figure3", "--budgets", "15000"),),
    ),
    "ablations": Suite(
        "The paper's Figures 5 and 7: GCSL's ablations at 2e5 steps, 3 seeds (docs/RESULTS.md)",
        runs=tuple(
            (
                "ablation",
                "--env",
                env,
                "--seeds",
                "3",
                "--timesteps",
                "200000",
                "--eval-freq",
                "10000",
                "--jobs",
                "2",
                "--variants",
                "figure7",
            )
            for env in FIGURE7_ENVS
        ),
        tables=(
            # The figure3 suite's 1e6 GCSL runs on pushing would be the baseline there: plot the 2e5 ones
            ("plot_ablation", "--envs", *FIGURE7_ENVS, "--timesteps", "GoalPusher-v0=200000"),
            (
                "plot_ablation",
                "--envs",
                "GoalPusher-v0",
                "--timesteps",
                "GoalPusher-v0=200000",
                "--output",
                "docs/figures/figure5.png",
            ),
        ),
    ),
    "figure6": Suite(
        "The paper's Figure 6: GCSL and TD3-HER (paper) from demonstrations on pushing, 3 seeds (docs/RESULTS.md)",
        runs=(("figure6", "--timesteps", "100000", "--eval-freq", "10000", "--seeds", "0", "1", "2", "--jobs", "2"),),
        tables=(("plot_figure6",),),
    ),
    "offline": Suite(
        "GCSL trained offline on recorded datasets of the paper's tasks and FetchReach-v4 (docs/RESULTS.md)",
        runs=(
            (
                "offline",
                "--episodes",
                "200",
                "1000",
                "--gradient-steps",
                "20000",
                "--eval-freq",
                "5000",
                "--seeds",
                "0",
                "1",
                "2",
                "--jobs",
                "2",
            ),
        ),
    ),
    "ogbench": Suite(
        "Offline GCSL variants on OGBench's datasets (regenerated), 50,000 gradient steps, 3 seeds (docs/ogbench.md)",
        runs=(("ogbench_offline", "--seeds", "0", "1", "2", "--jobs", "2"),),
        tables=(("plot_ogbench",),),
    ),
    "robotics": Suite(
        "Online GCSL, its candidate fixes and WGCSL against TD3 + SB3 HER and SAC + SB3 HER on gymnasium-robotics "
        "(docs/robotics.md)",
        runs=_robotics_runs(),
        tables=(("plot_robotics",),),
    ),
    "recipe-screen": Suite(
        "Which configuration should be the default: candidates on the short suite (offline: 25,000 gradient steps; "
        "online: PointMaze_UMaze-v3 and GoalPusher-v0 at 5e4, FetchReach-v4 at 2e4), 2 seeds",
        runs=tuple(
            (
                "ogbench_offline",
                "--datasets",
                "pointmaze-medium-navigate-v0",
                "pointmaze-medium-stitch-v0",
                "--gradient-steps",
                "25000",
                "--eval-at",
                "10000",
                "--output",
                "benchmarks/results/screen_offline.csv",
                "--seeds",
                seed,
                "--variants",
                *variants,
                *batch,
            )
            for seed in ("0", "1")
            for variants, batch in (
                (
                    ("time-varying-5bins-future", "time-varying-9bins", "time-invariant-5bins", "time-varying-5bins"),
                    (),
                ),
                (("ogbench-gcbc",), ("--batch-size", "1024")),
                (("wgcsl-5bins",), ()),
            )
        )
        + tuple(
            (
                "figure3",
                "--seeds",
                "1",
                "--first-seed",
                seed,
                "--timesteps",
                timesteps,
                "--eval-freq",
                eval_freq,
                "--algos",
                *SCREEN_ONLINE,
                "--envs",
                *envs,
                "--jobs",
                "1",
                "--log-folder",
                "logs/screen",
                "--output",
                "benchmarks/results/screen_online.csv",
            )
            for seed in ("0", "1")
            for timesteps, eval_freq, envs in (
                ("50000", "10000", ("PointMaze_UMaze-v3", "GoalPusher-v0")),
                ("20000", "5000", ("FetchReach-v4",)),
            )
        ),
    ),
    "references": Suite(
        "Policies that learn nothing (uniform random, the zero action) under the paper's protocol (docs/RESULTS.md)",
        runs=(("reference_policies",),),
    ),
    "time-to-success": Suite(
        "Wall-clock and CPU time of GCSL and TD3 + SB3 HER to 0.8 success (docs/RESULTS.md)",
        runs=(("time_to_success", "--envs", "GoalFourRooms-v0", "FetchReach-v4", "--seeds", "3", "--eval-freq", "1000"),),
    ),
    "speed": Suite(
        "Throughput and memory of GCSL against SB3's TD3 + HerReplayBuffer (docs/benchmarks.md)",
        runs=(("throughput",), ("memory",), ("horizon_cost",), ("image_throughput",), ("image_envs",), ("soak",)),
    ),
}


def all_tables() -> tuple[Command, ...]:
    """:return: every suite's table commands, each once, in the order of the suites"""
    return tuple(dict.fromkeys(table for suite in SUITES.values() for table in suite.tables))
