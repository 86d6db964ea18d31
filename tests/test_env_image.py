"""The image versions of the paper's tasks (sb3_gcsl.envs.image)."""

import warnings

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import sb3_gcsl.envs  # noqa: F401  (registers the envs)
from sb3_gcsl.envs.image import GoalImageEnv, resize_image
from tests.gl_backend import NO_GL_REASON

needs_gl = pytest.mark.skipif(NO_GL_REASON is not None, reason=str(NO_GL_REASON))
# MuJoCo renders need an OpenGL backend; Lunar Lander renders with pygame
IMAGE_ENVS = [
    pytest.param("GoalFourRoomsImage-v0", 0.08, marks=needs_gl),
    pytest.param("GoalPusherImage-v0", 0.05, marks=needs_gl),
    ("GoalLunarLanderImage-v0", 0.08),
    ("GoalLunarLanderContinuousImage-v0", 0.08),
]


def seeded_images(env_id: str, seed: int) -> np.ndarray:
    env = gym.make(env_id)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    images = [obs["observation"], obs["desired_goal"]]
    images += [env.step(env.action_space.sample())[0]["observation"] for _ in range(5)]
    env.close()
    return np.array(images)


@pytest.mark.parametrize("env_id, threshold", IMAGE_ENVS)
def test_image_env_api_and_seeding(env_id, threshold):
    env = gym.make(env_id)
    assert env.spec.max_episode_steps == 50
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    # Lunar Lander's state has infinite position bounds (its state env's docstring says why)
    assert [str(w.message) for w in caught if "infinity" not in str(w.message)] == []
    sb3_check_env(env.unwrapped, warn=False)
    obs, info = env.reset(seed=0)
    image = gym.spaces.Box(0, 255, (84, 84, 3), np.uint8)
    for key in ("observation", "achieved_goal", "desired_goal"):
        assert env.observation_space[key] == image and obs[key].dtype == np.uint8 and obs[key].shape == (84, 84, 3)
    np.testing.assert_array_equal(obs["observation"], obs["achieved_goal"])
    assert not np.array_equal(obs["observation"], obs["desired_goal"])
    assert env.unwrapped.achieved_goal_key == "observation"
    assert env.unwrapped.distance_threshold == threshold
    # success and distance come from the state task, with its threshold
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    state_obs = env.unwrapped.state_env._get_obs() if "Lunar" in env_id else env.unwrapped.state_env._get_obs_and_info()[0]
    expected = env.unwrapped.state_env._goal_info(state_obs["achieved_goal"], state_obs["desired_goal"])
    assert info == expected and reward == float(expected["is_success"]) - 1.0 and not (terminated or truncated)
    first, again, other = seeded_images(env_id, 3), seeded_images(env_id, 3), seeded_images(env_id, 4)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    env.close()


@needs_gl
@pytest.mark.parametrize("env_id", ["GoalFourRoomsImage-v0", "GoalPusherImage-v0"])
def test_mujoco_goal_image_is_the_render_at_the_goal_state(env_id):
    env = gym.make(env_id)
    obs, _ = env.reset(seed=1)
    state_env = env.unwrapped.state_env
    state = state_env._get_state()
    # Put the sim at the goal state by hand: its render is the goal image, and no goal marker is drawn
    state_env._set_state(state_env.goal)
    mujoco.mj_forward(state_env.model, state_env.data)
    np.testing.assert_array_equal(state_env.render(), obs["desired_goal"])
    state_env._set_state(state)
    mujoco.mj_forward(state_env.model, state_env.data)
    np.testing.assert_array_equal(state_env.render(), obs["observation"])  # the goal marker is hidden
    env.close()


def test_lunar_lander_state_key_and_goal_image():
    env = gym.make("GoalLunarLanderImage-v0")
    obs, _ = env.reset(seed=2)
    state_env = env.unwrapped.state_env
    np.testing.assert_array_equal(obs["state"], state_env._state)
    assert env.observation_space["state"].shape == (8,)
    # rendering the goal leaves the simulation where it was
    position = tuple(state_env.lander_env.lander.position)
    goal_image = env.unwrapped._render(state_env._goal)
    np.testing.assert_array_equal(goal_image, obs["desired_goal"])
    assert tuple(state_env.lander_env.lander.position) == position
    env.close()


def test_resize_image_is_an_area_average():
    frame = np.arange(4 * 6 * 3, dtype=np.uint8).reshape(4, 6, 3)
    small = resize_image(frame, 2, 3)
    np.testing.assert_array_equal(small[0, 0], np.floor(frame[:2, :2].reshape(-1, 3).mean(0) + 0.5).astype(np.uint8))
    assert resize_image(frame, 4, 6) is frame
    with pytest.raises(ValueError, match="only shrinks"):
        resize_image(frame, 8, 6)


def test_image_env_errors():
    with pytest.raises(ValueError, match="task must be one of"):
        GoalImageEnv("maze")
    with pytest.raises(ValueError, match="image_size"):
        GoalImageEnv("lunar_lander", image_size=0)
    with pytest.raises(ValueError, match="render_mode"):
        GoalImageEnv("lunar_lander", render_mode="human")


def test_gcsl_stores_each_image_once_by_default():
    from sb3_gcsl import GCSL
    from sb3_gcsl.common.torch_layers import GoalImageExtractor

    model = GCSL("MultiInputPolicy", "GoalLunarLanderImage-v0", buffer_size=200, policy_kwargs=dict(net_arch=[16]))
    assert model.replay_buffer_kwargs == {"achieved_goal_key": "observation"}
    assert set(model.replay_buffer.observations) == {"observation", "state"}
    assert model.replay_buffer.observations["observation"].shape == (200, 1, 3, 84, 84)  # after VecTransposeImage
    assert isinstance(model.policy.features_extractor, GoalImageExtractor)
    # replay_buffer_kwargs decides when it names the key
    explicit = GCSL(
        "MultiInputPolicy", "GoalLunarLanderImage-v0", buffer_size=50, replay_buffer_kwargs=dict(achieved_goal_key=None)
    )
    assert explicit.replay_buffer.achieved_goal_key is None and "achieved_goal" in explicit.replay_buffer.observations
