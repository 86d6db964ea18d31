"""
Every published run, listed once, as OGBench's ``hyperparameters.sh`` lists its runs: per suite, the command lines of
its runs and of the tables and figures made from their CSVs (each a module of this package and its arguments, run as
``python -m benchmarks MODULE ARGS``). Each run module is resumable and skips what its CSV already holds, so a suite's
command can be given again after an interruption; ``--rerun`` in a module's own options (where it has one) or another
``--output`` runs rows again.
"""

from collections.abc import Sequence
from dataclasses import dataclass, field

Command = tuple[str, ...]

PAPER_ENVS = ("GoalFourRooms-v0", "GoalLunarLanderContinuous-v0", "GoalLunarLander-v0")
FIGURE7_ENVS = ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLander-v0")
POINT_MAZE_DATASETS = ("pointmaze-medium-navigate-v0", "pointmaze-large-navigate-v0", "pointmaze-medium-stitch-v0")
OGBENCH_DATASETS = (*POINT_MAZE_DATASETS, "cube-single-play-v0")  # benchmarks.offline.ogbench_offline.DATASETS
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
# The online candidates for the defaults (benchmarks/paper/figure3.py's screen_* rows)
SCREEN_ONLINE = (
    "screen_gcsl",
    "screen_gcsl_sampled",
    "screen_wgcsl",
    "screen_wgcsl_sampled",
    "screen_gcsl_5bins",
    "screen_wgcsl_5bins",
    "screen_gcsl_5bins_future",
    "screen_gcsl_9bins",
    "screen_gcsl_9bins_future",
    "screen_gcsl_ema",
    "screen_gcsl_discount",
)


# docs/ogbench.md's variants besides the offline defaults (evaluated at 10k, 25k and 50k; the others in the suite's
# curve runs)
OGBENCH_TABLE_VARIANTS = ("gcsl-paper", "gaussian-512", "time-varying", "time-varying-5bins", "relabel-discount", "wgcsl")


def _ogbench_curve_runs(
    variant: str, *extra: str, seeds: Sequence[str] = ("0", "1", "2"), datasets: Sequence[str] = OGBENCH_DATASETS
) -> tuple[Command, ...]:
    """:return: a variant's OGBench runs, one per seed and dataset, evaluated every 10,000 steps after 20,000"""
    evaluations = ("--eval-at", "10000", "20000", "25000", "30000", "40000")
    return tuple(
        ("ogbench_offline", "--datasets", dataset, "--seeds", seed, "--variants", variant, *evaluations, *extra)
        for seed in seeds
        for dataset in datasets
    )


def _screen_offline(datasets: Sequence[str], seed: str, variants: Sequence[str], extra: Sequence[str] = ()) -> Command:
    """:return: the recipe screen's OGBench command: 25,000 gradient steps, evaluated at 10,000 and at the end"""
    return (
        "ogbench_offline",
        "--datasets",
        *datasets,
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
        *extra,
    )


def _screen_runs() -> tuple[Command, ...]:
    """:return: the recipe screen's runs: OGBench and FetchReach-v4 offline, then the online tasks, 2 seeds each"""
    offline_variants = (
        "time-varying",
        "time-varying-5bins-future",
        "time-varying-9bins",
        "time-varying-9bins-future",
        "time-invariant-5bins",
        "time-varying-5bins",
    )
    runs = [
        _screen_offline(("pointmaze-medium-navigate-v0", "pointmaze-medium-stitch-v0"), seed, variants, batch)
        for seed in ("0", "1")
        for variants, batch in (
            (offline_variants, ()),
            (("ogbench-gcbc",), ("--batch-size", "1024")),
            (("wgcsl-5bins",), ()),
        )
    ]
    # A diagnosis, one seed: do horizons longer than the data's 200-step episodes cause stitch's failures?
    runs.append(_screen_offline(("pointmaze-medium-stitch-v0",), "0", ("time-varying-9bins-future-h200",)))
    runs += [
        (
            "offline",
            "--envs",
            "FetchReach-v4",
            "--kinds",
            "expert",
            "--episodes",
            "200",
            "--gradient-steps",
            "20000",
            "--eval-freq",
            "5000",
            "--seeds",
            seed,
            "--no-online",
            "--variant",
            variant,
            "--output",
            "benchmarks/results/screen_offline_fetchreach.csv",
        )
        for seed in ("0", "1")
        for variant in ("zoo", "5bins", "gaussian", "9bins")
    ]
    runs += [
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
    ]
    return tuple(runs)


# The online finalists for the defaults (figure3's rows): no weights, WGCSL's weights, discounted relabeling
RECIPE_FINALISTS = ("screen_gcsl", "screen_wgcsl", "screen_gcsl_discount_auto")
# The full online suite's 50-step tasks: (budget, evaluation frequency, envs). Its point mazes are the robotics suite's
# rows (robotics.csv: WGCSL's weights with half the updates, which GCSL's defaults train there, without the weights,
# and TD3 + SB3 HER)
RECIPE_ONLINE = (
    ("100000", "10000", ("GoalFourRooms-v0", "GoalPusher-v0", "GoalLunarLanderContinuous-v0")),
    ("20000", "5000", ("FetchReach-v4",)),
)


def _recipe_runs() -> tuple[Command, ...]:
    """
    :return: the full suite's online runs on its 50-step tasks: each finalist, 3 seeds (one command per seed and
        budget); FetchPush-v4 at 1e6, one seed, with the defaults and WGCSL's weights. The point mazes' runs are the
        robotics suite's; the offline suite's are the ogbench suite's and recipe-screen's (FetchReach-v4 offline).
    """

    def figure3(algos: Sequence[str], seed: int, timesteps: str, eval_freq: str, envs: Sequence[str]) -> Command:
        return (
            "figure3", "--seeds", "1", "--first-seed", str(seed), "--timesteps", timesteps, "--eval-freq", eval_freq,
            "--algos", *algos, "--envs", *envs, "--jobs", "1", "--log-folder", "logs/recipe",
            "--output", "benchmarks/results/recipe_online.csv",
        )  # fmt: skip

    runs = [figure3(RECIPE_FINALISTS, seed, *budget) for seed in range(3) for budget in RECIPE_ONLINE]
    runs.append(figure3(("screen_gcsl", "screen_wgcsl"), 0, "1000000", "50000", ("FetchPush-v4",)))
    return tuple(runs)


def _hierarchical_runs() -> tuple[Command, ...]:
    """
    :return: HGCSL (its mixture and grid high levels) and the offline defaults on the long-horizon datasets, 3 seeds;
        on large-navigate, HGCSL's k, the landmarks and the mixture without the horizon input; the subgoal
        diagnostics of each
    """
    evaluations = ("--eval-at", "10000", "20000", "25000", "30000", "40000")
    datasets = ("pointmaze-large-navigate-v0", "pointmaze-giant-navigate-v0", "pointmaze-medium-stitch-v0")
    main, ablations = ("hgcsl", "hgcsl-grid"), ("hgcsl-k10", "hgcsl-k50", "hgcsl-landmarks", "hgcsl-time-invariant")
    train = ("ogbench_offline", "--datasets")
    runs: list[Command] = [
        (*train, *datasets, "--variants", *main, "time-varying-9bins-future-ema", "--seeds", seed, *evaluations)
        for seed in ("0", "1", "2")
    ]
    runs.append((*train, datasets[0], "--variants", *ablations, "--seeds", "0", *evaluations))
    # Where the subgoals go and how often the low level reaches them (reads the runs' 50,000-step checkpoints)
    diagnose = ("subgoal_diagnostics", "--datasets")
    runs.append((*diagnose, *datasets, "--variants", *main, "--seeds", "0", "1", "2"))
    runs.append((*diagnose, datasets[0], "--variants", *ablations))
    return tuple(runs)


def checkpoints(run_folder: str, *steps: int, state: str = "run_state/") -> tuple[str, ...]:
    """
    :param run_folder: a run's log folder
    :param steps: the checkpoints' steps
    :param state: the folder of the checkpoints' folder inside ``run_folder`` (``resumable_train``'s, or none)
    :return: the paths of that run's checkpoints
    """
    return tuple(f"{run_folder}/{state}checkpoints/rl_model_{step}_steps.zip" for step in steps)


def figure3_run(algo: str, env: str, seed: int = 0, timesteps: int = 200_000, folder: str = "logs/figure3") -> str:
    """:return: the log folder of one of figure3's runs (its naming: ``ALGO_ENV_seedS_nTIMESTEPS``)"""
    return f"{folder}/{algo}_{env}_seed{seed}_n{timesteps}"


def success_by_goal(env: str, algo: str, checkpoint: tuple[str, ...], sampled: bool = False) -> Command:
    """:return: the ``success_by_goal`` command of 200 episodes on checkpoints of seed 0"""
    return (
        "success_by_goal",
        "--env",
        env,
        "--algo",
        algo,
        "--seed",
        "0",
        "--episodes",
        "200",
        *(("--sampled",) if sampled else ()),
        *checkpoint,
    )


def action_saturation(env: str, run_folder: str, steps: tuple[int, ...], seed: int = 0, state: str = "run_state/") -> Command:
    """:return: the ``action_saturation`` command of TD3 checkpoints"""
    return (
        "action_saturation",
        "--algo",
        "td3",
        "--env",
        env,
        "--seed",
        str(seed),
        *checkpoints(run_folder, *steps, state=state),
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
        tables=(("plot_figure3", "--budgets", "15000", "--results", "docs/notes/figure3_small_budget.md"),),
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
        runs=(
            # The variants of docs/ogbench.md's table besides the offline defaults, evaluated at 10k, 25k and 50k
            ("ogbench_offline", "--seeds", "0", "1", "2", "--jobs", "2", "--variants", *OGBENCH_TABLE_VARIANTS),
            # OGBench's GCBC at the suite's budget and batch; on medium-navigate, seed 0, 4x the steps
            *_ogbench_curve_runs("ogbench-gcbc"),
            (
                "ogbench_offline",
                "--datasets",
                "pointmaze-medium-navigate-v0",
                "--seeds",
                "0",
                "--variants",
                "ogbench-gcbc",
                "--gradient-steps",
                "200000",
                "--eval-at",
                "50000",
                "100000",
                "150000",
                "--precise-from",
                "50000",
                "--output",
                "benchmarks/results/ogbench_long.csv",
            ),
            # The offline defaults' configuration with a constant learning rate and with the rate decaying linearly
            # to 0 (every evaluation from 25,000 steps on with 50 episodes per task, as for the next ones)
            *_ogbench_curve_runs("time-varying-9bins-future-ema"),
            *_ogbench_curve_runs("time-varying-9bins-future-ema-decay", "--precise-from", "25000"),
            # The constant rate's checkpoints acting with the categorical's expected action (the same training)
            *_ogbench_curve_runs(
                "time-varying-9bins-future-ema-mean", "--precise-from", "25000", seeds=("0", "1"), datasets=POINT_MAZE_DATASETS
            ),
            # The constant rate's training acting with a moving average over 5,000 steps (the same training): on
            # medium-navigate, and on the seed that fell most on the other point mazes
            *_ogbench_curve_runs(
                "time-varying-9bins-future-ema9998", "--precise-from", "25000", datasets=POINT_MAZE_DATASETS[:1]
            ),
            *_ogbench_curve_runs(
                "time-varying-9bins-future-ema9998", "--precise-from", "25000", seeds=("1",), datasets=POINT_MAZE_DATASETS[1:]
            ),
            # docs/ogbench.md's snippet: its 100 episodes and 5,000 steps, the offline and the online defaults
            (
                "ogbench_offline",
                "--datasets",
                "pointmaze-medium-navigate-v0",
                "--variants",
                "time-varying-9bins-future-ema",
                "time-varying",
                "--dataset-episodes",
                "100",
                "--gradient-steps",
                "5000",
                "--eval-at",
                "2500",
                "--eval-episodes",
                "10",
                "--seeds",
                "0",
                "1",
                "2",
                "--output",
                "benchmarks/results/ogbench_snippet.csv",
            ),
        ),
        tables=(("plot_ogbench",),),
    ),
    "robotics": Suite(
        "Online GCSL, its candidate fixes and WGCSL against TD3 + SB3 HER and SAC + SB3 HER on gymnasium-robotics "
        "(docs/robotics.md)",
        runs=_robotics_runs(),
        tables=(("plot_robotics",),),
    ),
    "recipe-screen": Suite(
        "Which configuration should be the default: candidates on the short suite (offline: OGBench at 25,000 gradient "
        "steps, FetchReach-v4 from 200 scripted-controller episodes at 20,000; "
        "online: PointMaze_UMaze-v3 and GoalPusher-v0 at 5e4, FetchReach-v4 at 2e4), 2 seeds",
        runs=_screen_runs(),
        tables=(("plot_recipe",),),
    ),
    "recipe": Suite(
        "The defaults' finalists on the full online suite's 50-step tasks (the paper's tasks at 1e5, FetchReach-v4 at "
        "2e4), 3 seeds, FetchPush-v4 at 1e6 (docs/recipe.md); the point mazes are the robotics suite's runs, the "
        "offline suite is the ogbench suite's",
        runs=_recipe_runs(),
        tables=(("plot_recipe",),),
    ),
    "hierarchical": Suite(
        "HGCSL (a mixture or grid high level) against the offline defaults on OGBench's long-horizon datasets (large "
        "and giant navigate, medium stitch), 50,000 gradient steps, 3 seeds; subgoals 10 and 50 steps ahead, landmarks "
        "and no horizon input on large-navigate (docs/hierarchical.md)",
        runs=_hierarchical_runs(),
        tables=(("plot_hierarchical",),),
    ),
    "offline-collapse": Suite(
        "Why offline success falls between checkpoints: the 5-bin time-varying policy, and 9 bins with state-then-future "
        "goals, on pointmaze-medium-navigate-v0, evaluated every 5,000 of 25,000 gradient steps, with the trained "
        "weights and with their moving average (ema_decay=0.999; the same training), and (5 bins) with sampled "
        "actions, 2 seeds (docs/notes/offline_collapse.md)",
        runs=tuple(
            (
                "ogbench_offline",
                "--datasets",
                "pointmaze-medium-navigate-v0",
                "--variants",
                *variants,
                "--gradient-steps",
                "25000",
                "--eval-at",
                "5000",
                "10000",
                "15000",
                "20000",
                "--seeds",
                seed,
                "--log-dir",
                "logs/ogbench-collapse",
                "--output",
                "benchmarks/results/collapse_offline.csv",
            )
            for seed in ("0", "1")
            for variants in (
                ("time-varying-5bins", "time-varying-5bins-ema", "time-varying-5bins-sampled"),
                ("time-varying-9bins-future", "time-varying-9bins-future-ema"),
            )
        ),
        tables=(("plot_recipe",),),
    ),
    "offline-fall": Suite(
        "Is the offline fall after 25,000 steps evaluation noise: the ogbench suite's offline-defaults runs with a "
        "constant learning rate, their checkpoints at 25,000, 30,000 and 40,000 steps evaluated again with 50 episodes "
        "per task, as the last step and the decaying rate's runs are, on the point mazes; and is it overfitting: the "
        "likelihood of seen and held-out episodes at each checkpoint of the runs that fell most and of GCBC's long run "
        "(run the ogbench suite first: these read its checkpoints in logs/ogbench; docs/recipe.md, "
        "docs/notes/offline_collapse.md)",
        runs=(
            *(
                (
                    "ogbench_offline",
                    "--datasets",
                    dataset,
                    "--variants",
                    "time-varying-9bins-future-ema",
                    "--seeds",
                    seed,
                    "--gradient-steps",
                    "40000",
                    "--eval-at",
                    "25000",
                    "30000",
                    "--eval-episodes",
                    "50",
                    "--curve-episodes",
                    "50",
                    "--output",
                    "benchmarks/results/collapse_eval.csv",
                )
                for seed in ("0", "1", "2")
                for dataset in POINT_MAZE_DATASETS
            ),
            *(
                ("likelihood_diagnostics", "--datasets", dataset, "--variants", variant, "--seeds", seed, *episodes)
                for dataset, variant, seed, episodes in (
                    ("pointmaze-medium-navigate-v0", "time-varying-9bins-future-ema9998", "2", ()),
                    ("pointmaze-large-navigate-v0", "time-varying-9bins-future-ema9998", "1", ()),
                    ("pointmaze-medium-stitch-v0", "time-varying-9bins-future-ema9998", "1", ("--dataset-episodes", "5000")),
                    ("pointmaze-medium-navigate-v0", "ogbench-gcbc", "0", ()),
                )
            ),
        ),
        tables=(("plot_recipe",),),
    ),
    "references": Suite(
        "Policies that learn nothing (uniform random, the zero action) under the paper's protocol (docs/RESULTS.md)",
        runs=(("reference_policies",),),
    ),
    "time-to-success": Suite(
        "Wall-clock and CPU time of GCSL and TD3 + SB3 HER to 0.8 success (docs/RESULTS.md)",
        runs=(("time_to_success", "--envs", "GoalFourRooms-v0", "FetchReach-v4", "--seeds", "3", "--eval-freq", "1000"),),
    ),
    "figure4": Suite(
        "The paper's Figure 4: GCSL against TD3-HER (paper) from images, 3 seeds (docs/images.md; not run: about a "
        "thousand CPU-hours per seed on a CPU)",
        runs=(("figure4", "--seeds", "0", "1", "2", "--jobs", "2"),),
        tables=(("plot_figure4",),),
    ),
    "diagnostics": Suite(
        "Why the paper-budget runs end where they do: success by kind of goal, saturated TD3 actions, final success with "
        "intervals, the Lunar Landers' reachable goals (docs/notes/figure3_*.md, figure6_demonstrations.md, "
        "authors_code.md); reads the checkpoints of the figure3, ablations and figure6 suites, so run those first",
        runs=(
            success_by_goal(
                "GoalFourRooms-v0", "gcsl", checkpoints(figure3_run("gcsl", "GoalFourRooms-v0"), 200_000), sampled=True
            ),
            success_by_goal(
                "GoalLunarLanderContinuous-v0",
                "gcsl",
                checkpoints(figure3_run("gcsl", "GoalLunarLanderContinuous-v0"), 200_000),
            ),
            success_by_goal(
                "GoalLunarLander-v0", "gcsl", checkpoints(figure3_run("gcsl", "GoalLunarLander-v0"), 200_000), sampled=True
            ),
            success_by_goal(
                "GoalLunarLanderContinuous-v0",
                "td3",
                checkpoints(figure3_run("td3", "GoalLunarLanderContinuous-v0"), 50_000, 200_000),
            ),
            (
                "success_by_goal",
                "--episodes",
                "200",
                "--labels",
                "discount",
                "plain",
                "--",
                *checkpoints("logs/ablation/GoalFourRooms-v0/sampled,_relabel_discount_0.98/s0_n40000", 40_000, state=""),
                *checkpoints(figure3_run("gcsl", "GoalFourRooms-v0"), 40_000),
            ),
            action_saturation(
                "GoalLunarLanderContinuous-v0",
                figure3_run("td3", "GoalLunarLanderContinuous-v0"),
                (50_000, 100_000, 150_000, 200_000),
            ),
            action_saturation("GoalPusher-v0", figure3_run("td3", "GoalPusher-v0"), (70_000, 100_000, 200_000)),
            action_saturation(
                "GoalPusher-v0",
                figure3_run("td3", "GoalPusher-v0", seed=1),
                (10_000, 20_000, 40_000, 70_000, 100_000, 200_000),
                seed=1,
            ),
            action_saturation(
                "GoalPusher-v0", figure3_run("td3", "GoalPusher-v0", timesteps=1_000_000), (200_000, 500_000, 1_000_000)
            ),
            action_saturation("GoalPusher-v0", figure3_run("td3_sb3her", "GoalPusher-v0"), (70_000, 100_000, 200_000)),
            action_saturation(
                "GoalPusher-v0",
                "logs/figure6/td3_demos_s0_n100000_e10000_demos200_pretrain5000",
                tuple(range(10_000, 100_001, 10_000)),
                state="",
            ),
            action_saturation(
                "GoalPusher-v0", "logs/figure6/td3_s0_n100000_e10000", tuple(range(10_000, 100_001, 10_000)), state=""
            ),
            (
                "final_success",
                "--env",
                "GoalFourRooms-v0",
                "--budget",
                "200000",
                "--figure3",
                "gcsl",
                "td3",
                "--variants",
                "sampled, time-varying",
            ),
            (
                "final_success",
                "--env",
                "GoalFourRooms-v0",
                "--budget",
                "40000",
                "--variants",
                "sampled (paper's text)",
                "greedy (authors' code)",
                "sampled, authors' navigation speed (0.3 m/s)",
                "greedy, authors' navigation speed (0.3 m/s)",
            ),
            ("lunar_lander_reachability",),
        ),
    ),
    "pointmaze-diagnostics": Suite(
        "Why GCSL trails on PointMaze: success by kind of goal and the data collector's coverage (docs/notes/pointmaze.md); "
        "reads the robotics suite's checkpoints, so run it first",
        runs=(
            *(
                success_by_goal(
                    "PointMaze_UMaze-v3",
                    algo,
                    checkpoints(figure3_run(run, "PointMaze_UMaze-v3", timesteps=100_000, folder="logs/robotics"), 100_000),
                    sampled=algo == "gcsl",
                )
                for algo, run in (("gcsl", "gcsl"), ("wgcsl", "wgcsl"), ("td3", "td3_sb3her"))
            ),
            (
                "coverage",
                "--env",
                "PointMaze_UMaze-v3",
                "--seed",
                "0",
                "--episodes",
                "20",
                "--run",
                "gcsl",
                *checkpoints(
                    figure3_run("gcsl", "PointMaze_UMaze-v3", timesteps=100_000, folder="logs/robotics"),
                    10_000,
                    30_000,
                    50_000,
                    100_000,
                ),
                "--run",
                "td3",
                *checkpoints(
                    figure3_run("td3_sb3her", "PointMaze_UMaze-v3", timesteps=100_000, folder="logs/robotics"),
                    *tuple(range(10_000, 100_001, 10_000)),
                ),
            ),
        ),
    ),
    "baselines-diagnostics": Suite(
        "TRPO's batch size (docs/zoo.md, docs/notes/baselines.md)",
        runs=(
            (
                "trpo_batch_sweep",
                "--timesteps",
                "36864",
                "--n-steps",
                "1024",
                "2048",
                "4096",
                "--log-folder",
                "logs/trpo_sweep",
            ),
        ),
    ),
    "speed": Suite(
        "Throughput and memory of GCSL against SB3's TD3 + HerReplayBuffer (docs/benchmarks.md)",
        runs=(
            ("throughput",),
            ("memory",),
            ("horizon_cost",),
            ("image_throughput",),
            ("image_envs",),
            ("image_malloc",),
            ("soak",),
            ("zoo_hook_startup",),
        ),
        tables=(("plot_soak",),),
    ),
}


# The docs' tables that no suite's plot module writes (benchmarks/doc_tables.py): made after the suites' tables
DOC_TABLES: Command = ("doc_tables",)


def all_tables() -> tuple[Command, ...]:
    """:return: every suite's table commands, each once, in the order of the suites, then ``DOC_TABLES``"""
    return (*dict.fromkeys(table for suite in SUITES.values() for table in suite.tables), DOC_TABLES)
