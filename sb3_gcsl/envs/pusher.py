"""
Robotic pushing (paper Section 5.1 / Appendix A.3): an end effector pushes a puck to a goal, ``GoalPusher-v0``.

Model (MJCF below, no robot meshes): the end effector ("hand") is a sphere of radius 0.015 m on two slide
joints at the puck's mid-height, driven by stiff, critically damped position actuators (a servo, like the
Sawyer's mocap-driven end effector of the authors' environment). The puck is a free body (a cylinder of
radius 0.04 m, 100 g) resting on a table with Coulomb friction, so it slides when pushed and stops
within 0.2 mm (measured) after the hand lets go. The hand only touches the puck (not the table or the walls).

Play area: the authors' ranges, x in [-0.2, 0.2] and y in [0.5, 0.7] (40 cm x 20 cm), are the positions of
the *centres* of hand and puck. The walls stand one puck radius outside that box, so the puck's centre can
reach every point of it and no further; the hand's servo target is clipped to the same box.

Control: end-effector position control as the authors': an action in [-1, 1]^2 moves the servo target to
the current hand position plus 0.02 m per unit action (clipped to the box), then 20 simulator steps of
5 ms run (``dt`` = 0.1 s). The servo (natural frequency 60 rad/s) covers 97% of a full 2 cm step within
the action and is nearly at rest again, so the hand position is the whole control state (the servo
target is not a hidden variable).

State = achieved goal = (hand x, hand y, puck x, puck y). Start: hand at (-0.19, 0.51) +- 0.005 m and puck at
(-0.13, 0.57) +- 0.01 m per axis, i.e. both in the bottom-left corner without touching (centres >= 0.063 m
apart, contact at 0.055 m). Goals: hand and puck goal positions uniform over the box, rejecting the few
overlapping pairs (hand inside the puck), which no state can reach. Success: the *puck* is within 0.05 m of
the goal puck position (``compute_distance`` uses the puck coordinates only); the hand goal is part of the
goal (as in the paper) but not of success.

Reachability: a scripted pusher (``sb3_gcsl.envs.scripted.PusherScriptedPolicy``) that walks the hand around
the puck to the side opposite the goal and pushes it along the line to the goal ends within the success
radius for 1000 of 1000 sampled goals (entering it after at most 27 steps of 50), and for every point of a
5 x 3 grid over the box, corners included, so no part of the goal box needs to be excluded.
"""

import numpy as np

from sb3_gcsl.envs.mujoco_base import MujocoGoalEnv, wall_geoms_xml

AREA_LOW = np.array([-0.2, 0.5])
AREA_HIGH = np.array([0.2, 0.7])
PUCK_RADIUS = 0.04
PUCK_HALF_HEIGHT = 0.02
HAND_RADIUS = 0.015
# Centre distance at which hand and puck touch.
CONTACT_DISTANCE = PUCK_RADIUS + HAND_RADIUS
ACTION_SCALE = 0.02
HAND_START = np.array([-0.19, 0.51])
HAND_START_NOISE = 0.005
PUCK_START = np.array([-0.13, 0.57])
PUCK_START_NOISE = 0.01


def wall_boxes() -> list[tuple[float, float, float, float]]:
    """Walls whose inner faces lie one puck radius outside the play area, as ``(x, y, x half-size, y half-size)``."""
    half_thickness = 0.01
    centre = (AREA_LOW + AREA_HIGH) / 2
    half_inner = (AREA_HIGH - AREA_LOW) / 2 + PUCK_RADIUS
    offset = half_inner + half_thickness
    span = half_inner + 2 * half_thickness
    boxes = [
        (centre[0], centre[1] - offset[1], span[0], half_thickness),
        (centre[0], centre[1] + offset[1], span[0], half_thickness),
        (centre[0] - offset[0], centre[1], half_thickness, span[1]),
        (centre[0] + offset[0], centre[1], half_thickness, span[1]),
    ]
    return [(float(x), float(y), float(sx), float(sy)) for x, y, sx, sy in boxes]


def _wall_geoms() -> str:
    return wall_geoms_xml(wall_boxes(), z=0.03, half_height=0.03)


# Collision bits: table and walls (1) touch the puck; the hand (2) touches only the puck (conaffinity 3).
PUSHER_XML = f"""
<mujoco model="pusher">
  <option timestep="0.005" integrator="implicitfast"/>
  <visual><headlight ambient="0.5 0.5 0.5"/></visual>
  <default>
    <geom contype="1" conaffinity="1" friction="0.5 0.005 0.0001"/>
    <default class="wall"><geom type="box" rgba="0.35 0.35 0.45 1"/></default>
    <position kp="360" kv="12" ctrllimited="true"/>
  </default>
  <worldbody>
    <camera name="top" pos="0 0.6 1" orthographic="true" fovy="0.52"/>
    <geom name="table" type="plane" pos="0 0.6 0" size="0.4 0.3 0.01" rgba="0.85 0.8 0.7 1"/>
{_wall_geoms()}
    <site name="goal" type="cylinder" pos="0 0.6 0.0005" size="0.05 0.0005" rgba="0.2 0.8 0.2 0.6"/>
    <body name="hand" pos="0 0 {PUCK_HALF_HEIGHT}">
      <joint name="hand_x" type="slide" axis="1 0 0"/>
      <joint name="hand_y" type="slide" axis="0 1 0"/>
      <geom name="hand" type="sphere" size="{HAND_RADIUS}" mass="0.1" contype="2" conaffinity="0" rgba="0.9 0.3 0.2 1"/>
    </body>
    <body name="puck" pos="0 0.6 {PUCK_HALF_HEIGHT}">
      <freejoint name="puck"/>
      <geom name="puck" type="cylinder" size="{PUCK_RADIUS} {PUCK_HALF_HEIGHT}" mass="0.1" conaffinity="3"
            rgba="0.2 0.4 0.9 1"/>
    </body>
  </worldbody>
  <actuator>
    <position joint="hand_x" ctrlrange="{AREA_LOW[0]} {AREA_HIGH[0]}"/>
    <position joint="hand_y" ctrlrange="{AREA_LOW[1]} {AREA_HIGH[1]}"/>
  </actuator>
</mujoco>
"""


class GoalPusherEnv(MujocoGoalEnv):
    """
    End effector pushing a puck to a goal position on a walled table (paper's "robotic pushing").

    State = achieved goal = desired goal space = (hand x, hand y, puck x, puck y); see the module docstring
    for the model and the reasons behind it.

    :param distance_threshold: success radius in metres on the puck position (paper: 0.05)
    :param render_mode: ``None`` or ``"rgb_array"`` (top-down orthographic view)
    :param width: width in pixels of rendered frames (84 as the paper's image experiments)
    :param height: height in pixels of rendered frames
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        distance_threshold: float = 0.05,
        render_mode: str | None = None,
        width: int = 84,
        height: int = 84,
    ) -> None:
        # Bounds one puck radius beyond the box: the walls' inner faces, which no centre can pass.
        low = np.tile(AREA_LOW - PUCK_RADIUS, 2)
        high = np.tile(AREA_HIGH + PUCK_RADIUS, 2)
        super().__init__(
            model_xml=PUSHER_XML,
            frame_skip=20,
            state_low=low,
            state_high=high,
            goal_dims=slice(2, 4),
            distance_threshold=distance_threshold,
            render_mode=render_mode,
            width=width,
            height=height,
        )

    def _apply_action(self, action: np.ndarray) -> None:
        # Relative to the measured hand position, so the servo target never drifts away from the hand.
        self.data.ctrl[:] = np.clip(self.data.qpos[:2] + ACTION_SCALE * action, AREA_LOW, AREA_HIGH)

    def _reset_state(self) -> None:
        hand = HAND_START + self.np_random.uniform(-HAND_START_NOISE, HAND_START_NOISE, size=2)
        puck = PUCK_START + self.np_random.uniform(-PUCK_START_NOISE, PUCK_START_NOISE, size=2)
        self.data.qpos[:2] = hand
        self.data.qpos[2:4] = puck
        self.data.ctrl[:] = hand

    def _sample_goal(self) -> np.ndarray:
        while True:
            goal = self.np_random.uniform(np.tile(AREA_LOW, 2), np.tile(AREA_HIGH, 2))
            if np.linalg.norm(goal[:2] - goal[2:]) >= CONTACT_DISTANCE:
                return goal.astype(np.float32)

    def _get_state(self) -> np.ndarray:
        # qpos = (hand x, hand y, puck x, y, z, quaternion): the hand joints slide from the world origin.
        return self.data.qpos[:4].astype(np.float32)

    def _set_state(self, state: np.ndarray) -> None:
        self.data.qpos[:4] = state  # hand x, y and puck x, y; the puck keeps its height and orientation

    def _wall_boxes(self) -> list[tuple[float, float, float, float]]:
        return wall_boxes()
