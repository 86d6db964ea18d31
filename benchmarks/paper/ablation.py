"""
GCSL variants against the shipped settings: what the authors' code does differently, the paper's ablations, and
options beyond the paper. Each run trains GCSL with ``zoo_hyperparams/gcsl.yml``'s settings for the env (the
library defaults for envs it does not list) changed by one variant, saves a checkpoint every ``--eval-freq`` steps
and evaluates each with ``common.evaluate_model`` (``evaluate_goal_policy``, 50 greedy episodes on the goals of
``make_eval_env``, seeded 1000 + seed: the same goals for every checkpoint of a seed), as ``figure3.py`` does.

    python -m benchmarks ablation --env GoalFourRooms-v0 --seeds 3 --timesteps 40000 --variants "sampled (paper's text)" \
        "greedy (authors' code)"
    python -m benchmarks ablation --env GoalPusher-v0 --seeds 3 --timesteps 200000 --variants figure7
    python -m benchmarks ablation --list

``--variants figure7`` runs the paper's Figure 7: its GCSL and the four ablations of Appendix A.4 (inverse model,
on-policy, fixed data collection, time-varying policy with both horizon encodings); ``plot_ablation.py`` plots them.
The baseline, ``sampled (paper's text)``, is not trained again where ``figure3.py`` has trained it: a GCSL run of
``summary.csv`` whose settings are the baseline's (:func:`figure3_baseline`) is that run, and stands for it.

Resumable: a run trains through ``resumable_train.train_resumably`` in ``--state-dir`` (default ``logs/ablation``,
git-ignored): stopped at any point (SIGKILL included), the same command goes on from its last resume point (at most
``--eval-freq`` steps lost). Every finished run appends its rows to the CSV (default
``benchmarks/results/variants.csv``), and runs already there (same env, variant, seed and budget) are not redone.
``wall_seconds`` is the training time up to the checkpoint (all segments, evaluation excluded). Prints a table of
the last evaluation.
"""

import argparse
import inspect
from functools import partial
from pathlib import Path

import pandas as pd

from benchmarks.common import (
    REPO,
    RESULTS_DIR,
    evaluate_model,
    finished_runs,
    load_hyperparams,
    mean_std,
    read_json,
    register_envs,
    run_as_completed,
    warmup_overrides,
    write_csv,
    zoo_model_kwargs,
)
from benchmarks.resumable_train import checkpoint_path, train_resumably
from sb3_gcsl.common.validation import non_negative_int, positive_int

STATE_ROOT = REPO / "logs" / "ablation"
FIELDS = ("env", "variant", "seed", "timesteps", "eval_timesteps", "success_rate", "final_distance", "wall_seconds")

# name -> (keyword arguments of the algorithm, env keyword arguments), on top of gcsl.yml's entry for the env;
# policy_kwargs are merged into the file's. Every variant states how it collects data (exploration_alpha: 1 samples
# pi, as the paper's text says; inf takes its most likely action, as the authors' code does) and whether the policy
# is time-varying, so that a row means the same whatever the file's defaults. "algo" picks WGCSL instead of GCSL.
SAMPLED = {"exploration_alpha": 1.0}
GREEDY = {"exploration_alpha": float("inf")}
TIME_INVARIANT = {"horizon_conditioned": False}
TIME_VARYING = {"horizon_conditioned": True}
# Uniformly random actions for every step of any budget below this
FIXED_DATA_STEPS = 10**9
VARIANTS: dict[str, tuple[dict, dict]] = {
    "sampled (paper's text)": ({**SAMPLED, "policy_kwargs": TIME_INVARIANT}, {}),
    "greedy (authors' code)": ({**GREEDY, "policy_kwargs": TIME_INVARIANT}, {}),
    "sampled, alpha 0.5": ({"exploration_alpha": 0.5, "policy_kwargs": TIME_INVARIANT}, {}),
    "sampled, epsilon 0.2": ({**SAMPLED, "exploration_epsilon": 0.2, "policy_kwargs": TIME_INVARIANT}, {}),
    "greedy, epsilon 0.1": ({**GREEDY, "exploration_epsilon": 0.1, "policy_kwargs": TIME_INVARIANT}, {}),
    "sampled, 5 bins": ({**SAMPLED, "policy_kwargs": {**TIME_INVARIANT, "n_bins": 5}}, {}),
    "sampled, authors' navigation speed (0.3 m/s)": ({**SAMPLED, "policy_kwargs": TIME_INVARIANT}, {"max_speed": 0.3}),
    "greedy, authors' navigation speed (0.3 m/s)": ({**GREEDY, "policy_kwargs": TIME_INVARIANT}, {"max_speed": 0.3}),
    "sampled, relabel discount 0.98": (
        {**SAMPLED, "policy_kwargs": TIME_INVARIANT, "replay_buffer_kwargs": {"relabel_discount": 0.98}},
        {},
    ),
    "sampled, time-varying": ({**SAMPLED, "policy_kwargs": TIME_VARYING}, {}),
    "greedy, time-varying": ({**GREEDY, "policy_kwargs": TIME_VARYING}, {}),
    "sampled, time-varying, thermometer horizon (authors' encoding)": (
        {**SAMPLED, "policy_kwargs": {**TIME_VARYING, "horizon_encoding": "thermometer"}},
        {},
    ),
    "WGCSL, sampled": ({"algo": "wgcsl", **SAMPLED, "policy_kwargs": TIME_INVARIANT}, {}),
    # The paper's ablations (Section 5.3, Appendix A.4, Figure 7), each against "sampled (paper's text)"
    "inverse model (h = 1)": (
        {**SAMPLED, "policy_kwargs": TIME_INVARIANT, "replay_buffer_kwargs": {"max_relabel_horizon": 1}},
        {},
    ),
    "on-policy (latest 10,000 transitions)": ({**SAMPLED, "policy_kwargs": TIME_INVARIANT, "buffer_size": 10_000}, {}),
    "fixed data collection (uniform random actions)": (
        {"random_exploration_steps": FIXED_DATA_STEPS, "policy_kwargs": TIME_INVARIANT},
        {},
    ),
}
# The paper's Figure 7: the baseline and its four ablations (the time-varying policy in both horizon encodings)
BASELINE = "sampled (paper's text)"
FIGURE7_VARIANTS = (
    BASELINE,
    "inverse model (h = 1)",
    "on-policy (latest 10,000 transitions)",
    "fixed data collection (uniform random actions)",
    "sampled, time-varying",
    "sampled, time-varying, thermometer horizon (authors' encoding)",
)


def variant_settings(env_id: str, variant: str) -> dict:
    """
    :param env_id: env id
    :param variant: key of ``VARIANTS``
    :return: the keyword arguments of the variant's algorithm: ``gcsl.yml``'s entry for the env changed by the variant
        (``policy_kwargs`` merged), with ``algo`` (``gcsl`` or ``wgcsl``)
    """
    changes, _ = VARIANTS[variant]
    file_settings = zoo_model_kwargs("gcsl", env_id)
    settings = {"algo": "gcsl", **file_settings, **changes}
    settings["policy_kwargs"] = {**file_settings.get("policy_kwargs", {}), **changes.get("policy_kwargs", {})}
    return settings


def is_baseline_entry(env_id: str) -> bool:
    """
    Whether ``gcsl.yml``'s entry for the env trains the baseline variant as it stands: every setting the variant
    states is the entry's, or GCSL's default where the entry leaves it out (``policy_kwargs``: the entry's only).

    :param env_id: env id
    :return: True if training with the entry is training ``BASELINE``
    """
    from sb3_gcsl import GCSL

    changes, env_kwargs = VARIANTS[BASELINE]
    defaults = {name: parameter.default for name, parameter in inspect.signature(GCSL).parameters.items()}
    settings = {**defaults, **zoo_model_kwargs("gcsl", env_id)}
    policy_kwargs = settings.get("policy_kwargs") or {}
    return (
        not env_kwargs
        and all(settings.get(name) == value for name, value in changes.items() if name != "policy_kwargs")
        and all(policy_kwargs.get(name) == value for name, value in changes["policy_kwargs"].items())
    )


def figure3_baseline(summary_path: Path) -> pd.DataFrame:
    """
    ``figure3.py``'s GCSL runs that are runs of the baseline variant, as rows of ``variants.csv``: the env's
    ``gcsl.yml`` entry is the baseline (:func:`is_baseline_entry`) and the run's budget kept the entry's warm-up
    (``common.warmup_overrides`` empty), so the zoo trained exactly the baseline's settings; ``figure3.py`` evaluates
    with the same protocol on the same goals (``common.evaluate_model``, ``make_eval_env`` seeded 1000 + seed).

    :param summary_path: ``figure3.py``'s ``summary.csv`` (missing: no rows)
    :return: the rows, ``variant`` = ``BASELINE``, with ``FIELDS`` as columns
    """
    if not summary_path.is_file():
        return pd.DataFrame(columns=FIELDS)
    summary = pd.read_csv(summary_path)
    summary = summary[summary["algo"] == "gcsl"]
    hyperparams = load_hyperparams("gcsl")
    baseline_envs = {env_id for env_id in summary["env"].unique() if is_baseline_entry(env_id)}
    keep = [
        env_id in baseline_envs and not warmup_overrides(hyperparams[env_id], int(budget))
        for env_id, budget in zip(summary["env"], summary["budget"], strict=True)
    ]
    runs = summary[keep].rename(columns={"timesteps": "eval_timesteps", "budget": "timesteps"})
    return runs.assign(variant=BASELINE)[list(FIELDS)].reset_index(drop=True)


def run(env_id: str, variant: str, seed: int, timesteps: int, eval_freq: int, state_root: Path = STATE_ROOT) -> list[dict]:
    """
    Train one GCSL run (resumably: ``resumable_train.train_resumably``), then evaluate its checkpoint of every multiple
    of ``eval_freq`` steps with ``common.evaluate_model`` (the same goals for every checkpoint of a seed).

    :param env_id: env id
    :param variant: key of ``VARIANTS``
    :param seed: training seed (evaluation env: ``make_eval_env``, seeded with ``EVAL_SEED_OFFSET`` + seed)
    :param timesteps: env steps
    :param eval_freq: env steps between evaluations
    :param state_root: folder of the runs' checkpoints and resume points
    :return: one row per evaluation
    """
    import torch as th

    from sb3_gcsl import GCSL, WGCSL
    from sb3_gcsl.envs.wrappers import make_goal_env

    th.set_num_threads(1)
    register_envs(env_id)
    _, env_kwargs = VARIANTS[variant]
    settings = variant_settings(env_id, variant)
    algo = {"gcsl": GCSL, "wgcsl": WGCSL}[settings.pop("algo")]
    state_dir = state_root / env_id / variant.replace(" ", "_") / f"s{seed}_n{timesteps}"
    train_resumably(
        state_dir,
        timesteps,
        eval_freq,
        seed,
        make_model=lambda: algo("MultiInputPolicy", make_goal_env(env_id, **env_kwargs), seed=seed, **settings),
        load_model=lambda path: algo.load(path, env=make_goal_env(env_id, **env_kwargs)),
    )
    rows = []
    for step in range(eval_freq, timesteps + 1, eval_freq):
        path = checkpoint_path(state_dir, step)
        result = evaluate_model(algo.load(path, device="cpu"), env_id, seed, **env_kwargs)
        rows.append(
            dict(
                env=env_id,
                variant=variant,
                seed=seed,
                timesteps=timesteps,
                eval_timesteps=step,
                success_rate=result["success_rate"],
                final_distance=round(result["final_distance"], 4),
                wall_seconds=round(read_json(path.with_suffix(".json"))["wall_seconds"], 1),
            )
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="GoalFourRooms-v0")
    parser.add_argument(
        "--seeds", type=non_negative_int, default=3, help="number of seeds: FIRST_SEED, ..., FIRST_SEED + N - 1"
    )
    parser.add_argument("--first-seed", type=non_negative_int, default=0)
    parser.add_argument("--timesteps", type=positive_int, default=50_000)
    parser.add_argument("--eval-freq", type=positive_int, default=10_000)
    parser.add_argument("--jobs", type=positive_int, default=2)
    parser.add_argument(
        "--variants", nargs="+", default=["greedy (authors' code)"], choices=[*VARIANTS, "figure7"], metavar="VARIANT"
    )
    parser.add_argument("--output", default=str(RESULTS_DIR / "variants.csv"))
    parser.add_argument("--state-dir", type=Path, default=STATE_ROOT, help="the runs' checkpoints and resume points")
    parser.add_argument(
        "--figure3-summary",
        type=Path,
        default=RESULTS_DIR / "summary.csv",
        help=f"figure3.py's results: its GCSL runs of the baseline's settings stand for {BASELINE!r}",
    )
    parser.add_argument("--list", action="store_true", help="print the variants and exit")
    args = parser.parse_args()
    if args.list:
        for name, (changes, env_kwargs) in VARIANTS.items():
            print(f"{name}: GCSL {changes}, env {env_kwargs}")
        return

    variants = [name for variant in args.variants for name in (FIGURE7_VARIANTS if variant == "figure7" else [variant])]
    key = ["env", "variant", "seed", "timesteps"]
    from_figure3 = figure3_baseline(args.figure3_summary)
    finished = finished_runs(args.output, key) | set(from_figure3[key].itertuples(index=False, name=None))
    jobs = [
        (args.env, variant, seed, args.timesteps, args.eval_freq)
        for seed in range(args.first_seed, args.first_seed + args.seeds)
        for variant in variants
        if (args.env, variant, seed, args.timesteps) not in finished
    ]
    for rows in run_as_completed(partial(run, state_root=args.state_dir), jobs, args.jobs):
        write_csv(rows, args.output, FIELDS, append=True)
        print(f"{rows[-1]['variant']} seed {rows[-1]['seed']}: {rows[-1]['success_rate']:.2f}", flush=True)

    trained = pd.read_csv(args.output) if Path(args.output).is_file() else pd.DataFrame(columns=FIELDS)
    results = pd.concat([trained, from_figure3])
    results = results[(results["env"] == args.env) & (results["timesteps"] == args.timesteps)]
    results = results.sort_values("eval_timesteps", kind="stable")
    print("| variant | step | success (mean ± std over seeds) | final distance | seeds |")
    print("| --- | --- | --- | --- | --- |")
    for (variant, step), group in results.groupby(["variant", "eval_timesteps"], sort=False):
        success, distance = mean_std(group["success_rate"]), mean_std(group["final_distance"], 3)
        print(f"| {variant} | {step} | {success} | {distance} | {len(group)} |")


if __name__ == "__main__":
    main()
