"""
Scripted (hand-written) goal-reaching controllers for the paper's environments.

They show that the goals of each task are reachable within the horizon (see the tests and
``benchmarks/``), and can produce demonstrations (paper Section 5.4). All are stateless feedback laws
of the current observation and goal, with an SB3-style ``predict`` that accepts single or batched
``Dict`` observations, so ``stable_baselines3.common.evaluation.evaluate_policy`` can run them.
"""

import math

import numpy as np
from gymnasium.envs.box2d.lunar_lander import FPS, SCALE, VIEWPORT_H, VIEWPORT_W

from sb3_gcsl.envs import four_rooms, pusher


def _step_towards(position: np.ndarray, target: np.ndarray, max_step: float) -> np.ndarray:
    """Action moving ``position`` straight at ``target``, scaled down (direction kept) to fit in [-1, 1]^d."""
    action = (target - position) / max_step
    return (action / max(1.0, np.abs(action).max())).astype(np.float32)


class ScriptedGoalPolicy:
    """Base class: maps one (state, goal) pair to an env action; ``predict`` handles batches."""

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray | int:
        """
        Action for one state and desired goal.

        :param state: the ``observation`` entry, shape (state size,)
        :param goal: the ``desired_goal`` entry, shape (goal size,)
        :return: the env action (float32 in [-1, 1] for Box actions, an int for Discrete ones)
        """
        raise NotImplementedError

    def predict(
        self,
        observation: dict[str, np.ndarray],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """
        SB3-style prediction (the extra arguments exist for signature compatibility and are ignored).

        :param observation: ``Dict`` observation, single or batched (leading dimension)
        :param state: ignored (the controllers are stateless)
        :param episode_start: ignored
        :param deterministic: ignored (the controllers are deterministic)
        :return: action(s) and ``None`` as the recurrent state
        """
        states = np.asarray(observation["observation"], dtype=np.float64)
        goals = np.asarray(observation["desired_goal"], dtype=np.float64)
        if states.ndim == 1:
            return self.act(states, goals), None
        return np.stack([self.act(s, g) for s, g in zip(states, goals, strict=True)]), None


class FourRoomsScriptedPolicy(ScriptedGoalPolicy):
    """
    Waypoint controller for ``GoalFourRooms-v0``: straight to the goal inside a room, through doorways otherwise.

    Rooms are told apart by the signs of (x, y). To leave a room it first heads for a point in front of
    the doorway on the route (the shorter of the two routes to the diagonal room), then, once lined up
    with the passage, for a point just beyond it; crossing the wall changes the room and thus the target.
    Each action heads straight for the target at full speed, or less when one step gets there.
    """

    # How far in front of / beyond the doorway centre the two waypoints lie, and how well lined up with
    # the passage the agent must be to go through it (the passage for its centre is +-0.07 m wide).
    approach_distance = 0.1
    exit_distance = 0.08
    lined_up_tolerance = 0.04

    @staticmethod
    def _door(room: np.ndarray, crossing_axis: int) -> np.ndarray:
        """Centre of the doorway that leaves ``room`` (signs of x, y as 0/1) across the given axis."""
        door = np.zeros(2)
        other = 1 - crossing_axis
        door[other] = four_rooms.DOOR_OFFSET if room[other] else -four_rooms.DOOR_OFFSET
        return door

    def _waypoint(self, position: np.ndarray, goal: np.ndarray) -> np.ndarray:
        room, goal_room = position >= 0, goal >= 0
        differs = np.flatnonzero(room != goal_room)
        if differs.size == 0:
            return goal
        if differs.size == 1:
            axis = int(differs[0])
        else:
            # Diagonal room: the route whose first and last doorways are nearer (the middle leg is equal).
            lengths = []
            for first in (0, 1):
                via = room.copy()
                via[first] = goal_room[first]
                lengths.append(
                    np.linalg.norm(position - self._door(room, first)) + np.linalg.norm(goal - self._door(via, 1 - first))
                )
            axis = int(np.argmin(lengths))
        door = self._door(room, axis)
        direction = np.zeros(2)
        direction[axis] = 1.0 if goal_room[axis] else -1.0
        lined_up = (
            abs(position[1 - axis] - door[1 - axis]) <= self.lined_up_tolerance
            and abs(position[axis]) <= self.approach_distance + 0.02  # slack: it stops short of the point
        )
        if lined_up:
            return door + self.exit_distance * direction
        return door - self.approach_distance * direction

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return _step_towards(state, self._waypoint(state, goal), four_rooms.MAX_STEP_DISPLACEMENT)


class PusherScriptedPolicy(ScriptedGoalPolicy):
    """
    Pushing controller for ``GoalPusher-v0``: get behind the puck, then push it along the line to the goal.

    "Behind" is the point one contact distance (plus a margin) from the puck on the side opposite the goal.
    Far from it, the hand walks around the puck on a circle, at most 45 degrees per waypoint so that the
    chords clear the puck; lined up behind it, the hand heads for the point where it would stand with the
    puck on the goal. The line is recomputed every step, which corrects the puck's sideways drift.
    It stops once the puck is within ``stop_distance`` of its goal (the hand goal is ignored).
    """

    # Clearance between hand and puck when repositioning, how far off the pushing line the hand may be
    # while pushing, the puck-goal distance at which pushing stops (success radius: 0.05 m; the puck
    # runs on a little after a push), and the largest angle walked around the puck per waypoint.
    margin = 0.01
    lined_up_tolerance = 0.015
    stop_distance = 0.02
    max_turn = np.pi / 4

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        hand, puck, puck_goal = state[:2], state[2:4], goal[2:4]
        to_goal = puck_goal - puck
        distance = np.linalg.norm(to_goal)
        if distance < self.stop_distance:
            return np.zeros(2, dtype=np.float32)
        direction = to_goal / distance
        offset = hand - puck
        behind = -direction
        # Signed distance of the hand from the pushing line, and how far behind the puck it is.
        across = offset[0] * behind[1] - offset[1] * behind[0]
        along = offset @ behind
        if along > 0 and abs(across) <= self.lined_up_tolerance:
            target = puck_goal - pusher.CONTACT_DISTANCE * direction
        else:
            radius = pusher.CONTACT_DISTANCE + 2 * self.margin
            hand_angle = np.arctan2(offset[1], offset[0])
            turn = np.arctan2(behind[1], behind[0]) - hand_angle
            turn = (turn + np.pi) % (2 * np.pi) - np.pi
            if abs(turn) <= self.max_turn:
                target = puck + (pusher.CONTACT_DISTANCE + self.margin) * behind
            else:
                angle = hand_angle + np.sign(turn) * self.max_turn
                target = puck + radius * np.array([np.cos(angle), np.sin(angle)])
        return _step_towards(hand, target, pusher.ACTION_SCALE)


class LunarLanderScriptedPolicy(ScriptedGoalPolicy):
    """
    A PD controller towards the goal's (x, y) for ``GoalLunarLander-v0`` / ``GoalLunarLanderContinuous-v0``: a
    reference for what is reachable in the horizon.

    The desired acceleration (PD on position, plus gravity) sets the tilt (the main engine pushes along the
    lander's axis) and the main engine's thrust; a PD on the angle fires the side engines. For landing goals
    the engines stop once a leg touches the ground.

    :param continuous: whether the env has ``Box(2)`` actions (else ``Discrete(4)``)
    """

    # State units to metres, m/s and rad/s (inverse of gymnasium's state normalisation)
    position_scale = np.array([VIEWPORT_W / SCALE / 2, VIEWPORT_H / SCALE / 2])
    velocity_scale = FPS / position_scale
    angular_velocity_scale = FPS / 20.0
    gravity = 10.0
    # Acceleration of the main engine at full power, measured (about 2.2 g)
    main_engine_acceleration = 22.0
    # PD gains (per second squared and per second), tuned by random search on the success rate
    position_gains = np.array([5.0, 6.0])
    velocity_gains = np.array([4.5, 5.0])
    angle_gain, angular_velocity_gain = 7.0, 1.2
    max_tilt = 0.4
    # Landing goals aim this far (m) below the ground so that the lander does not hover just above it
    landing_sink = 1.3
    # Discrete actions: the side engines fire when the torque command exceeds this, the main engine above this
    # fraction of full thrust
    side_engine_threshold, main_engine_threshold = 0.7, 0.4

    def __init__(self, continuous: bool) -> None:
        self.continuous = continuous

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray | int:
        position, velocity = state[:2] * self.position_scale, state[2:4] * self.velocity_scale
        angle, angular_velocity = state[4], state[5] * self.angular_velocity_scale
        target = goal[:2] * self.position_scale
        if goal[3] > 0.5:
            if state[6] > 0.5 or state[7] > 0.5:
                return np.array([-1.0, 0.0], dtype=np.float32) if self.continuous else 0
            target[1] -= self.landing_sink
        acceleration = self.position_gains * (target - position) - self.velocity_gains * velocity
        acceleration[1] += self.gravity
        # A positive angle tilts the main engine's push towards -x
        target_angle = np.clip(math.atan2(-acceleration[0], max(acceleration[1], 1.0)), -self.max_tilt, self.max_tilt)
        torque = self.angle_gain * (target_angle - angle) - self.angular_velocity_gain * angular_velocity
        thrust = acceleration[1] / max(math.cos(angle), 0.5) / self.main_engine_acceleration
        if self.continuous:
            # Main engine: off below 0, 50% to 100% power from 0 to 1; side engines: below -0.5 the left one,
            # which turns the lander towards positive angles
            main = -1.0 if thrust < 0.25 else float(np.clip(2.0 * thrust - 1.0, 0.01, 1.0))
            return np.array([main, -np.clip(torque, -1.0, 1.0)], dtype=np.float32)
        if abs(torque) > max(self.side_engine_threshold, thrust):
            return 1 if torque > 0 else 3
        return 2 if thrust > self.main_engine_threshold else 0


class FetchReachScriptedPolicy(ScriptedGoalPolicy):
    """
    Reaching controller for gymnasium-robotics' ``FetchReach``: the gripper straight at the goal, at full speed or less
    when one step gets there (position control, ``max_step`` metres per unit action); the fingers are not moved.
    Its success rate is 1.0 over 20 episodes of ``FetchReach-v4`` (seeds 0 to 19).
    """

    # FetchEnv's pos_ctrl scale: metres per unit action and step
    max_step = 0.05

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        return np.append(_step_towards(state[:3], goal, self.max_step), np.float32(0.0))
