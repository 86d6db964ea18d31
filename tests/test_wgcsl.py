"""WGCSL (sb3_gcsl.WGCSL): the buffer's next states, the value targets, the weights, save / load and short runs."""

import numpy as np
from gymnasium import spaces

from sb3_gcsl import GCSLReplayBuffer

STEP = np.array([1.0, 0.0], dtype=np.float32)  # from a state to the next one
GOAL_SPACE = spaces.Box(-100.0, 100.0, (2,), np.float32)
OBS_SPACE = spaces.Dict({"observation": GOAL_SPACE, "achieved_goal": GOAL_SPACE, "desired_goal": GOAL_SPACE})


def fill(buffer: GCSLReplayBuffer, lengths: list[list[int]]) -> None:
    """
    Store episodes of the given lengths, one list per env column (the same number of steps in each): the state of step t
    of episode e in column c is (t, 10 c + e), as observation and as achieved goal.
    """
    schedules = [
        [(t, 10 * c + e, t == n - 1) for e, n in enumerate(column) for t in range(n)] for c, column in enumerate(lengths)
    ]
    for step in range(len(schedules[0])):
        state = np.array([column[step][:2] for column in schedules], dtype=np.float32)
        obs = {"observation": state, "achieved_goal": state, "desired_goal": np.zeros_like(state)}
        next_obs = {key: value + STEP for key, value in obs.items()}
        done = np.array([column[step][2] for column in schedules])
        buffer.add(obs, next_obs, np.zeros((len(lengths), 2)), np.zeros(len(lengths)), done, [{}] * len(lengths))


def test_sample_with_next():
    # 2 columns of 9 rows for 11 steps: rows wrap around and the first episodes are partly overwritten
    buffer = GCSLReplayBuffer(18, OBS_SPACE, spaces.Box(-1.0, 1.0, (2,)), n_envs=2, relabel_discount=0.9)
    lengths = [[4, 3, 4], [1, 5, 5]]
    fill(buffer, lengths)
    batch, following = buffer.sample_with_next(2000)
    states = batch.observations["observation"].numpy()
    horizons = batch.horizons.numpy()
    has_next = following.has_next.numpy()
    last_step = np.array([t == lengths[int(code) // 10][int(code) % 10] - 1 for t, code in states])
    assert has_next.dtype == np.bool_
    np.testing.assert_array_equal(has_next, ~last_step)
    assert last_step.any() and (horizons[last_step] == 1).all()  # a last step relabels only with its next state
    # s_{t+1} is the next step of the same episode, wherever the rows wrapped, with the same goal
    np.testing.assert_array_equal(following.observations["observation"].numpy()[has_next], states[has_next] + STEP)
    np.testing.assert_array_equal(following.observations["desired_goal"].numpy(), batch.observations["desired_goal"].numpy())
    # unnormalized goals: the relabeled goal h steps after s_t, and the achieved goal of s_{t+1}
    np.testing.assert_array_equal(following.goals, states + np.stack([horizons, 0 * horizons], axis=1))
    np.testing.assert_array_equal(following.achieved_goals, states + STEP)
    np.testing.assert_allclose(batch.weights.numpy(), 0.9**horizons, rtol=1e-6)
