"""
Scripted (hand-written) goal-reaching controllers for the MuJoCo goal environments.

They show that the goals of each task are reachable within the horizon (see the tests and
``benchmarks/``), and can produce demonstrations (paper Section 5.4). Both are stateless feedback laws
of the current observation and goal, with an SB3-style ``predict`` that accepts single or batched
``Dict`` observations, so ``stable_baselines3.common.evaluation.evaluate_policy`` can run them.
"""

import numpy as np

from sb3_gcsl.envs import four_rooms, pusher


def _step_towards(position: np.ndarray, target: np.ndarray, max_step: float) -> np.ndarray:
    """Action moving ``position`` straight at ``target``, scaled down (direction kept) to fit in [-1, 1]^d."""
    action = (target - position) / max_step
    return (action / max(1.0, np.abs(action).max())).astype(np.float32)


class ScriptedGoalPolicy:
    """Base class: maps one (state, goal) pair to an action in [-1, 1]^d; ``predict`` handles batches."""

    def act(self, state: np.ndarray, goal: np.ndarray) -> np.ndarray:
        """
        Action for one state and desired goal.

        :param state: the ``observation`` entry, shape (state size,)
        :param goal: the ``desired_goal`` entry, shape (goal size,)
        :return: action, float32, in [-1, 1]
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
