"""Invariants of GCSLReplayBuffer's storage and relabeling."""

import pickle
import types

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from scipy import stats
from stable_baselines3 import HerReplayBuffer

from sb3_gcsl import GCSLReplayBuffer

# Every stored state is labeled (episode id, time step), so a sample tells where its state and its goal came from
LABEL_BOX = spaces.Box(-1e6, 1e6, (2,), np.float32)
OBS_SPACE = spaces.Dict({"observation": LABEL_BOX, "achieved_goal": LABEL_BOX, "desired_goal": LABEL_BOX})
ACTION_SPACE = spaces.Box(-1, 1, (1,), np.float32)


def make_buffer(buffer_size: int = 1000, n_envs: int = 1, **kwargs) -> GCSLReplayBuffer:
    return GCSLReplayBuffer(buffer_size, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=n_envs, **kwargs)


def labeled_obs(episode_ids: np.ndarray, steps: np.ndarray) -> dict[str, np.ndarray]:
    label = np.stack([episode_ids, steps], axis=1).astype(np.float32)
    return {"observation": label, "achieved_goal": label, "desired_goal": np.full_like(label, -7.0)}


def add_episodes(buffer: GCSLReplayBuffer, lengths: list[list[int]], first_id: int = 0, finish: bool = True) -> int:
    """
    Run ``buffer.n_envs`` env streams in lockstep; env i plays episodes of the lengths ``lengths[i]`` in turn,
    with globally unique ids. Returns the next free id. With ``finish=False`` the last episode of each env stays open.
    """
    n_envs = buffer.n_envs
    queues = [list(env_lengths) for env_lengths in lengths]
    next_id = first_id
    ids, steps = np.zeros(n_envs), np.zeros(n_envs)
    remaining = np.zeros(n_envs, dtype=int)
    for env_idx in range(n_envs):
        ids[env_idx], remaining[env_idx] = next_id, queues[env_idx].pop(0)
        next_id += 1
    while True:
        done = remaining == 1
        # the last step of an open episode is not flagged done
        if not finish:
            done &= np.array([len(queue) > 0 for queue in queues])
        buffer.add(
            labeled_obs(ids, steps), labeled_obs(ids, steps + 1), np.zeros((n_envs, 1)), np.zeros(n_envs), done, [{}] * n_envs
        )
        steps += 1
        remaining -= 1
        for env_idx in range(n_envs):
            if remaining[env_idx] == 0:
                if not queues[env_idx]:
                    return next_id
                ids[env_idx], steps[env_idx], remaining[env_idx] = next_id, 0, queues[env_idx].pop(0)
                next_id += 1


def check_relabeling(samples, lengths_by_id: dict[int, int]) -> None:
    state = samples.observations["observation"].numpy()
    goal = samples.observations["desired_goal"].numpy()
    horizons = samples.horizons.numpy()
    assert np.all(goal[:, 0] == state[:, 0]), "goal from another episode"
    assert np.all(horizons >= 1)
    assert np.all(goal[:, 1] - state[:, 1] == horizons), "horizon differs from the index difference"
    ends = np.array([lengths_by_id[int(i)] for i in state[:, 0]])
    assert np.all(goal[:, 1] <= ends), "goal beyond the end of its episode"
    assert np.all(samples.observations["achieved_goal"].numpy() == state), "achieved_goal is the state's own"


def test_goal_is_a_later_state_of_the_same_episode():
    buffer = make_buffer()
    lengths = [5, 50, 1, 17, 30]
    add_episodes(buffer, [lengths])
    # The one-step episode holds 1 of the 1,909 pairs: unseeded, 4,096 draws would miss it 12% of the time
    np.random.seed(0)
    samples = buffer.sample(4096)
    check_relabeling(samples, dict(enumerate(lengths)))
    assert samples.weights.shape == (4096,) and th.all(samples.weights == 1)
    assert samples.actions.shape == (4096, 1)
    # every episode, including the one-step one, is used
    assert set(samples.observations["observation"][:, 0].numpy().astype(int)) == set(range(len(lengths)))


def test_two_envs_never_mix_streams():
    buffer = make_buffer(1000, n_envs=2)
    lengths = [[7, 3, 12, 9], [4, 20, 7]]  # both streams end together
    add_episodes(buffer, lengths)
    # ids were handed out in order env0, env1, then as episodes ended
    samples = buffer.sample(4096)
    state = samples.observations["observation"].numpy()
    goal = samples.observations["desired_goal"].numpy()
    assert np.all(goal[:, 0] == state[:, 0])
    assert np.all(goal[:, 1] - state[:, 1] == samples.horizons.numpy())
    assert len(np.unique(state[:, 0])) == 7


def test_running_episode_is_not_sampled_until_it_ends():
    buffer = make_buffer()
    with pytest.raises(RuntimeError, match="end of the first episode"):
        buffer.sample(8)
    add_episodes(buffer, [[10, 25]], finish=False)  # episode 1 (25 steps) still running
    state_ids = buffer.sample(2048).observations["observation"][:, 0]
    assert th.all(state_ids == 0)
    with pytest.warns(UserWarning, match="ended early"):
        buffer.truncate_last_trajectory()
    samples = buffer.sample(4096)
    check_relabeling(samples, {0: 10, 1: 25})
    assert th.any(samples.observations["observation"][:, 0] == 1)


def test_wrap_around_keeps_only_intact_futures():
    buffer = make_buffer(100)
    rng = np.random.default_rng(0)
    lengths = rng.integers(1, 40, size=60).tolist()
    add_episodes(buffer, [lengths])
    assert buffer.full
    samples = buffer.sample(8192)
    check_relabeling(samples, dict(enumerate(lengths)))
    # only the newest 100 transitions survive: the oldest sampled state is no older than that
    ends = np.cumsum(lengths)
    starts = ends - np.array(lengths)
    state = samples.observations["observation"].numpy().astype(int)
    write_index = starts[state[:, 0]] + state[:, 1]
    assert write_index.min() >= ends[-1] - 100


def test_episode_longer_than_buffer_keeps_its_tail():
    buffer = make_buffer(30)
    add_episodes(buffer, [[75]])
    samples = buffer.sample(2048)
    check_relabeling(samples, {0: 75})
    assert samples.observations["observation"][:, 1].min() >= 45


def test_pairs_are_uniform():
    length = 10
    buffer = make_buffer(200)
    add_episodes(buffer, [[length] * 3])
    samples = buffer.sample(60_000)
    t = samples.observations["observation"][:, 1].numpy().astype(int)
    h = samples.horizons.numpy()
    pairs = [(i, j) for i in range(length) for j in range(1, length - i + 1)]
    index = {pair: k for k, pair in enumerate(pairs)}
    counts = np.bincount([index[(a, b)] for a, b in zip(t, h, strict=True)], minlength=len(pairs))
    assert len(pairs) == length * (length + 1) // 2
    assert stats.chisquare(counts).pvalue > 1e-3


def test_pairs_are_uniform_across_episode_lengths():
    # a 2-step episode has 3 pairs and a 5-step one 15: the longer one must be drawn 5x as often
    buffer = make_buffer(200)
    add_episodes(buffer, [[2, 5]])
    ids = buffer.sample(40_000).observations["observation"][:, 0].numpy()
    counts = np.bincount(ids.astype(int), minlength=2)
    assert stats.chisquare(counts, f_exp=np.array([3, 15]) / 18 * len(ids)).pvalue > 1e-3


def test_max_relabel_horizon():
    buffer = make_buffer(max_relabel_horizon=1)
    add_episodes(buffer, [[20, 5]])
    assert th.all(buffer.sample(1024).horizons == 1)
    buffer = make_buffer(max_relabel_horizon=3)
    add_episodes(buffer, [[20, 5]])
    samples = buffer.sample(4096)
    check_relabeling(samples, {0: 20, 1: 5})
    assert set(samples.horizons.tolist()) == {1, 2, 3}


def test_weights_are_one_or_discounted_by_horizon():
    buffer = make_buffer()
    add_episodes(buffer, [[20, 5]])
    assert th.all(buffer.sample(256).weights == 1.0)
    buffer = make_buffer(relabel_discount=0.9)
    add_episodes(buffer, [[20, 5]])
    samples = buffer.sample(1024)
    check_relabeling(samples, {0: 20, 1: 5})
    assert th.allclose(samples.weights, 0.9 ** samples.horizons.float())


@pytest.mark.parametrize("bad", [0.0, 1.5, -0.5, True, "0.9"])
def test_bad_relabel_discount(bad):
    with pytest.raises(ValueError, match="relabel_discount"):
        make_buffer(relabel_discount=bad)


@pytest.mark.parametrize("bad", [0, -2, 1.5, True])
def test_bad_max_relabel_horizon(bad):
    with pytest.raises(ValueError, match="max_relabel_horizon"):
        make_buffer(max_relabel_horizon=bad)


@pytest.mark.parametrize(
    ("obs_dim", "goal_dim", "action_dim", "dtype"),
    [(25, 3, 4, np.float64), (2, 2, 2, np.float32), (4, 4, 2, np.float32)],  # FetchPush-v4, GoalFourRooms, GoalPusher
)
def test_memory_per_transition_vs_raw(obs_dim, goal_dim, action_dim, dtype):
    goal = spaces.Box(-np.inf, np.inf, (goal_dim,), dtype)
    obs_space = spaces.Dict(
        {"observation": spaces.Box(-np.inf, np.inf, (obs_dim,), dtype), "achieved_goal": goal, "desired_goal": goal}
    )
    action_space = spaces.Box(-1, 1, (action_dim,), np.float32)
    n = 10_000
    buffer = GCSLReplayBuffer(n, obs_space, action_space, device="cpu")
    arrays = [*buffer.observations.values(), *(v for v in vars(buffer).values() if isinstance(v, np.ndarray))]
    stored = sum(array.nbytes for array in arrays)
    raw = ((obs_dim + 2 * goal_dim) * np.dtype(dtype).itemsize + action_dim * 4) * n
    assert stored / raw <= 1.25


def inherited_methods() -> set[str]:
    """Every method (dunder ones included) that ``HerReplayBuffer`` defines or inherits from SB3's buffer classes."""
    sb3_classes = [cls for cls in HerReplayBuffer.__mro__ if cls.__module__.startswith("stable_baselines3")]
    return {
        name
        for cls in sb3_classes
        for name, value in vars(cls).items()
        if isinstance(value, (types.FunctionType, staticmethod, classmethod, property))
    }


# GCSLReplayBuffer methods that must raise (their message says why), with arguments to call them with
UNSUPPORTED = {
    "_get_samples": (np.zeros(2, dtype=int),),
    "_get_real_samples": (np.zeros(2, dtype=int), np.zeros(2, dtype=int)),
    "_get_virtual_samples": (np.zeros(2, dtype=int), np.zeros(2, dtype=int)),
    "_sample_goals": (np.zeros(2, dtype=int), np.zeros(2, dtype=int)),
    "_compute_episode_length": (np.zeros(2, dtype=int), np.zeros(2, dtype=int)),
}


def filled_buffer(env=None) -> GCSLReplayBuffer:
    buffer = GCSLReplayBuffer(100, OBS_SPACE, ACTION_SPACE, env=env, device="cpu")
    add_episodes(buffer, [[5, 7]])
    return buffer


def check_pickle_drops_env(buffer: GCSLReplayBuffer) -> None:
    buffer.env = object()  # an env need not be picklable
    loaded = pickle.loads(pickle.dumps(buffer))
    assert loaded.env is None and loaded.size() == buffer.size() == 12
    np.testing.assert_array_equal(loaded.steps_to_end[:12], buffer.steps_to_end[:12])
    check_relabeling(loaded.sample(256), {0: 5, 1: 7})


def check_set_env(buffer: GCSLReplayBuffer) -> None:
    env = object()
    buffer.set_env(env)
    assert buffer.env is env
    with pytest.raises(ValueError, match="already initialized"):
        buffer.set_env(object())


def check_extend(buffer: GCSLReplayBuffer) -> None:
    # Three steps of one env in one call: the same as three calls of add
    steps, ids = np.arange(3), np.full(3, 9)
    obs = {key: value[:, None] for key, value in labeled_obs(ids, steps).items()}
    next_obs = {key: value[:, None] for key, value in labeled_obs(ids, steps + 1).items()}
    buffer.extend(obs, next_obs, np.zeros((3, 1, 1)), np.zeros((3, 1)), np.array([[False], [False], [True]]), [[{}]] * 3)
    assert buffer.size() == 15 and buffer.steps_to_end[12:15, 0].tolist() == [3, 2, 1]
    check_relabeling(buffer.sample(512), {0: 5, 1: 7, 9: 3})


def check_reset(buffer: GCSLReplayBuffer) -> None:
    buffer.reset()
    assert buffer.size() == 0
    with pytest.raises(RuntimeError, match="end of the first episode"):
        buffer.sample(4)
    add_episodes(buffer, [[4]], first_id=3)
    check_relabeling(buffer.sample(256), {3: 4})


def check_init_and_size(buffer: GCSLReplayBuffer) -> None:
    assert set(buffer.observations) == {"observation", "achieved_goal"} and buffer.actions.shape == (100, 1, 1)
    assert buffer.size() == 12


def check_static_helpers(buffer: GCSLReplayBuffer) -> None:
    assert buffer.to_torch(np.ones(2)).device.type == "cpu"
    assert buffer.swap_and_flatten(np.zeros((3, 2, 4))).shape == (6, 4)
    assert buffer._normalize_obs({"a": np.ones(1)}, None)["a"][0] == 1 and buffer._normalize_reward(np.ones(1), None)[0] == 1
    assert buffer._maybe_cast_dtype(np.float64) == np.float32


# GCSLReplayBuffer methods that must work, each with a check on a buffer holding two episodes (lengths 5 and 7)
SUPPORTED = {
    "__init__": check_init_and_size,
    "size": check_init_and_size,
    "add": lambda buffer: check_relabeling(buffer.sample(256), {0: 5, 1: 7}),
    "sample": lambda buffer: check_relabeling(buffer.sample(256), {0: 5, 1: 7}),
    "truncate_last_trajectory": lambda buffer: buffer.truncate_last_trajectory(),  # no running episode: no-op
    "__getstate__": check_pickle_drops_env,
    "__setstate__": check_pickle_drops_env,
    "set_env": check_set_env,
    "extend": check_extend,
    "reset": check_reset,
    "to_torch": check_static_helpers,
    "swap_and_flatten": check_static_helpers,
    "_normalize_obs": check_static_helpers,
    "_normalize_reward": check_static_helpers,
    "_maybe_cast_dtype": check_static_helpers,
}


def test_every_inherited_method_is_supported_or_refused():
    # A method that a new SB3 version adds to HerReplayBuffer or its bases fails here until it is sorted in
    assert inherited_methods() == set(SUPPORTED) | set(UNSUPPORTED)
    assert not set(SUPPORTED) & set(UNSUPPORTED)


@pytest.mark.parametrize("name", sorted(SUPPORTED))
def test_supported_method_works(name):
    SUPPORTED[name](filled_buffer())


@pytest.mark.parametrize("name", sorted(UNSUPPORTED))
def test_unsupported_method_says_why(name):
    with pytest.raises(NotImplementedError, match=rf"GCSLReplayBuffer.{name} is not supported: .*does not store|stores no"):
        getattr(filled_buffer(), name)(*UNSUPPORTED[name])


def test_is_a_her_replay_buffer_without_its_arrays():
    buffer = filled_buffer()
    assert isinstance(buffer, HerReplayBuffer)
    assert not any(hasattr(buffer, name) for name in ("next_observations", "rewards", "dones", "infos", "ep_start"))


def assert_buffers_equal(loaded: GCSLReplayBuffer, buffer: GCSLReplayBuffer) -> None:
    assert (loaded.pos, loaded.full, loaded.buffer_size, loaded._longest_episode) == (
        buffer.pos, buffer.full, buffer.buffer_size, buffer._longest_episode
    )  # fmt: skip
    assert loaded.observations.keys() == buffer.observations.keys()
    for key in buffer.observations:
        np.testing.assert_array_equal(loaded.observations[key], buffer.observations[key], strict=True)
    for name in ("actions", "next_achieved_goals", "steps_to_end", "_running_lengths"):
        np.testing.assert_array_equal(getattr(loaded, name), getattr(buffer, name), strict=True)


def test_pickle_holds_only_the_filled_rows(tmp_path):
    buffer = make_buffer(buffer_size=100_000)
    add_episodes(buffer, [[30, 30, 30, 10]], finish=False)  # 100 transitions, the last episode still running
    path = tmp_path / "buffer.pkl"
    path.write_bytes(pickle.dumps(buffer))
    # 2 + 2 float32 observation, 1 float32 action, 2 float32 next goal, 1 int32: 32 bytes per transition
    # (the preallocated 100,000 rows would be 3.2 MB)
    assert path.stat().st_size < 100 * 32 + 4_000
    loaded = pickle.loads(path.read_bytes())
    assert_buffers_equal(loaded, buffer)  # full-size arrays again, zeros after the saved rows
    check_relabeling(loaded.sample(512), {0: 30, 1: 30, 2: 30})
    # and it goes on storing where it stopped
    add_episodes(loaded, [[5]], first_id=9)
    assert loaded.size() == 105 and loaded.steps_to_end[100:105, 0].tolist() == [5, 4, 3, 2, 1]


@pytest.mark.parametrize("lengths", [[], [[30, 30, 30, 30]]], ids=["empty", "wrapped"])
def test_pickle_of_an_empty_or_full_buffer(lengths):
    buffer = make_buffer(buffer_size=100)
    if lengths:
        add_episodes(buffer, lengths)  # 120 transitions in 100 rows: full, pos 20
        assert buffer.full and buffer.pos == 20
    loaded = pickle.loads(pickle.dumps(buffer))
    assert_buffers_equal(loaded, buffer)
    if lengths:
        check_relabeling(loaded.sample(512), {0: 30, 1: 30, 2: 30, 3: 30})  # the tail of episode 0 survives


@pytest.mark.slow
def test_save_replay_buffer_file_size(tmp_path):
    from sb3_gcsl import GCSL

    # The default buffer preallocates 1e6 transitions (28 MB for PointGoal-v0); the file holds the 100 stored ones
    model = GCSL("MultiInputPolicy", "PointGoal-v0", learning_starts=100, policy_kwargs=dict(net_arch=[8])).learn(100)
    model.save_replay_buffer(tmp_path / "buffer.pkl")
    assert (tmp_path / "buffer.pkl").stat().st_size < 100 * 28 + 6_000
    saved = model.replay_buffer
    model.load_replay_buffer(tmp_path / "buffer.pkl")
    assert model.replay_buffer is not saved and model.replay_buffer.actions.shape == saved.actions.shape
    assert_buffers_equal(model.replay_buffer, saved)
    model.learn(100, reset_num_timesteps=False)
