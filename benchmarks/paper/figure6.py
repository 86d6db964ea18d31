"""
The paper's Figure 6 (Section 5.4, Appendix A.5): initialising GCSL and TD3-HER with expert demonstrations on
GoalPusher-v0.

The expert is the scripted controller ``sb3_gcsl.envs.scripted.PusherScriptedPolicy`` (the paper trained a TRPO expert
on a shaped reward); ``--demos`` of its episodes (200 in the paper, goals of the env's own distribution) are recorded
per seed. The rows (``--methods``):

- ``gcsl``: GCSL from scratch, ``zoo_hyperparams/gcsl.yml``;
- ``gcsl_demos``: the same GCSL with the demonstrations in its buffer (``add_demonstrations``), ``--pretrain-steps``
  gradient steps of ``train_offline`` on them (what the authors' unused ``pretrain_demos`` meant to do), then online
  with ``learning_starts=0`` and ``random_exploration_steps=0`` (it acts with the policy learned from the
  demonstrations from the first step);
- ``gcsl_demos_random`` (not run unless named): the same, but online with ``gcsl.yml``'s warm-up kept (10,000 steps
  of uniformly random actions added to the demonstrations, training from step 1,000): the other reading of "it simply
  adds the expert data to the initial dataset" (paper, Section 5.4), where the initial dataset is the random phase's;
- ``td3``: TD3-HER from scratch, ``zoo_hyperparams/td3.yml`` (the paper's relabeling and reward,
  ``sb3_gcsl.baselines.PaperHerReplayBuffer``);
- ``td3_demos``: TD3-HER initialised as Appendix A.5 describes: goal-conditioned behaviour cloning of the
  demonstrations for the actor (``--pretrain-steps`` Adam steps on the mean squared error to the expert's action, with
  goals relabeled as GCSL's, from later states of the same episode), 200 trajectories of uniformly random actions
  (as many as demonstrations; not counted in the env steps of the x-axis), ``--pretrain-steps`` steps of policy
  evaluation of the behaviour-cloned actor on all of them for the critics (TD targets with the fixed actor, relabeled
  as TD3-HER's buffer does), then TD3-HER with ``learning_starts=0`` and both kinds of data in its buffer;
- ``td3_l2`` and ``td3_demos_l2`` (not run unless named): ``td3`` and ``td3_demos`` with OpenAI HER's quadratic
  action penalty on the actor during the online phase (``sb3_gcsl.baselines.add_action_penalty``, weight
  ``--action-penalty``), a guard against the actor's tanh saturating at the action bounds, which the paper does not
  mention (``benchmarks/paper/action_saturation.py`` measures it).

Every run is evaluated at step 0 (after the initialisation) and every ``--eval-freq`` env steps with the paper's
protocol (``common.evaluate_checkpoint``: 50 greedy episodes, the same goals for every method and checkpoint of a
seed); the expert is evaluated on the same goals once per seed (``method = expert``). Results: one row per method,
seed and checkpoint in ``--output`` (default ``benchmarks/results/figure6.csv``), written as each run finishes;
``wall_seconds`` is the training time up to the checkpoint, initialisation included and evaluations excluded (the
rows of GCSL seed 0 in the shipped CSV predate this and include its evaluations). Plot with
``benchmarks/paper/plot_figure6.py``.

Resumable: each run trains through ``resumable_train.train_resumably`` in ``--state-dir`` (default ``logs/figure6``,
git-ignored; one folder per run, named by every setting that changes its training), with a checkpoint and a resume
point (model and replay buffer, demonstrations included) every ``--eval-freq`` steps. Stopped at any point (SIGKILL
included), the same command goes on from each unfinished run's last resume point (at most ``--eval-freq`` steps
lost; a run stopped during its initialisation starts again); runs already in the CSV (same method, seed and
``--timesteps``) are skipped (use another ``--output`` to redo runs with other settings).
Small budgets scale the warm-up settings as in ``figure3.py`` (``common.warmup_overrides``).

Smoke test (about a minute) and the paper's comparison at 1e5 steps::

    python -m benchmarks figure6 --timesteps 2000 --eval-freq 1000 --demos 10 --pretrain-steps 200 --eval-episodes 5 \\
        --seeds 0 --output benchmarks/results/figure6_smoke.csv
    python -m benchmarks figure6 --timesteps 100000 --eval-freq 10000 --seeds 0 1 2 --jobs 2
"""

import argparse
import time
from pathlib import Path
from typing import Any

from benchmarks.common import (
    EVAL_EPISODES,
    REPO,
    RESULTS_DIR,
    describe_machine,
    evaluate_checkpoint,
    evaluate_model,
    finished_runs,
    plan_summary,
    print_table,
    read_json,
    run_as_completed,
    write_csv,
    write_json,
    zoo_model_kwargs,
)
from benchmarks.resumable_train import checkpoint_path, train_resumably
from sb3_gcsl.common.validation import non_negative_int, positive_int

ENV_ID = "GoalPusher-v0"
METHODS = ("gcsl", "gcsl_demos", "td3", "td3_demos", "gcsl_demos_random", "td3_l2", "td3_demos_l2")
DEFAULT_METHODS = METHODS[:4]
COLUMNS = ("method", "seed", "budget", "timesteps", "success_rate", "final_distance", "wall_seconds")
# Demonstrations and uniform trajectories of seed S use seeds disjoint from training (S) and evaluation (1000 + S)
DEMO_SEED_OFFSET = 2000
RANDOM_SEED_OFFSET = 3000
STATE_ROOT = REPO / "logs" / "figure6"


def run(method: str, seed: int, args: argparse.Namespace) -> list[dict[str, Any]]:
    """
    Initialise and train one method on one seed (resumably: ``resumable_train.train_resumably``, in
    ``args.state_dir``), then evaluate its checkpoints: after the initialisation (step 0) and every ``args.eval_freq``
    env steps.

    :param method: one of ``METHODS``
    :param seed: training seed
    :param args: the command line
    :return: one row per checkpoint
    """
    import gymnasium as gym
    import torch as th
    from stable_baselines3 import TD3

    import sb3_gcsl.envs  # noqa: F401
    from sb3_gcsl import GCSL
    from sb3_gcsl.baselines import add_action_penalty
    from sb3_gcsl.demonstrations import rollout_episodes
    from sb3_gcsl.envs.scripted import PusherScriptedPolicy

    th.set_num_threads(1)
    algo = "gcsl" if method.startswith("gcsl") else "td3"
    model_class = {"gcsl": GCSL, "td3": TD3}[algo]
    # Every setting that changes the training is in the folder's name: another command line trains another run
    name = f"{method}_s{seed}_n{args.timesteps}_e{args.eval_freq}"
    with_demos = "_demos" in method
    if with_demos:
        name += f"_demos{args.demos}_pretrain{args.pretrain_steps}"
    penalised = method.endswith("_l2")
    if penalised:
        name += f"_penalty{args.action_penalty}"
    state_dir = args.state_dir / name

    def with_penalty(model: Any) -> Any:
        if penalised:  # holds no parameters: added again to every loaded model
            add_action_penalty(model, args.action_penalty)
        return model

    def make_model() -> Any:
        start = time.time()
        kwargs = zoo_model_kwargs(algo, ENV_ID, args.timesteps)
        demos = []
        if with_demos:
            demos = rollout_episodes(gym.make(ENV_ID), PusherScriptedPolicy(), args.demos, seed=DEMO_SEED_OFFSET + seed)
        if method.removesuffix("_l2") in ("gcsl_demos", "td3_demos"):
            kwargs["learning_starts"] = 0  # train (and, for GCSL, act) on what the demonstrations taught from step 0
            if algo == "gcsl":
                kwargs["random_exploration_steps"] = 0
        model = model_class("MultiInputPolicy", gym.make(ENV_ID), seed=seed, device="cpu", **kwargs)
        if demos and algo == "gcsl":
            model.add_demonstrations(demos)
            model.train_offline(args.pretrain_steps, log_interval=0)
        elif demos:
            uniform = rollout_episodes(gym.make(ENV_ID), None, len(demos), seed=RANDOM_SEED_OFFSET + seed)
            initialize_td3(model, demos, uniform, args.pretrain_steps)
        path = checkpoint_path(state_dir, 0)  # the initialised model, before any env step
        path.parent.mkdir(parents=True, exist_ok=True)
        write_json({"wall_seconds": time.time() - start}, path.with_suffix(".json"))
        model.save(path)
        return with_penalty(model)

    train_resumably(
        state_dir,
        args.timesteps,
        args.eval_freq,
        seed,
        make_model,
        load_model=lambda path: with_penalty(model_class.load(path, env=gym.make(ENV_ID), device="cpu")),
    )
    steps = [*range(0, args.timesteps + 1, args.eval_freq)]
    if args.timesteps % args.eval_freq:
        steps.append(args.timesteps)
    rows = []
    for step in steps:
        path = checkpoint_path(state_dir, step)
        _, result = evaluate_checkpoint(algo, path, ENV_ID, seed, args.eval_episodes)
        row = dict(method=method, seed=seed, budget=args.timesteps, timesteps=step)
        row.update(success_rate=result["success_rate"], final_distance=result["final_distance"])
        rows.append({**row, "wall_seconds": round(read_json(path.with_suffix(".json"))["wall_seconds"], 1)})
        print(method, seed, step, f"success {row['success_rate']:.2f}", flush=True)
    return rows


def initialize_td3(model: Any, demos: list[dict], uniform: list[dict], steps: int) -> None:
    """
    Appendix A.5's initialisation of TD3-HER: behaviour-cloned actor, then its Q-function by policy evaluation.

    :param model: a TD3 model with a ``HerReplayBuffer`` (``PaperHerReplayBuffer``)
    :param demos: expert episodes (``rollout_episodes`` dicts)
    :param uniform: episodes of uniformly random actions
    :param steps: gradient steps of each phase
    """
    import numpy as np
    import torch as th
    from stable_baselines3.common.utils import polyak_update
    from torch.nn import functional as F

    from sb3_gcsl import GCSLReplayBuffer

    # Goal-conditioned behaviour cloning: GCSL's relabeling (goal = a later achieved goal of the same episode)
    scale = model.policy.scale_action
    relabeler = GCSLReplayBuffer(
        sum(len(episode["actions"]) for episode in demos), model.observation_space, model.action_space, device="cpu"
    )
    relabeler.add_episodes([(episode["observations"], scale(episode["actions"])) for episode in demos])
    for _ in range(steps):
        batch = relabeler.sample(model.batch_size)
        loss = F.mse_loss(model.actor(batch.observations), batch.actions)
        model.actor.optimizer.zero_grad()
        loss.backward()
        model.actor.optimizer.step()
    model.actor_target.load_state_dict(model.actor.state_dict())

    # The 400 trajectories into TD3-HER's buffer, step by step as its own rollouts would be
    buffer = model.replay_buffer
    for episode in [*demos, *uniform]:
        observations, length = episode["observations"], len(episode["actions"])
        for t in range(length):
            last = t == length - 1
            buffer.add(
                {key: values[t : t + 1] for key, values in observations.items()},
                {key: values[t + 1 : t + 2] for key, values in observations.items()},
                scale(episode["actions"][t : t + 1]),
                np.asarray(episode["rewards"][t : t + 1]),
                np.array([last]),
                [{"TimeLimit.truncated": bool(last and episode["truncations"][t] and not episode["terminations"][t])}],
            )

    # Policy evaluation of the behaviour-cloned actor (fixed): TD3's critic update with its target actions
    for _ in range(steps):
        data = buffer.sample(model.batch_size, env=model._vec_normalize_env)
        with th.no_grad():
            next_actions = model.actor_target(data.next_observations)
            next_q = th.cat(model.critic_target(data.next_observations, next_actions), dim=1).min(dim=1, keepdim=True)[0]
            target_q = data.rewards + (1 - data.dones) * model.gamma * next_q
        loss = sum(F.mse_loss(q, target_q) for q in model.critic(data.observations, data.actions))
        model.critic.optimizer.zero_grad()
        loss.backward()
        model.critic.optimizer.step()
        polyak_update(model.critic.parameters(), model.critic_target.parameters(), model.tau)


def expert_rows(seed: int, args: argparse.Namespace) -> list[dict[str, Any]]:
    """:return: the scripted expert's evaluation on the goals of ``seed`` (the demonstrations' quality)"""
    import sb3_gcsl.envs  # noqa: F401
    from sb3_gcsl.envs.scripted import PusherScriptedPolicy

    result = evaluate_model(PusherScriptedPolicy(), ENV_ID, seed, args.eval_episodes)
    row = dict(method="expert", seed=seed, budget=args.timesteps, timesteps=0, wall_seconds=0.0)
    return [{**row, "success_rate": result["success_rate"], "final_distance": result["final_distance"]}]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--methods", nargs="+", default=list(DEFAULT_METHODS), choices=METHODS)
    parser.add_argument("--seeds", nargs="+", type=non_negative_int, default=[0, 1, 2])
    parser.add_argument("--timesteps", type=positive_int, default=100_000, help="online env steps per run")
    parser.add_argument("--eval-freq", type=positive_int, default=10_000)
    parser.add_argument("--eval-episodes", type=positive_int, default=EVAL_EPISODES)
    parser.add_argument("--demos", type=positive_int, default=200, help="expert episodes (the paper: 200)")
    parser.add_argument(
        "--pretrain-steps", type=positive_int, default=5_000, help="gradient steps of each initialisation phase"
    )
    parser.add_argument(
        "--action-penalty", type=float, default=0.05, help="weight of the action penalty of td3_l2 and td3_demos_l2"
    )
    parser.add_argument("--jobs", type=positive_int, default=1, help="runs at a time (one process and thread each)")
    parser.add_argument("--output", type=Path, default=RESULTS_DIR / "figure6.csv")
    parser.add_argument("--state-dir", type=Path, default=STATE_ROOT, help="the runs' checkpoints and resume points")
    args = parser.parse_args()

    finished = finished_runs(args.output, ("method", "seed", "budget"))
    runs = [(method, seed) for seed in args.seeds for method in args.methods if (method, seed, args.timesteps) not in finished]
    experts = [seed for seed in args.seeds if ("expert", seed, args.timesteps) not in finished]
    print(
        f"Figure 6 on {describe_machine()}: {args.timesteps} steps, {args.demos} demonstrations, seeds {args.seeds}, "
        f"{plan_summary(len(runs), len(args.seeds) * len(args.methods) - len(runs), args.output)}",
        flush=True,
    )
    for seed in experts:
        write_csv(expert_rows(seed, args), args.output, COLUMNS, append=True)
    for run_rows in run_as_completed(run, [(*key, args) for key in runs], args.jobs):
        write_csv(run_rows, args.output, COLUMNS, append=True)
        print(f"{run_rows[-1]['method']} seed {run_rows[-1]['seed']}: {run_rows[-1]['success_rate']:.2f}", flush=True)

    import pandas as pd

    results = pd.read_csv(args.output)
    results = results[(results["budget"] == args.timesteps) & results["seed"].isin(args.seeds)]
    print_table(results[results["timesteps"].isin([0, args.timesteps])].to_dict("records"), COLUMNS)
    print(f"Wrote {args.output}")


if __name__ == "__main__":
    main()
