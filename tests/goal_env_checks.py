"""Checks shared by the tests of the MuJoCo goal envs."""

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.utils.env_checker import check_env

from tests.gl_backend import NO_GL_REASON


def check_goal_env_api(env_id: str, state_dim: int) -> None:
    """
    gymnasium's checker passes without warnings; 50-step episodes; Box [-1, 1]^2 actions; float32 Dict observations
    whose state is its achieved goal; ``is_success`` and ``distance`` in the reset info.

    :param env_id: registered env id
    :param state_dim: size of the observation and of both goals
    """
    env = gym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped, skip_render_check=NO_GL_REASON is not None)
    assert [str(w.message) for w in caught] == []
    assert env.spec.max_episode_steps == 50
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    obs, info = env.reset(seed=0)
    assert set(obs) == {"observation", "achieved_goal", "desired_goal"}
    assert all(value.shape == (state_dim,) and value.dtype == np.float32 for value in obs.values())
    np.testing.assert_array_equal(obs["observation"], obs["achieved_goal"])
    assert isinstance(info["is_success"], bool) and isinstance(info["distance"], float)
    env.close()


def seeded_trajectory(env_id: str, seed: int) -> np.ndarray:
    """
    :param env_id: registered env id
    :param seed: seed of the reset and of the random actions
    :return: the start state, the goal and 10 states under random actions
    """
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    states = [obs["observation"], obs["desired_goal"]]
    states += [env.step(env.action_space.sample())[0]["observation"] for _ in range(10)]
    return np.array(states)


def check_seeding(env_id: str) -> tuple[np.ndarray, np.ndarray]:
    """
    Same seed, same trajectory; another seed, another one.

    :param env_id: registered env id
    :return: the trajectories of seeds 3 and 4
    """
    first, again, other = seeded_trajectory(env_id, 3), seeded_trajectory(env_id, 3), seeded_trajectory(env_id, 4)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    return first, other
