"""GCSLReplayBuffer with ``achieved_goal_key``: each image stored once, relabeling unchanged bit for bit."""

import pickle

import numpy as np
import pytest
from gymnasium import spaces

from sb3_gcsl import GCSLReplayBuffer
from tests.test_buffer import ACTION_SPACE, OBS_SPACE, add_episodes, check_relabeling


def twin_buffers(buffer_size: int, n_envs: int = 1) -> tuple[GCSLReplayBuffer, GCSLReplayBuffer]:
    """The same labeled spaces (observation == achieved_goal), without and with ``achieved_goal_key``."""
    return tuple(
        GCSLReplayBuffer(buffer_size, OBS_SPACE, ACTION_SPACE, device="cpu", n_envs=n_envs, achieved_goal_key=key)
        for key in (None, "observation")
    )


def assert_same_samples(plain: GCSLReplayBuffer, one_copy: GCSLReplayBuffer, batch_size: int = 2048) -> None:
    """Under one seed both buffers draw the same pairs, with the same goals and next states."""
    results = []
    for buffer in (plain, one_copy):
        np.random.seed(3)
        results.append(buffer.sample_with_next(batch_size))
    (samples, next_samples), (samples_1, next_samples_1) = results
    for key in ("observation", "achieved_goal", "desired_goal"):
        np.testing.assert_array_equal(samples.observations[key].numpy(), samples_1.observations[key].numpy())
    np.testing.assert_array_equal(samples.horizons.numpy(), samples_1.horizons.numpy())
    has_next = next_samples.has_next.numpy()
    np.testing.assert_array_equal(has_next, next_samples_1.has_next.numpy())
    np.testing.assert_array_equal(next_samples.achieved_goals, next_samples_1.achieved_goals)
    np.testing.assert_array_equal(next_samples.goals, next_samples_1.goals)
    for key in ("observation", "achieved_goal"):
        np.testing.assert_array_equal(
            next_samples.observations[key].numpy()[has_next], next_samples_1.observations[key].numpy()[has_next]
        )


@pytest.mark.parametrize(
    "buffer_size, lengths",
    [
        (1000, [[5, 50, 1, 17, 30]]),
        (100, [np.random.default_rng(0).integers(1, 40, size=60).tolist()]),  # wraps around many times
        (30, [[75]]),  # longer than the buffer: only its tail survives
        (200, [[7, 3, 12, 9, 40, 1], [4, 20, 7, 30, 11]]),  # two envs
    ],
    ids=["plain", "wrapped", "tail", "two-envs"],
)
def test_one_copy_relabeling_equals_the_stored_goals(buffer_size, lengths):
    plain, one_copy = twin_buffers(buffer_size, n_envs=len(lengths))
    for buffer in (plain, one_copy):
        add_episodes(buffer, lengths)
    assert "achieved_goal" not in one_copy.observations and one_copy.next_achieved_goals is None
    assert_same_samples(plain, one_copy)
    if len(lengths) == 1:
        lengths_by_id = dict(enumerate(lengths[0]))
        check_relabeling(one_copy.sample(2048), lengths_by_id)
        # one stored end goal per finished episode that still has rows, no more
        assert len(one_copy.end_goals) == int((one_copy.steps_to_end == 1).sum())


def test_truncation_demonstrations_and_pickle():
    plain, one_copy = twin_buffers(300, n_envs=2)
    for buffer in (plain, one_copy):
        add_episodes(buffer, [[10, 25], [8, 30]], finish=False)  # the last episode of each env is running
        episodes = []
        for episode_id, length in ((100, 12), (101, 1), (102, 20)):
            label = np.stack([np.full(length + 1, episode_id), np.arange(length + 1)], axis=1).astype(np.float32)
            episodes.append(({"observation": label, "achieved_goal": label}, np.zeros((length, 1), np.float32)))
        buffer.add_episodes(episodes)  # the running episodes move after the demonstrations
        with pytest.warns(UserWarning, match="ended early"):
            buffer.truncate_last_trajectory()
    assert_same_samples(plain, one_copy)
    loaded = pickle.loads(pickle.dumps(one_copy))
    assert loaded.end_goals.keys() == one_copy.end_goals.keys()
    assert_same_samples(plain, loaded)


def image_episodes(n_episodes: int, length: int, shape: tuple[int, ...], seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    return [rng.integers(0, 256, (length + 1, *shape), dtype=np.uint8) for _ in range(n_episodes)]


def image_spaces(shape: tuple[int, ...]) -> tuple[spaces.Dict, spaces.Box]:
    image = spaces.Box(0, 255, shape, np.uint8)
    return spaces.Dict({"observation": image, "achieved_goal": image, "desired_goal": image}), spaces.Box(-1, 1, (2,))


def fill_with_images(buffer: GCSLReplayBuffer, episodes: list[np.ndarray]) -> None:
    for images in episodes:
        for t in range(len(images) - 1):
            obs = {"observation": images[t : t + 1], "achieved_goal": images[t : t + 1]}
            next_obs = {"observation": images[t + 1 : t + 2], "achieved_goal": images[t + 1 : t + 2]}
            obs["desired_goal"] = next_obs["desired_goal"] = images[-1:]
            done = np.array([t == len(images) - 2])
            buffer.add(obs, next_obs, np.full((1, 2), t / 100), np.zeros(1), done, [{}])


@pytest.mark.parametrize("shape", [(84, 84, 3), (3, 84, 84)], ids=["HWC", "CHW (VecTransposeImage)"])
def test_relabeled_images_are_the_stored_future_images(shape):
    episodes = image_episodes(6, 9, shape)
    buffer = GCSLReplayBuffer(40, *image_spaces(shape), device="cpu", achieved_goal_key="observation")
    fill_with_images(buffer, episodes)  # 54 steps in 40 rows: the first episodes are (partly) overwritten
    # every image (first frame excluded) identifies its episode and time step
    where = {images[t].tobytes(): (e, t) for e, images in enumerate(episodes) for t in range(len(images))}
    samples, next_samples = buffer.sample_with_next(1024)
    states = samples.observations["observation"].numpy()
    goals = samples.observations["desired_goal"].numpy()
    assert states.dtype == goals.dtype == np.uint8 and states.shape == (1024, *shape)
    for state, goal, horizon, next_goal in zip(
        states, goals, samples.horizons.numpy(), next_samples.achieved_goals, strict=True
    ):
        (episode, t), (goal_episode, goal_t) = where[state.tobytes()], where[goal.tobytes()]
        assert goal_episode == episode and goal_t == t + horizon, "the goal is the stored image h steps later"
        np.testing.assert_array_equal(next_goal, episodes[episode][t + 1])
    assert sorted(where[goal.tobytes()][1] for goal in goals)[-1] == 9, "last next observations are sampled too"
    np.testing.assert_array_equal(samples.observations["achieved_goal"].numpy(), states)


@pytest.mark.parametrize("shape", [(84, 84, 3), (3, 84, 84)], ids=["HWC", "CHW"])
def test_bytes_per_transition_one_image_plus_action(shape):
    observation_space, action_space = image_spaces(shape)
    n_episodes, length = 40, 50
    buffer_size = n_episodes * length
    buffer = GCSLReplayBuffer(buffer_size, observation_space, action_space, device="cpu", achieved_goal_key="observation")
    fill_with_images(buffer, image_episodes(n_episodes, length, shape))
    assert buffer.full and len(buffer.end_goals) == n_episodes
    stored = sum(array.nbytes for array in buffer.observations.values())
    stored += sum(array.nbytes for array in buffer.end_goals.values())
    stored += sum(value.nbytes for value in vars(buffer).values() if isinstance(value, np.ndarray))
    raw = int(np.prod(shape)) + 2 * 4  # one uint8 image and a float32 action
    assert stored / buffer_size <= 1.05 * raw
    # the default buffer stores the image three times (observation, achieved goal, next achieved goal)
    plain = GCSLReplayBuffer(buffer_size, observation_space, action_space, device="cpu")
    plain_stored = sum(array.nbytes for array in plain.observations.values()) + plain.next_achieved_goals.nbytes
    assert plain_stored > 2.9 * raw * buffer_size


@pytest.mark.parametrize(
    "key, space, error, match",
    [
        ("image", None, ValueError, "is not a key of the observation space"),
        ("desired_goal", None, ValueError, "names a goal key"),
        ("achieved_goal", None, ValueError, "names a goal key"),
        (3, None, TypeError, "must be None or an observation key"),
        ("observation", spaces.Box(0, 255, (84, 84, 4), np.uint8), ValueError, "shape"),
        ("observation", spaces.Box(0, 1, (84, 84, 3), np.float32), ValueError, "dtype"),
        ("observation", spaces.Discrete(3), TypeError, "must be a Box"),
    ],
)
def test_bad_achieved_goal_key(key, space, error, match):
    observation_space, action_space = image_spaces((84, 84, 3))
    if space is not None:
        observation_space = spaces.Dict({**observation_space.spaces, "observation": space})
    with pytest.raises(error, match=match):
        GCSLReplayBuffer(10, observation_space, action_space, device="cpu", achieved_goal_key=key)
