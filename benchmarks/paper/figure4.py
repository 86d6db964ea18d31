"""
The paper's Figure 4 (Section 5.2): GCSL against TD3-HER with the same image encoder, learning to reach goals from
84x84x3 images (observation, achieved goal and goal images; ``docs/images.md``).

The rows (``--methods``):

- ``gcsl``: ``GCSL("MultiInputPolicy", env)`` with ``zoo_hyperparams/gcsl.yml``'s entry of the state task (the paper's
  time-invariant policy, [400, 300] ReLU MLP over 3 bins per action dimension, Adam 5e-4, batch 256, one gradient
  step per env step after each episode, 10,000 uniformly random steps, training from step 1,000, then actions sampled
  from the policy); its features extractor on images is ``GoalImageExtractor`` (the paper's 3-layer conv encoder,
  shared by the three images), its replay buffer stores each image once;
- ``td3``: "TD3-HER (paper)", SB3's ``TD3`` with ``zoo_hyperparams/td3.yml``'s entry (the paper's relabeling and
  reward, ``sb3_gcsl.baselines.PaperHerReplayBuffer``, which needs no ``compute_reward``: the image envs have none;
  lr 1e-3, gamma 0.98, normal action noise 0.2, batch 256, one gradient step per env step) and
  ``policy_kwargs=dict(features_extractor_class=GoalImageExtractor, net_arch=[400, 300])``: the same encoder (one per
  actor and critic, SB3's default for TD3) and MLP.

Envs (``--envs``): ``GoalFourRoomsImage-v0``, ``GoalPusherImage-v0`` and ``GoalLunarLanderContinuousImage-v0`` for
both methods: TD3 needs continuous actions, so both run the continuous Lunar Lander (GCSL discretises it into 3 x 3
bins). ``GoalLunarLanderImage-v0`` (4 discrete actions) can be added for GCSL; TD3 is skipped there.

Replay buffers: ``gcsl.yml``'s and ``td3.yml``'s 1e6 transitions do not fit in memory with images. GCSL keeps
``--gcsl-buffer-size`` transitions (default 200,000: about 21.6 kB each, one image per transition, 4.3 GB when full,
i.e. every step of a 2e5 run), TD3 ``--td3-buffer-size`` (default 30,000: HER buffers store six images per transition,
127 kB, 3.8 GB when full; the last 600 episodes). Both are capped at the run's budget.

Evaluation: a checkpoint every ``--eval-freq`` env steps (default 10,000, as the paper's curves) and at the end when
the budget is not a multiple of it, each evaluated after the run with the paper's protocol (``common.evaluate_model``:
``--eval-episodes`` greedy episodes, default 50, success and distance at the last step, the same goals for both methods
and every checkpoint of a seed): ``train_seconds`` (wall-clock) and ``train_cpu_seconds`` (CPU time of the process;
with one thread, the wall-clock time on an otherwise idle core) are the training time up to the checkpoint.

Budgets: the paper's are 2e5 env steps for navigation and Lunar Lander and 1e6 for pushing, the default (each env's
``n_timesteps`` in ``gcsl.yml``). ``--timesteps N`` runs every env for N steps, and scales the warm-up settings as
``figure3.py`` does (``common.warmup_overrides``: ``random_exploration_steps <= N // 10``, ``learning_starts <= N //
20``), with ``learning_starts`` at least one episode (50 steps: a HER buffer cannot sample before an episode ends).

Resumable: a run trains through ``resumable_train.train_resumably`` in ``--state-dir`` (default ``logs/figure4``,
git-ignored), so a stopped command goes on from its last resume point (every ``--eval-freq`` steps; a TD3 resume point
holds its whole replay buffer); every finished run appends its rows to ``--output`` (default
``benchmarks/results/figure4.csv``) as soon as it ends, and runs already there (same env, method, seed and budget) are
not redone.
``--jobs`` runs at a time (one process and one torch thread each). Plot with ``benchmarks/paper/plot_figure4.py``.

Cost on the 2-core development machine (``benchmarks/speed/image_throughput.py`` at commit 3321aa4, one torch thread,
``benchmarks/results/image_throughput.csv``, ``docs/benchmarks.md`` section 3). Per unit of the process's CPU time,
which with one thread is the wall-clock time on an otherwise idle core and hardly grows with the machine's load: a
gradient step at batch 256 takes 1/1.43 = 0.70 s for GCSL and 1/0.498 = 2.01 s for TD3-HER; an env step 10 ms
(four rooms), 4.4 ms (pushing) or 10.7 ms (Lunar Lander), an action (``predict``) 2.6 ms. Both methods take one
gradient step per env step after ``learning_starts``, so a run of N steps costs (N - learning_starts) gradient steps,
N env steps and actions, and N / eval_freq evaluations of 50 x 50 env steps and actions (2,500 x 13 ms = 33 s on
four rooms and Lunar Lander, 18 s on pushing):

- N = 1e4 (``learning_starts`` scaled to 500, ``--eval-freq 1000``): GCSL 9,500 x 0.70 s = 6,650 s, plus 1e4 x 13 ms
  = 130 s of collection and 10 x 33 s = 330 s of evaluation: 2.0 h per run; TD3-HER 9,500 x 2.01 s = 19,100 s + 460 s
  = 5.4 h. Three envs x two methods: 3 x (2.0 + 5.4) = 22 CPU-hours per seed, 67 for 3 seeds (33 h of wall-clock time
  with ``--jobs 2`` on an otherwise idle 2-core machine; up to 2 x 3.8 GB of TD3 buffer when full).
- The paper's budgets (2e5, 1e6, 2e5; ``learning_starts`` 1,000, ``--eval-freq 10000``): GCSL 199,000 x 0.70 s =
  39 h (+ 0.9 h collection and evaluation) = 40 h per navigation or Lunar Lander run, 999,000 x 0.70 s = 194 h (+ 2 h)
  = 196 h for pushing; TD3-HER 199,000 x 2.01 s = 111 h (+ 0.9 h) = 112 h and 999,000 x 2.01 s = 558 h (+ 2 h) = 560
  h. Per seed 2 x 40 + 196 + 2 x 112 + 560 = 1,060 CPU-hours, 3,180 for 3 seeds: 66 days with ``--jobs 2`` here.
  Gradient steps are over 99% of it, so what would make Figure 4 affordable is a GPU (not measured here) or a smaller
  batch (at 64: 0.13 s per step for GCSL, 0.34 s for TD3-HER); it has not been run here.

``--batch-size`` and ``--net-arch`` shrink the networks' work for smoke tests (they are not part of a run's key in the
CSV: give such runs their own ``--output``). Smoke test (a few minutes), a short comparison, the paper's budgets, and
the plot::

    python -m benchmarks figure4 --timesteps 300 --eval-freq 150 --eval-episodes 2 --seeds 0 --batch-size 8 --net-arch 64 \\
        --output /tmp/figure4_smoke.csv
    python -m benchmarks figure4 --timesteps 10000 --eval-freq 1000 --seeds 0 1 2 --jobs 2
    python -m benchmarks figure4 --seeds 0 1 2 --jobs 2
    python -m benchmarks plot_figure4 [--csv benchmarks/results/figure4.csv] [--output docs/figures/figure4.png]
"""

import argparse
import os
from pathlib import Path
from typing import Any

from benchmarks.common import (
    EVAL_EPISODES,
    REPO,
    RESULTS_DIR,
    describe_machine,
    evaluate_model,
    finished_runs,
    load_hyperparams,
    mean_std,
    plan_summary,
    read_json,
    run_as_completed,
    write_csv,
    zoo_model_kwargs,
)
from benchmarks.resumable_train import checkpoint_path, train_resumably
from sb3_gcsl.common.validation import non_negative_int, positive_int

# Image env -> the state task whose hyperparameter file entries (and budget) it uses
STATE_TASKS = {
    "GoalFourRoomsImage-v0": "GoalFourRooms-v0",
    "GoalPusherImage-v0": "GoalPusher-v0",
    "GoalLunarLanderContinuousImage-v0": "GoalLunarLanderContinuous-v0",
    "GoalLunarLanderImage-v0": "GoalLunarLander-v0",
}
ENVS = ("GoalFourRoomsImage-v0", "GoalPusherImage-v0", "GoalLunarLanderContinuousImage-v0")
METHODS = ("gcsl", "td3")
# Envs with discrete actions, which TD3 cannot take
DISCRETE_ENVS = ("GoalLunarLanderImage-v0",)
# Steps per episode of every image env
HORIZON = 50
GCSL_BUFFER_SIZE = 200_000
TD3_BUFFER_SIZE = 30_000
NET_ARCH = [400, 300]
STATE_ROOT = REPO / "logs" / "figure4"
FIELDS = (
    "env", "method", "seed", "timesteps", "eval_timesteps", "success_rate", "final_distance", "train_seconds",
    "train_cpu_seconds",
)  # fmt: skip


def paper_budget(env_id: str) -> int:
    """:return: the paper's env steps for an image env (``n_timesteps`` of its state task in ``gcsl.yml``)"""
    return int(load_hyperparams("gcsl")[STATE_TASKS[env_id]]["n_timesteps"])


def make_model(
    env_id: str,
    method: str,
    seed: int,
    timesteps: int,
    buffer_size: int | None = None,
    net_arch: list[int] | None = None,
    batch_size: int | None = None,
) -> Any:
    """
    Build one method's model for an image env (see the module docstring).

    :param env_id: an image env id (a key of ``STATE_TASKS``)
    :param method: ``gcsl`` or ``td3``
    :param seed: training seed
    :param timesteps: the run's budget (caps the buffer and scales the warm-up settings)
    :param buffer_size: replay capacity in transitions (default ``GCSL_BUFFER_SIZE`` or ``TD3_BUFFER_SIZE``)
    :param net_arch: hidden layers of the MLPs (default the paper's [400, 300]; small ones for tests)
    :param batch_size: minibatch size (default the hyperparameter file's, 256)
    :return: the GCSL or TD3 model, on the CPU
    """
    from stable_baselines3 import TD3

    import sb3_gcsl.envs  # noqa: F401  (registers the image envs)
    from sb3_gcsl import GCSL
    from sb3_gcsl.common.torch_layers import GoalImageExtractor
    from sb3_gcsl.envs.wrappers import make_goal_env

    if method == "td3" and env_id in DISCRETE_ENVS:
        raise ValueError(f"TD3 needs continuous actions; {env_id} has discrete ones")
    env = make_goal_env(env_id)
    state_task = STATE_TASKS[env_id]
    if method == "gcsl":
        kwargs = zoo_model_kwargs("gcsl", state_task, timesteps)
        default_buffer, algo = GCSL_BUFFER_SIZE, GCSL
    elif method == "td3":
        kwargs = zoo_model_kwargs("td3", state_task, timesteps, action_dim=env.action_space.shape[0])
        # The same encoder as GCSL's policy, which leaves out achieved_goal (the observation image itself)
        kwargs["policy_kwargs"] = {
            **kwargs.get("policy_kwargs", {}),
            "features_extractor_class": GoalImageExtractor,
            "features_extractor_kwargs": {"skip_keys": ("achieved_goal",)},
        }
        default_buffer, algo = TD3_BUFFER_SIZE, TD3
    else:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    kwargs["buffer_size"] = min(buffer_size or default_buffer, timesteps)
    # A HER buffer cannot sample before the end of the first episode (both methods alike, for the comparison)
    kwargs["learning_starts"] = max(kwargs["learning_starts"], HORIZON)
    if net_arch is not None:
        kwargs["policy_kwargs"] = {**kwargs["policy_kwargs"], "net_arch": list(net_arch)}
    if batch_size is not None:
        kwargs["batch_size"] = batch_size
    return algo("MultiInputPolicy", env, seed=seed, device="cpu", **kwargs)


def run(
    env_id: str,
    method: str,
    seed: int,
    timesteps: int,
    eval_freq: int,
    eval_episodes: int = EVAL_EPISODES,
    buffer_size: int | None = None,
    net_arch: list[int] | None = None,
    batch_size: int | None = None,
    state_root: Path = STATE_ROOT,
) -> list[dict[str, Any]]:
    """
    Train one method on one image env and seed, resumably (``resumable_train.train_resumably``: a checkpoint every
    ``eval_freq`` env steps and at the end), then evaluate each checkpoint.

    :param env_id: an image env id
    :param method: ``gcsl`` or ``td3``
    :param seed: training seed (evaluation env: ``common.make_eval_env``, seeded with 1000 + seed)
    :param timesteps: env steps
    :param eval_freq: env steps between evaluations
    :param eval_episodes: greedy episodes per evaluation (the paper: 50)
    :param buffer_size: see :func:`make_model`
    :param net_arch: see :func:`make_model`
    :param batch_size: see :func:`make_model`
    :param state_root: folder of the runs' checkpoints and resume points
    :return: one row per evaluation, with the columns ``FIELDS``
    """
    import torch as th
    from stable_baselines3 import TD3

    from sb3_gcsl import GCSL
    from sb3_gcsl.envs.wrappers import make_goal_env

    th.set_num_threads(1)
    algo = {"gcsl": GCSL, "td3": TD3}[method]
    state_dir = state_root / f"{method}_{env_id}_seed{seed}_n{timesteps}"
    train_resumably(
        state_dir,
        timesteps,
        eval_freq,
        seed,
        make_model=lambda: make_model(env_id, method, seed, timesteps, buffer_size, net_arch, batch_size),
        load_model=lambda path: algo.load(path, env=make_goal_env(env_id), device="cpu"),
    )
    rows = []
    for step in sorted({*range(eval_freq, timesteps + 1, eval_freq), timesteps}):
        path = checkpoint_path(state_dir, step)
        # buffer_size=1: evaluation needs no replay buffer (a HER buffer is built with the env)
        model = algo.load(path, env=make_goal_env(env_id), device="cpu", custom_objects={"buffer_size": 1})
        result = evaluate_model(model, env_id, seed, eval_episodes)
        times = read_json(path.with_suffix(".json"))
        rows.append(
            {
                "env": env_id,
                "method": method,
                "seed": seed,
                "timesteps": timesteps,
                "eval_timesteps": step,
                "success_rate": result["success_rate"],
                "final_distance": round(result["final_distance"], 4),
                "train_seconds": round(times["wall_seconds"], 1),
                "train_cpu_seconds": round(times["cpu_seconds"], 1),
            }
        )
        print(env_id, method, seed, step, f"success {result['success_rate']:.2f}", flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--envs", nargs="+", default=list(ENVS), choices=list(STATE_TASKS))
    parser.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0, 1, 2])
    parser.add_argument(
        "--timesteps", type=positive_int, help="env steps of every run (default: the paper's budget of each env)"
    )
    parser.add_argument("--eval-freq", type=positive_int, default=10_000, help="env steps between evaluations")
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES)
    parser.add_argument("--gcsl-buffer-size", type=positive_int, default=GCSL_BUFFER_SIZE, help="GCSL's replay capacity")
    parser.add_argument("--td3-buffer-size", type=positive_int, default=TD3_BUFFER_SIZE, help="TD3-HER's replay capacity")
    parser.add_argument("--batch-size", type=positive_int, help="minibatch size (default 256; smaller for smoke tests)")
    parser.add_argument(
        "--net-arch", nargs="+", type=positive_int, help="hidden layers (default 400 300; smaller for smoke tests)"
    )
    parser.add_argument("--jobs", type=positive_int, default=1, help="runs at a time (one process and thread each)")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "figure4.csv")
    parser.add_argument("--state-dir", type=Path, default=STATE_ROOT, help="the runs' checkpoints and resume points")
    parser.add_argument(
        "--keep-freed-memory",
        action="store_true",
        help="sb3_gcsl.common.memory.keep_freed_memory() for the runs (glibc; faster at batch 256, docs/images.md)",
    )
    args = parser.parse_args()
    # MuJoCo renders offscreen without a display; set before any process imports mujoco (the workers inherit it)
    os.environ.setdefault("MUJOCO_GL", "egl")
    if args.keep_freed_memory:
        from sb3_gcsl.common.memory import keep_freed_memory

        keep_freed_memory()  # before the pool: the workers are forked from this process and keep the setting

    import pandas as pd

    finished = finished_runs(args.output, ("env", "method", "seed", "timesteps"))
    buffer_sizes = {"gcsl": args.gcsl_buffer_size, "td3": args.td3_buffer_size}
    jobs = [
        (env_id, method, seed, args.timesteps or paper_budget(env_id))
        for seed in args.seeds
        for env_id in args.envs
        for method in args.methods
        if not (method == "td3" and env_id in DISCRETE_ENVS)
    ]
    todo = [job for job in jobs if job not in finished]
    print(f"Figure 4 on {describe_machine()}: {plan_summary(len(todo), len(jobs) - len(todo), args.output)}", flush=True)
    jobs = todo
    settings = (args.eval_freq, args.eval_episodes)
    jobs = [(*job, *settings, buffer_sizes[job[1]], args.net_arch, args.batch_size, args.state_dir) for job in jobs]
    for rows in run_as_completed(run, jobs, args.jobs):
        write_csv(rows, args.output, FIELDS, append=True)
        last = rows[-1]
        print(f"{last['env']} {last['method']} seed {last['seed']}: {last['success_rate']:.2f} (done)", flush=True)

    results = pd.read_csv(args.output)
    results = results[results["env"].isin(args.envs) & results["seed"].isin(args.seeds)]
    if results.empty:
        return
    last = results[
        results["eval_timesteps"] == results.groupby(["env", "method", "seed", "timesteps"])["eval_timesteps"].transform("max")
    ]
    print("| env | method | budget | success (mean ± std over seeds) | final distance | train CPU hours | seeds |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for (env_id, method, budget), group in last.groupby(["env", "method", "timesteps"], sort=False):
        success, distance = mean_std(group["success_rate"]), mean_std(group["final_distance"], 3)
        hours = group["train_cpu_seconds"].mean() / 3600
        print(f"| {env_id} | {method} | {budget} | {success} | {distance} | {hours:.2f} | {len(group)} |")


if __name__ == "__main__":
    main()
