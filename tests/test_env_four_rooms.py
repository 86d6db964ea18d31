import gymnasium as gym
import numpy as np
import pytest

from sb3_gcsl.envs import four_rooms
from sb3_gcsl.envs.four_rooms import GoalFourRoomsEnv, in_free_space
from sb3_gcsl.envs.scripted import FourRoomsScriptedPolicy
from tests.gl_backend import NO_GL_REASON
from tests.goal_env_checks import check_goal_env_api, check_seeding

ENV_ID = "GoalFourRooms-v0"


def rollout(env: gym.Env, policy: FourRoomsScriptedPolicy, seed: int) -> tuple[list[float], list[dict]]:
    obs, _ = env.reset(seed=seed)
    rewards, infos, done = [], [], False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy.predict(obs)[0])
        assert not terminated
        rewards.append(reward)
        infos.append(info)
        done = truncated
    return rewards, infos


def test_check_env_and_spaces():
    check_goal_env_api(ENV_ID, state_dim=2)


def test_start_and_seeding():
    first, other = check_seeding(ENV_ID)
    for start in (first[0], other[0]):
        assert np.abs(start - four_rooms.START_POSITION).max() <= four_rooms.START_NOISE


def test_goals_cover_every_room_in_free_space():
    env = GoalFourRoomsEnv()
    goals = np.array([env.reset(seed=seed)[0]["desired_goal"] for seed in range(400)])
    assert in_free_space(goals).all()
    rooms = (goals[:, 0] >= 0).astype(int) + 2 * (goals[:, 1] >= 0)
    # Uniform over the free space: about a quarter in each room.
    assert np.all(np.bincount(rooms, minlength=4) > 70)
    limit = four_rooms.ARENA_HALF_SIZE - four_rooms.AGENT_RADIUS
    assert np.abs(goals).max() > limit - 0.02
    # Free space excludes the walls and includes the doorways.
    assert not in_free_space(np.array([[0.0, 0.1], [-0.1, 0.0], [0.0, 0.59], [0.3, -0.6]])).any()
    assert in_free_space(np.array([[0.0, 0.3], [0.0, -0.3], [0.3, 0.0], [-0.3, 0.0]])).all()


def test_scripted_controller_reaches_goals():
    env = gym.make(ENV_ID)
    policy = FourRoomsScriptedPolicy()
    # Measured: 1000 of 1000 goals; 50 goals (one outside the success radius would be 98%) with margin.
    successes = [rollout(env, policy, seed)[1][-1]["is_success"] for seed in range(50)]
    assert np.mean(successes) >= 0.95
    # Batched observations (as from a VecEnv) give the same actions.
    obs = {key: np.stack([value, value + 0.1]) for key, value in env.reset(seed=0)[0].items()}
    actions, _ = policy.predict(obs)
    assert actions.shape == (2, 2)
    np.testing.assert_allclose(actions[0], policy.predict({key: value[0] for key, value in obs.items()})[0])


def test_compute_reward_vectorised_and_consistent():
    env = GoalFourRoomsEnv()
    rng = np.random.default_rng(0)
    achieved, desired = rng.uniform(-0.6, 0.6, (2, 100, 2)).astype(np.float32)
    desired[:30] = achieved[:30] + 0.05  # distance 0.07 < 0.08: inside the epsilon-ball
    rewards = env.compute_reward(achieved, desired, None)
    distances = env.compute_distance(achieved, desired)
    assert rewards.shape == (100,) and rewards.dtype == np.float32
    np.testing.assert_array_equal(rewards, np.where(distances < 0.08, 0.0, -1.0))
    assert np.all(rewards[:30] == 0.0) and rewards[30:].mean() < -0.9
    assert env.compute_reward(achieved[0], desired[0], {}) == rewards[0]
    # Along an episode: step reward, is_success and distance all agree with compute_reward.
    wrapped = gym.make(ENV_ID)
    step_rewards, infos = rollout(wrapped, FourRoomsScriptedPolicy(), seed=1)
    assert infos[-1]["is_success"]
    for reward, info in zip(step_rewards, infos, strict=True):
        assert reward == (0.0 if info["is_success"] else -1.0)
        assert info["is_success"] == (info["distance"] < 0.08)


# Where the agent's centre stops against a wall: one wall half-thickness plus its radius off the cross,
# one radius inside the outer walls.
CROSS_STOP = four_rooms.WALL_HALF_THICKNESS + four_rooms.AGENT_RADIUS
OUTER_STOP = four_rooms.ARENA_HALF_SIZE - four_rooms.AGENT_RADIUS


@pytest.mark.parametrize(
    ("start", "action", "axis", "stop"),
    [
        ((-0.15, -0.1), (1.0, 0.0), 0, -CROSS_STOP),  # into the vertical arm x = 0 (no doorway at y = -0.1)
        ((-0.1, -0.15), (0.0, 1.0), 1, -CROSS_STOP),  # into the horizontal arm y = 0
        ((0.15, 0.45), (-1.0, 0.0), 0, CROSS_STOP),  # into the vertical arm from the top-right room
        ((0.5, 0.3), (1.0, 0.0), 0, OUTER_STOP),  # into the outer wall x = 0.6
    ],
)
def test_walls_block_motion(start, action, axis, stop):
    env = GoalFourRoomsEnv()
    env.reset(seed=0)
    env.data.qpos[:] = start  # the next mj_step computes everything else from it
    for _ in range(20):
        obs, *_ = env.step(np.array(action, dtype=np.float32))
    # Stopped against the wall (penetration within a few millimetres), not through it.
    assert abs(obs["observation"][axis] - stop) < 0.005


def test_bad_arguments():
    with pytest.raises(ValueError, match="render_mode"):
        GoalFourRoomsEnv(render_mode="human")
    with pytest.raises(ValueError, match="distance_threshold"):
        GoalFourRoomsEnv(distance_threshold=0.0)
    with pytest.raises(ValueError, match="width and height"):
        GoalFourRoomsEnv(width=0)
    with pytest.raises(ValueError, match="max_speed"):
        GoalFourRoomsEnv(max_speed=0.0)


@pytest.mark.parametrize("max_speed", [1.0, 0.3])
def test_step_size_follows_max_speed(max_speed):
    """At full action the mass moves max_speed * dt per axis (0.05 m at 1 m/s; 0.015 m in the authors' env)."""
    env = GoalFourRoomsEnv(max_speed=max_speed)
    obs, _ = env.reset(seed=0)
    start = obs["observation"].copy()
    for _ in range(4):
        obs, *_ = env.step(np.ones(2, dtype=np.float32))
    step = (obs["observation"] - start) / 4
    assert np.allclose(step, max_speed * env.dt, rtol=0.05)


@pytest.mark.skipif(NO_GL_REASON is not None, reason=str(NO_GL_REASON))
def test_render():
    env = gym.make(ENV_ID, render_mode="rgb_array", width=64, height=48)
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (48, 64, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # walls, agent and goal marker are visible, not a blank image
    env.step(np.ones(2, dtype=np.float32))
    assert not np.array_equal(env.render(), frame)
    env.close()
    env.close()  # closing twice is allowed
