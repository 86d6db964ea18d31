"""
The command that records datasets of the paper's envs for GCSL (paper Section 5.4), and the functions behind it:
``rollout_episodes`` runs a policy for whole episodes, ``record_dataset`` writes them as a local Minari dataset.
Reading datasets, checking episodes and ``OfflineEnv`` are in :mod:`sb3_gcsl.common.datasets`; learning from them is
``GCSL.add_demonstrations`` and ``GCSL.train_offline``. See ``docs/demonstrations.md``.

Command line (writes the datasets under ``--datasets-path`` or ``MINARI_DATASETS_PATH``, by default
``~/.minari/datasets``)::

    python -m sb3_gcsl.demonstrations --datasets-path datasets --env GoalFourRooms-v0 GoalPusher-v0 --episodes 200
"""

import argparse
import os
import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from sb3_gcsl.common.datasets import import_minari
from sb3_gcsl.common.validation import non_negative_float, non_negative_int, positive_int

if TYPE_CHECKING:
    from minari import MinariDataset

__all__ = [
    "main",
    "record_dataset",
    "rollout_episodes",
]


def rollout_episodes(
    env: gym.Env,
    policy: Any,
    n_episodes: int,
    noise: float = 0.0,
    seed: int | None = None,
    deterministic: bool = True,
) -> list[dict[str, Any]]:
    """
    Run a policy for whole episodes and keep what a Minari dataset holds.

    :param env: a goal env (not vectorised)
    :param policy: anything with SB3's ``predict(obs, state, episode_start, deterministic)`` (a GCSL model, a
        ``sb3_gcsl.envs.scripted.ScriptedGoalPolicy``), or None for uniformly random actions
    :param n_episodes: number of episodes
    :param noise: for ``Box`` actions, the standard deviation of Gaussian noise added to each action, as a fraction of
        half the action range (then clipped to the bounds); for discrete actions, the probability of a uniformly random
        action
    :param seed: seed of the first reset, of the action space and of the noise
    :param deterministic: passed to ``predict``
    :return: one dict per episode with ``observations`` (dict of arrays, T + 1 rows), ``actions``, ``rewards``,
        ``terminations`` and ``truncations`` (T rows)
    """
    if not noise >= 0:
        raise ValueError(f"noise must be >= 0, got {noise!r}.")
    rng = np.random.default_rng(seed)
    env.action_space.seed(seed)
    action_space = env.action_space
    episodes = []
    for episode_index in range(n_episodes):
        obs, _ = env.reset(seed=seed if episode_index == 0 else None)
        steps: dict[str, list] = {key: [] for key in ("actions", "rewards", "terminations", "truncations")}
        observations = {key: [value] for key, value in obs.items()}
        state, done = None, False
        while not done:
            if policy is None:
                action = action_space.sample()
            else:
                episode_start = np.array([not steps["actions"]])
                action, state = policy.predict(obs, state=state, episode_start=episode_start, deterministic=deterministic)
            action = _add_noise(np.asarray(action), action_space, noise, rng)
            obs, reward, terminated, truncated, _ = env.step(action)
            for key, value in obs.items():
                observations[key].append(value)
            for key, value in zip(steps, (action, reward, terminated, truncated), strict=True):
                steps[key].append(value)
            done = terminated or truncated
        episodes.append(
            {
                "observations": {key: np.stack(values) for key, values in observations.items()},
                "actions": np.stack(steps["actions"]).astype(action_space.dtype),
                "rewards": np.asarray(steps["rewards"], dtype=np.float64),
                "terminations": np.asarray(steps["terminations"], dtype=bool),
                "truncations": np.asarray(steps["truncations"], dtype=bool),
            }
        )
    return episodes


def _add_noise(action: np.ndarray, action_space: spaces.Space, noise: float, rng: np.random.Generator) -> np.ndarray:
    if noise == 0:
        return action
    if isinstance(action_space, spaces.Box):
        half_range = (action_space.high - action_space.low) / 2
        noisy = action + noise * half_range * rng.standard_normal(action_space.shape)
        return np.clip(noisy, action_space.low, action_space.high).astype(action_space.dtype)
    if rng.random() < noise:
        return np.asarray(action_space.sample())
    return action


def record_dataset(
    env: str | gym.Env,
    policy: Any,
    n_episodes: int,
    dataset_id: str,
    noise: float = 0.0,
    seed: int | None = None,
    deterministic: bool = True,
    algorithm_name: str | None = None,
    description: str | None = None,
    **kwargs: Any,
) -> "MinariDataset":
    """
    Record ``n_episodes`` episodes of a policy on a goal env into a new local Minari dataset (under
    ``MINARI_DATASETS_PATH``, by default ``~/.minari/datasets``). Only Minari's storage is used, not its
    ``DataCollector``, so ``minari[create]`` (JAX) is not needed.

    :param env: a goal env or its id (the paper's envs and gymnasium-robotics' are registered when needed)
    :param policy: a GCSL model, a ``sb3_gcsl.envs.scripted.ScriptedGoalPolicy``, anything with SB3's ``predict``, or
        None for uniformly random actions
    :param n_episodes: number of episodes
    :param dataset_id: Minari id of the new dataset, e.g. ``"gcsl/GoalFourRooms/expert-v0"`` (it must not exist yet)
    :param noise: action noise, see ``rollout_episodes``
    :param seed: seed of the first reset, of the action space and of the noise
    :param deterministic: passed to ``predict``
    :param algorithm_name: stored in the dataset's metadata (default: the policy's class and the noise)
    :param description: stored in the dataset's metadata
    :param kwargs: more arguments of ``minari.create_dataset_from_buffers`` (``author``, ``code_permalink``, ...)
    :return: the new dataset
    """
    minari = import_minari()
    from minari.data_collector.episode_buffer import EpisodeBuffer

    env = _make_env(env) if isinstance(env, str) else env
    episodes = rollout_episodes(env, policy, n_episodes, noise, seed, deterministic)
    buffers = [EpisodeBuffer(id=index, infos={}, **episode) for index, episode in enumerate(episodes)]
    policy_name = "uniform random actions" if policy is None else type(policy).__name__
    if algorithm_name is None:
        algorithm_name = policy_name + (f", noise {noise}" if noise else "")
    if description is None:
        description = f"{n_episodes} episodes of {policy_name} (noise {noise}) on {env.spec.id if env.spec else env}"
    kwargs.setdefault("author", "sb3-gcsl")
    recorded_env: gym.Env | None = env
    try:
        # Minari stores the env's spec as JSON (for recover_environment); a callable entry point cannot be, and Minari
        # would fail after creating the dataset's folder. The dataset then has the spaces only
        if env.spec is not None:
            env.spec.to_json()
    except ValueError:
        recorded_env = None
    with warnings.catch_warnings():
        # Minari asks for contact and code links it recommends for published datasets; these are local ones
        warnings.filterwarnings("ignore", message=".*is set to None.*")
        return minari.create_dataset_from_buffers(
            dataset_id,
            buffers,
            env=recorded_env,
            observation_space=env.observation_space,
            action_space=env.action_space,
            algorithm_name=algorithm_name,
            description=description,
            **kwargs,
        )


def _make_env(env_id: str) -> gym.Env:
    """``gym.make``, registering gymnasium-robotics' envs (Fetch, PointMaze) first when ``env_id`` is not registered."""
    import sb3_gcsl.envs  # noqa: F401  (registers the paper's envs)

    if env_id not in gym.registry:
        try:
            import gymnasium_robotics
        except ImportError:
            pass
        else:
            gym.register_envs(gymnasium_robotics)
    return gym.make(env_id)


def _scripted_policy(env_id: str) -> Any:
    from sb3_gcsl.envs import scripted

    policies = {
        "GoalFourRooms-v0": scripted.FourRoomsScriptedPolicy,
        "GoalPusher-v0": scripted.PusherScriptedPolicy,
        "FetchReach-v4": scripted.FetchReachScriptedPolicy,
    }
    if env_id not in policies:
        raise ValueError(
            f"No scripted expert for {env_id} (there are for {list(policies)}); pass --expert MODEL.zip (a trained GCSL "
            "model), or --kinds random."
        )
    return policies[env_id]()


def main(argv: Sequence[str] | None = None) -> None:
    """
    Record Minari datasets <prefix>/<env name>/<kind>-v0 of goal envs: expert and noisy-expert ones by default.

    The experts are the scripted policies of :mod:`sb3_gcsl.envs.scripted` (or a GCSL model, ``--expert``);
    ``--kinds random`` adds (or, alone, records only) uniformly random actions. The numbers, the experts and the
    dataset ids (none may exist yet, unless ``--overwrite`` is given) are checked before the first episode is recorded.

    :param argv: command line arguments (default: ``sys.argv[1:]``)
    """
    parser = argparse.ArgumentParser(
        prog="python -m sb3_gcsl.demonstrations",
        description=main.__doc__.strip().splitlines()[0],
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    parser.add_argument("--env", nargs="+", default=["GoalFourRooms-v0", "GoalPusher-v0"], help="registered goal env ids")
    parser.add_argument("--episodes", type=positive_int, default=200, help="episodes per dataset")
    parser.add_argument(
        "--kinds",
        nargs="+",
        default=["expert", "noisy-expert"],
        choices=["expert", "noisy-expert", "random"],
        help="datasets to record per env: the expert's actions, the same with --noise, uniformly random actions",
    )
    parser.add_argument(
        "--noise", type=non_negative_float, default=0.3, help="action noise of noisy-expert (see rollout_episodes)"
    )
    parser.add_argument("--expert", default=None, help="a GCSL model (.zip) as the expert (None: the env's scripted expert)")
    parser.add_argument("--prefix", default="gcsl", help="namespace of the dataset ids")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of the first reset, actions and noise")
    parser.add_argument("--overwrite", action="store_true", help="delete datasets of the same id first")
    parser.add_argument(
        "--datasets-path",
        default=None,
        help="folder of the datasets (sets MINARI_DATASETS_PATH; None: that variable, else ~/.minari/datasets)",
    )
    args = parser.parse_args(argv)
    if args.datasets_path is not None:
        os.environ["MINARI_DATASETS_PATH"] = os.path.abspath(args.datasets_path)
    minari = import_minari()
    env_ids, kinds = list(dict.fromkeys(args.env)), list(dict.fromkeys(args.kinds))
    dataset_ids = {(env_id, kind): f"{args.prefix}/{env_id.split('-v')[0]}/{kind}-v0" for env_id in env_ids for kind in kinds}
    local = minari.list_local_datasets()
    existing = [dataset_id for dataset_id in dataset_ids.values() if dataset_id in local]
    if existing and not args.overwrite:
        folder = os.environ.get("MINARI_DATASETS_PATH", "~/.minari/datasets")
        several = len(existing) > 1
        parser.error(
            f"dataset{'s' if several else ''} {', '.join(existing)} already exist{'' if several else 's'} in {folder}: "
            f"pass --overwrite to replace {'them' if several else 'it'}, or record under another --prefix"
        )
    experts: dict[str, Any] = {}
    if set(kinds) - {"random"}:
        if args.expert is not None:
            from sb3_gcsl.gcsl import GCSL

            model = GCSL.load(args.expert, device="cpu")
            experts = dict.fromkeys(env_ids, model)
        else:
            experts = {env_id: _scripted_policy(env_id) for env_id in env_ids}
    for (env_id, kind), dataset_id in dataset_ids.items():
        if dataset_id in existing:
            minari.delete_dataset(dataset_id)
        noise = args.noise if kind == "noisy-expert" else 0.0
        policy = None if kind == "random" else experts[env_id]
        dataset = record_dataset(env_id, policy, args.episodes, dataset_id, noise=noise, seed=args.seed)
        print(f"{dataset_id}: {dataset.total_episodes} episodes, {dataset.total_steps} steps")


if __name__ == "__main__":
    main()
