"""The paper's goal-reaching tasks as gymnasium environments.

Importing this module registers exactly these ids (horizon 50, as in the paper):

- ``GoalFourRooms-v0``: point mass in four rooms (MuJoCo)
- ``GoalPusher-v0``: end effector pushing a puck (MuJoCo)
- ``GoalLunarLander-v0``: goal-conditioned Box2D Lunar Lander, ``Discrete(4)`` actions
- ``GoalLunarLanderContinuous-v0``: the same with ``Box(2)`` actions
- ``GoalFourRoomsImage-v0``, ``GoalPusherImage-v0``, ``GoalLunarLanderImage-v0``, ``GoalLunarLanderContinuousImage-v0``:
  the same tasks observed through 84x84x3 uint8 images, with image goals (:mod:`sb3_gcsl.envs.image`)

Use them from the command line with ``--gym-packages sb3_gcsl.envs`` (rl_zoo3) or ``import sb3_gcsl.envs``.
"""

from gymnasium.envs.registration import register

from sb3_gcsl.common.horizon import DEFAULT_HORIZON

GOAL_ENV_HORIZON = DEFAULT_HORIZON  # the paper's T

register(id="GoalFourRooms-v0", entry_point="sb3_gcsl.envs.four_rooms:GoalFourRoomsEnv", max_episode_steps=GOAL_ENV_HORIZON)
register(id="GoalPusher-v0", entry_point="sb3_gcsl.envs.pusher:GoalPusherEnv", max_episode_steps=GOAL_ENV_HORIZON)
register(
    id="GoalLunarLander-v0",
    entry_point="sb3_gcsl.envs.lunar_lander:GoalLunarLanderEnv",
    max_episode_steps=GOAL_ENV_HORIZON,
    kwargs={"continuous": False},
)
register(
    id="GoalLunarLanderContinuous-v0",
    entry_point="sb3_gcsl.envs.lunar_lander:GoalLunarLanderEnv",
    max_episode_steps=GOAL_ENV_HORIZON,
    kwargs={"continuous": True},
)
for _task, _name in (
    ("four_rooms", "GoalFourRoomsImage-v0"),
    ("pusher", "GoalPusherImage-v0"),
    ("lunar_lander", "GoalLunarLanderImage-v0"),
    ("lunar_lander_continuous", "GoalLunarLanderContinuousImage-v0"),
):
    register(
        id=_name, entry_point="sb3_gcsl.envs.image:GoalImageEnv", max_episode_steps=GOAL_ENV_HORIZON, kwargs={"task": _task}
    )
