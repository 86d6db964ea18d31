"""
2D room navigation (paper Section 5.1 / Appendix A.3): a point mass in four rooms, ``GoalFourRooms-v0``.

Layout: a 1.2 m x 1.2 m arena (x, y in [-0.6, 0.6]) split into four 0.6 m rooms by a wall cross along x = 0
and y = 0. Each of the four wall arms has a 0.2 m doorway centred 0.3 m from the middle, so every room
connects to its two neighbours (the diagonal room is two doorways away). Walls are MuJoCo box geoms and the
agent is a sphere of radius 0.03 m on two slide joints: the walls block it through real contacts, which
are frictionless (``condim=1``) so that it slides along a wall instead of sticking to it.

Control: each action dimension drives a motor on one slide joint (2-D force control; Box [-1, 1]^2),
resisted by viscous joint damping, so the mass accelerates towards a terminal speed of 1 m/s per axis
("acceleration control" of the paper). One action lasts 5 simulator steps of 10 ms (``dt`` = 0.05 s), so it
moves the mass by up to ~0.05 m per axis; the implicit integrator keeps the stiff damping stable.

Why position only: the mass (5 g) against a damping of 1 N s/m gives a 5 ms velocity time constant,
a tenth of an action, so the velocity left from one action has almost no effect on the next step. The state is
therefore (very nearly) Markov in the position alone, which is the paper's 2-D state; velocity is not observed.

Horizon and reachability: the farthest goals (top-right room, through two doorways, ~1.4 m of path) are
well inside the 50-step horizon: the scripted waypoint controller
``sb3_gcsl.envs.scripted.FourRoomsScriptedPolicy`` reaches the sampled goals within it
(``tests/test_env_four_rooms.py::test_scripted_controller_reaches_goals``).

The authors' env (github dibyaghosh/room_world, a point of 4 g on slide joints with damping 1 and motors of gear 0.3,
0.05 s per action) is the same kind of nearly-position control, three times slower: 0.3 m/s, at most 0.015 m per
axis per action. Within 50 steps that moves at most 0.75 m per axis, so goals in the far corners of the top-right
room (1.2 m of path from the start, more than 0.75 m along each axis) cannot be reached at all. ``max_speed=0.3``
reproduces that speed; it lowers GCSL's success (docs/RESULTS.md, ``python -m benchmarks ablation``), so the
default keeps 1 m/s, where every goal is reachable.

Start: (-0.3, -0.3) in the bottom-left room plus uniform noise of +-0.02 m per axis.
Goals: uniform over the free space of all four rooms (the positions the centre of the mass can occupy,
doorways included), by rejection sampling. Success: final distance to the goal < 0.08 m.
"""

import numpy as np

from sb3_gcsl.envs.mujoco_base import MujocoGoalEnv, wall_geoms_xml

ARENA_HALF_SIZE = 0.6
WALL_HALF_THICKNESS = 0.02
DOOR_HALF_WIDTH = 0.1
# Doorway centres along each wall arm (distance from the middle of the arena).
DOOR_OFFSET = 0.3
AGENT_RADIUS = 0.03
START_POSITION = (-0.3, -0.3)
START_NOISE = 0.02
# Largest displacement per axis of one step at full action (terminal speed 1 m/s x dt 0.05 s).
MAX_STEP_DISPLACEMENT = 0.05


def wall_boxes() -> list[tuple[float, float, float, float]]:
    """The outer walls and the wall cross with its four doorways, as ``(x, y, x half-size, y half-size)`` boxes."""
    outer = ARENA_HALF_SIZE + WALL_HALF_THICKNESS
    span = ARENA_HALF_SIZE + 2 * WALL_HALF_THICKNESS
    boxes = [
        (0.0, outer, span, WALL_HALF_THICKNESS),
        (0.0, -outer, span, WALL_HALF_THICKNESS),
        (outer, 0.0, WALL_HALF_THICKNESS, span),
        (-outer, 0.0, WALL_HALF_THICKNESS, span),
    ]
    # Each wall arm runs from the centre to the outer wall, broken by the doorway: [0, d - w] and [d + w, A].
    inner_half = (DOOR_OFFSET - DOOR_HALF_WIDTH) / 2
    outer_half = (ARENA_HALF_SIZE - DOOR_OFFSET - DOOR_HALF_WIDTH) / 2
    outer_centre = ARENA_HALF_SIZE - outer_half
    for sign in (-1.0, 1.0):
        boxes += [
            (0.0, sign * inner_half, WALL_HALF_THICKNESS, inner_half),
            (0.0, sign * outer_centre, WALL_HALF_THICKNESS, outer_half),
            (sign * inner_half, 0.0, inner_half, WALL_HALF_THICKNESS),
            (sign * outer_centre, 0.0, outer_half, WALL_HALF_THICKNESS),
        ]
    return boxes


def _wall_geoms() -> str:
    return wall_geoms_xml(wall_boxes(), z=0.0, half_height=0.05)


FOUR_ROOMS_XML_TEMPLATE = f"""
<mujoco model="four_rooms">
  <option timestep="0.01" gravity="0 0 0" integrator="implicitfast"/>
  <visual><headlight ambient="0.5 0.5 0.5"/></visual>
  <default>
    <geom condim="1" contype="1" conaffinity="1"/>
    <default class="wall"><geom type="box" rgba="0.35 0.35 0.45 1"/></default>
  </default>
  <worldbody>
    <camera name="top" pos="0 0 1" orthographic="true" fovy="1.3"/>
    <geom name="floor" type="plane" pos="0 0 -0.05" size="0.7 0.7 0.01" rgba="0.9 0.9 0.85 1" contype="0" conaffinity="0"/>
{_wall_geoms()}
    <site name="goal" type="cylinder" pos="0 0 -0.04" size="0.08 0.001" rgba="0.2 0.8 0.2 0.6"/>
    <body name="agent">
      <joint name="slide_x" type="slide" axis="1 0 0" damping="1"/>
      <joint name="slide_y" type="slide" axis="0 1 0" damping="1"/>
      <geom name="agent" type="sphere" size="{AGENT_RADIUS}" mass="0.005" rgba="0.2 0.4 0.9 1"/>
    </body>
  </worldbody>
  <actuator>
    <motor joint="slide_x" gear="{{gear}}" ctrlrange="-1 1" ctrllimited="true"/>
    <motor joint="slide_y" gear="{{gear}}" ctrlrange="-1 1" ctrllimited="true"/>
  </actuator>
</mujoco>
"""


def in_free_space(position: np.ndarray) -> np.ndarray:
    """
    Whether the agent's centre fits at ``position`` without touching a wall; vectorised.

    The wall ends are treated as square (a little conservative at the four doorway corners).

    :param position: (x, y) position(s), shape (..., 2)
    :return: boolean array of shape (...)
    """
    x, y = np.moveaxis(np.asarray(position), -1, 0)
    limit = ARENA_HALF_SIZE - AGENT_RADIUS
    clearance = WALL_HALF_THICKNESS + AGENT_RADIUS
    passage = DOOR_HALF_WIDTH - AGENT_RADIUS

    def clear_of_wall_arms(across: np.ndarray, along: np.ndarray) -> np.ndarray:
        # The arms along an axis: off the wall, or inside one of its two doorway passages.
        return (np.abs(across) >= clearance) | (np.abs(np.abs(along) - DOOR_OFFSET) <= passage)

    return (np.abs(x) <= limit) & (np.abs(y) <= limit) & clear_of_wall_arms(x, y) & clear_of_wall_arms(y, x)


class GoalFourRoomsEnv(MujocoGoalEnv):
    """
    Point mass navigating four connected rooms to a goal position (paper's "2D room navigation").

    State = achieved goal = desired goal space = (x, y) position; see the module docstring for the
    physics and the reasons behind it.

    :param distance_threshold: success radius in metres (paper: 0.08)
    :param render_mode: ``None`` or ``"rgb_array"`` (top-down orthographic view)
    :param width: width in pixels of rendered frames (84 as the paper's image experiments)
    :param height: height in pixels of rendered frames
    :param max_speed: terminal speed per axis at full action, in m/s (1: 0.05 m per step; the authors' env: 0.3)
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
        distance_threshold: float = 0.08,
        render_mode: str | None = None,
        width: int = 84,
        height: int = 84,
        max_speed: float = 1.0,
    ) -> None:
        if not max_speed > 0:
            raise ValueError(f"max_speed must be positive, got {max_speed}")
        bound = np.full(2, ARENA_HALF_SIZE)
        super().__init__(
            # The damping of 1 N s/m turns the motor force gear * action into a terminal speed of gear * action m/s
            model_xml=FOUR_ROOMS_XML_TEMPLATE.replace("{gear}", repr(float(max_speed))),
            frame_skip=5,
            state_low=-bound,
            state_high=bound,
            goal_dims=slice(0, 2),
            distance_threshold=distance_threshold,
            render_mode=render_mode,
            width=width,
            height=height,
        )

    def _apply_action(self, action: np.ndarray) -> None:
        self.data.ctrl[:] = action

    def _reset_state(self) -> None:
        self.data.qpos[:] = np.asarray(START_POSITION) + self.np_random.uniform(-START_NOISE, START_NOISE, size=2)

    def _sample_goal(self) -> np.ndarray:
        limit = ARENA_HALF_SIZE - AGENT_RADIUS
        while True:
            goal = self.np_random.uniform(-limit, limit, size=2)
            if in_free_space(goal):
                return goal.astype(np.float32)

    def _get_state(self) -> np.ndarray:
        return self.data.qpos.astype(np.float32)

    def _set_state(self, state: np.ndarray) -> None:
        self.data.qpos[:] = state

    def _wall_boxes(self) -> list[tuple[float, float, float, float]]:
        return wall_boxes()
