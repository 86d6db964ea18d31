"""
Training throughput (env steps per second) of GCSL, of SB3's TD3 + HerReplayBuffer and of a bare PyTorch loop.

All three learn on the same env with the same [400, 300] ReLU MLPs, batch 256 and one gradient step per env step:
GCSL with its defaults (``gradient_steps=-1``, a training block after every episode), TD3 with ``train_freq=1,
gradient_steps=1`` (HER "future", 4 sampled goals, normal action noise 0.2, as in ``zoo_hyperparams/td3.yml``), and
the bare loop, the practical limit: a numpy replay of the flattened observations and joint bin labels, goals
relabeled with a later achieved goal of the same episode, one Adam step on the cross-entropy per env step after
each episode, actions sampled from the same network. Each learner first warms up past ``learning_starts``
(GCSL's random exploration ends there too, so every measured step acts with the policy), then the learners take
turns (GCSL, TD3, bare, GCSL with PyTorch's per-tensor Adam, then the reverse order, ...) timing windows of
``--steps`` env steps; the table gives the median steps/s and the median of the per-round ratios of GCSL's steps/s
to each learner's.

Usage::

    python -m benchmarks throughput [--envs GoalFourRooms-v0 GoalPusher-v0] [--steps 500] [--repeats 6] [--threads 1]
    python -m benchmarks throughput --envs PointMaze_UMaze-v3 --learners "GCSL, time-invariant" --output horizon_cost.csv
"""

import argparse
import itertools
import subprocess
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import torch as th
from stable_baselines3 import TD3, HerReplayBuffer
from stable_baselines3.common.noise import NormalActionNoise
from torch import nn
from torch.nn import functional as F

import sb3_gcsl.envs  # noqa: F401  (registers the goal envs)
from benchmarks.common import REPO, RESULTS_DIR, machine_info, median, print_table, write_csv
from sb3_gcsl import GCSL
from sb3_gcsl.common.validation import non_negative_int, positive_int

NET_ARCH = [400, 300]
BATCH_SIZE = 256
N_BINS = 3


class BareLoop:
    """
    The least work that GCSL's training loop needs, with no library around it: act with the network (uniform
    random bins before ``learning_starts``), store the flattened observation, the next achieved goal and the joint
    bin label in numpy arrays, and after each episode take one Adam step per step of it on the cross-entropy of
    relabeled minibatches (state t, goal = achieved goal h >= 1 steps later in the same episode).

    :param env_id: id of a goal env with ``Box`` actions
    :param buffer_size: capacity in transitions (no wrap-around: at least the number of steps run)
    :param learning_starts: env steps before the first gradient step
    :param seed: seed of the env reset, numpy and torch
    :param optimizer_kwargs: keyword arguments of Adam besides the learning rate (GCSL's, for the same updates)
    """

    def __init__(self, env_id: str, buffer_size: int, learning_starts: int, seed: int, optimizer_kwargs: dict[str, Any]):
        self.env = gym.make(env_id)
        observation_space, action_space = self.env.observation_space, self.env.action_space
        assert isinstance(observation_space, gym.spaces.Dict) and isinstance(action_space, gym.spaces.Box)
        # Same input layout as SB3's CombinedExtractor: the flattened keys in sorted order
        self.keys = sorted(observation_space.spaces)
        sizes = [int(np.prod(observation_space[key].shape)) for key in self.keys]
        offsets = np.cumsum([0, *sizes])
        goal_index = self.keys.index("desired_goal")
        self.goal_columns = slice(int(offsets[goal_index]), int(offsets[goal_index + 1]))
        bins = np.linspace(-1.0, 1.0, N_BINS)
        scaled = np.array(list(itertools.product(bins, repeat=action_space.shape[0])))
        self.bin_actions = (action_space.low + (scaled + 1.0) * 0.5 * (action_space.high - action_space.low)).astype(
            action_space.dtype
        )
        self.learning_starts = learning_starts
        self.rng = np.random.default_rng(seed)
        th.manual_seed(seed)
        layers: list[nn.Module] = []
        for n_in, n_out in itertools.pairwise([int(offsets[-1]), *NET_ARCH]):
            layers += [nn.Linear(n_in, n_out), nn.ReLU()]
        self.net = nn.Sequential(*layers, nn.Linear(NET_ARCH[-1], len(self.bin_actions)))
        self.optimizer = th.optim.Adam(self.net.parameters(), lr=5e-4, **optimizer_kwargs)

        self.inputs = np.zeros((buffer_size, int(offsets[-1])), dtype=np.float32)
        self.next_goals = np.zeros((buffer_size, sizes[goal_index]), dtype=np.float32)
        self.labels = np.zeros(buffer_size, dtype=np.int64)
        self.steps_to_end = np.zeros(buffer_size, dtype=np.int64)
        self.n_stored = self.n_finished = self.num_timesteps = 0
        self.obs, _ = self.env.reset(seed=seed)

    def _flatten(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([np.asarray(obs[key], dtype=np.float32).ravel() for key in self.keys])

    def _act(self, inputs: np.ndarray) -> int:
        if self.num_timesteps < self.learning_starts:
            return int(self.rng.integers(len(self.bin_actions)))
        with th.no_grad():
            logits = self.net(th.as_tensor(inputs).unsqueeze(0))
        return int(th.distributions.Categorical(logits=logits).sample())

    def _train(self, gradient_steps: int) -> None:
        for _ in range(gradient_steps):
            rows = self.rng.integers(0, self.n_finished, size=BATCH_SIZE)
            horizons = 1 + (self.rng.random(BATCH_SIZE) * self.steps_to_end[rows]).astype(np.int64)
            inputs = self.inputs[rows]
            inputs[:, self.goal_columns] = self.next_goals[rows + horizons - 1]
            loss = F.cross_entropy(self.net(th.from_numpy(inputs)), th.from_numpy(self.labels[rows]))
            self.optimizer.zero_grad()
            loss.backward()
            self.optimizer.step()

    def learn(self, n_steps: int) -> None:
        """
        :param n_steps: env steps to take (and train on)
        """
        for _ in range(n_steps):
            inputs = self._flatten(self.obs)
            label = self._act(inputs)
            self.obs, _, terminated, truncated, _ = self.env.step(self.bin_actions[label])
            self.inputs[self.n_stored] = inputs
            self.next_goals[self.n_stored] = self.obs["achieved_goal"]
            self.labels[self.n_stored] = label
            self.n_stored += 1
            self.num_timesteps += 1
            if terminated or truncated:
                length = self.n_stored - self.n_finished
                self.steps_to_end[self.n_finished : self.n_stored] = np.arange(length, 0, -1)
                self.n_finished = self.n_stored
                if self.num_timesteps >= self.learning_starts:
                    self._train(length)
                self.obs, _ = self.env.reset()


def make_learners(env_id: str, buffer_size: int, learning_starts: int, seed: int) -> dict[str, Callable[[int], None]]:
    """
    :param env_id: id of the goal env every learner trains on
    :param buffer_size: replay capacity of every learner, in transitions
    :param learning_starts: env steps before the first gradient step
    :param seed: seed of every learner
    :return: for each learner, a function that runs it for a number of env steps (continuing where it stopped);
        then GCSL with PyTorch's default per-tensor Adam, to show what ``foreach=True`` brings, and GCSL with the
        time-invariant policy, to show what the default time-varying policy's horizon input costs
    """

    def make_gcsl(optimizer_kwargs: dict[str, Any], **policy_kwargs: Any) -> GCSL:
        return GCSL(
            "MultiInputPolicy",
            env_id,
            buffer_size=buffer_size,
            learning_starts=learning_starts,
            random_exploration_steps=learning_starts,
            batch_size=BATCH_SIZE,
            policy_kwargs=dict(net_arch=NET_ARCH, n_bins=N_BINS, optimizer_kwargs=optimizer_kwargs, **policy_kwargs),
            seed=seed,
            device="cpu",
        )

    gcsl = make_gcsl({})
    # PyTorch's CPU default, the per-tensor loop, which GCSL used before it asked for foreach=True
    gcsl_per_tensor_adam = make_gcsl(dict(foreach=False))
    # The paper's time-invariant policy: what the horizon input of the default (time-varying) policy costs
    gcsl_time_invariant = make_gcsl({}, horizon_conditioned=False)
    td3 = TD3(
        "MultiInputPolicy",
        env_id,
        learning_rate=1e-3,
        buffer_size=buffer_size,
        learning_starts=learning_starts,
        batch_size=BATCH_SIZE,
        gamma=0.98,
        train_freq=1,
        gradient_steps=1,
        replay_buffer_class=HerReplayBuffer,
        replay_buffer_kwargs=dict(goal_selection_strategy="future", n_sampled_goal=4),
        policy_kwargs=dict(net_arch=NET_ARCH),
        seed=seed,
        device="cpu",
    )
    n_actions = td3.action_space.shape[0]
    td3.action_noise = NormalActionNoise(np.zeros(n_actions), 0.2 * np.ones(n_actions))
    # The bare loop runs Adam as GCSL's policy does (foreach or not), so that the two do the same arithmetic
    adam_kwargs = {key: gcsl.policy.optimizer.defaults[key] for key in ("foreach", "fused")}
    bare = BareLoop(env_id, buffer_size, learning_starts, seed, adam_kwargs)

    def run_sb3(model: GCSL | TD3) -> Callable[[int], None]:
        return lambda n_steps: model.learn(n_steps, reset_num_timesteps=model.num_timesteps == 0)

    return {
        "GCSL": run_sb3(gcsl),
        "TD3+HER": run_sb3(td3),
        "bare loop": bare.learn,
        "GCSL, Adam foreach=False": run_sb3(gcsl_per_tensor_adam),
        "GCSL, time-invariant": run_sb3(gcsl_time_invariant),
    }


def benchmark_env(
    env_id: str, steps: int, repeats: int, learning_starts: int, warmup: int, seed: int, learners_kept: list[str] | None = None
) -> list[dict]:
    """
    Warm every learner up, then time ``repeats`` rounds of ``steps`` env steps of each, alternating the order.

    :param env_id: id of the goal env
    :param steps: env steps per timed window
    :param repeats: timed windows per learner
    :param learning_starts: env steps before the first gradient step
    :param warmup: untimed env steps of each learner first
    :param seed: seed of every learner
    :param learners_kept: names of the learners to time (None: all; GCSL, the reference of the ratios, always)
    :return: one row per learner: median, min and max steps/s, and the median per-round ratio of GCSL to it
    """
    learners = make_learners(env_id, warmup + repeats * steps, learning_starts, seed)
    if learners_kept is not None:
        learners = {name: run for name, run in learners.items() if name == "GCSL" or name in learners_kept}
    for run in learners.values():
        run(warmup)
    rates: dict[str, list[float]] = {name: [] for name in learners}
    for round_index in range(repeats):
        # alternate the order, so that no learner always runs first (or last) in a round
        order = list(learners) if round_index % 2 == 0 else list(learners)[::-1]
        for name in order:
            start = time.perf_counter()
            learners[name](steps)
            rates[name].append(steps / (time.perf_counter() - start))
    gcsl_rates = np.asarray(rates["GCSL"])
    return [
        {
            "env": env_id,
            "learner": name,
            "steps_per_s": median(values),
            "min": min(values),
            "max": max(values),
            "gcsl_ratio": median(gcsl_rates / np.asarray(values)),
            "repeats": repeats,
            "steps": steps,
        }
        for name, values in rates.items()
    ]


def git_commit() -> str:
    """:return: the short hash of HEAD, with ``+dirty`` when tracked files under ``sb3_gcsl/`` differ from it"""

    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, check=False).stdout.strip()

    return git("rev-parse", "--short", "HEAD") + (
        "+dirty" if git("status", "--porcelain", "--untracked-files=no", "sb3_gcsl") else ""
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--envs", nargs="+", default=["GoalFourRooms-v0", "GoalPusher-v0"], help="env ids")
    parser.add_argument("--steps", type=positive_int, default=500, help="env steps per timed window")
    parser.add_argument("--repeats", type=positive_int, default=6, help="timed windows per learner")
    parser.add_argument("--learning-starts", type=positive_int, default=1000, help="env steps before training")
    parser.add_argument(
        "--warmup", type=positive_int, default=1500, help="untimed env steps first (more than learning starts)"
    )
    parser.add_argument("--threads", type=positive_int, default=1, help="torch intra-op threads")
    parser.add_argument("--seed", type=non_negative_int, default=0, help="seed of every learner")
    parser.add_argument("--learners", nargs="+", help="learners timed besides GCSL (default: all): 'GCSL, time-invariant'")
    parser.add_argument("--output", default="throughput.csv", help="CSV file name in benchmarks/results/")
    parser.add_argument("--commit", help="commit of the sb3_gcsl measured, for the CSV (default: this checkout's HEAD)")
    args = parser.parse_args()

    th.set_num_threads(args.threads)
    if any(env_id not in gym.registry for env_id in args.envs):
        import gymnasium_robotics  # PointMaze, Fetch

        gym.register_envs(gymnasium_robotics)
    info = machine_info()
    commit = args.commit or git_commit()
    rows = []
    for env_id in args.envs:
        timed = benchmark_env(env_id, args.steps, args.repeats, args.learning_starts, args.warmup, args.seed, args.learners)
        for row in timed:
            rows.append({**row, "commit": commit, "torch_threads": info["torch_threads"]})
    info["loadavg_1min_after"] = machine_info()["loadavg_1min"]
    print(info)
    print_table(rows, ["env", "learner", "steps_per_s", "min", "max", "gcsl_ratio", "commit"])
    print(f"wrote {write_csv(rows, RESULTS_DIR / args.output)}")


if __name__ == "__main__":
    main()
