"""Goal-conditioned Box2D Lunar Lander (paper Section 5.1 and Appendix A.3).

The physics is gymnasium's ``LunarLander``; this module only adds goals. The lander starts at the top
centre with gymnasium's random initial push and each action is repeated for ``frame_skip`` (2) simulator
steps. The goal is ``(x, y, angle, left contact, right contact)`` of the 8-D state, sampled like the
authors' ``LunarEnv.sample_goal``: ``x ~ N(0, 0.3)``, here truncated to the pad between the flags (the
only flat part of gymnasium's random terrain; clipping would put half the goals on the flags, truncating
keeps the paper's "uniformly along the landing region" nearly true). Half the goals are landed
(``y = 0``, angle 0, both legs down), half hover above the pad (no contact,
``y = HOVER_MIN_HEIGHT + |N(0, 0.3)|``, the scale of the authors' commented-out hover height, and the
angle perturbed by ``N(0, 0.2)`` as in their sampler). Distance and success use ``(x, y)`` only, success
being a distance below 0.08.

Episodes never terminate. Gymnasium's ``LunarLander`` ends an episode when the body touches the ground
(``game_over``, a crash), when ``|x| >= 1`` or when the lander comes to rest (``not lander.awake``). GCSL
relabels fixed-length trajectories and is scored on the distance at the last step, so an early end would
both shorten the relabelled trajectories and make "land and wait" impossible to command. The inner
simulation keeps running after each of these events (the authors' environment also ignores ``done``):
a crashed lander lies on the ground, a resting lander wakes up when an engine fires, and a lander that
left the screen keeps flying. Hence the position and angle bounds of the observation space are infinite:
gymnasium's finite bounds assume the episode ended before they were reached.
"""

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.box2d.lunar_lander import FPS, LEG_DOWN, SCALE, VIEWPORT_H, VIEWPORT_W, LunarLander

from sb3_gcsl.envs.goal_env import GoalEnvMixin

# Components of the 8-D state that form the goal: x, y, angle, left leg contact, right leg contact
GOAL_STATE_INDICES = (0, 1, 4, 6, 7)
SUCCESS_THRESHOLD = 0.08
GOAL_X_STD = 0.3
HOVER_HEIGHT_STD = 0.3
# Keeps hovering goals clear of the ground: the legs touch it below about y = 0.02
HOVER_MIN_HEIGHT = 0.05
HOVER_ANGLE_STD = 0.2
# The start height is about 1.4, so hovering goals stay below it
HOVER_MAX_HEIGHT = 1.0
GOAL_MARKER_RADIUS_PX = 6


class GoalLunarLanderEnv(GoalEnvMixin, gym.Env):
    """
    Lunar Lander with goals: reach the goal's (x, y) at the last step of a fixed-length episode.

    Observations are ``{"observation": 8-D state, "achieved_goal": 5-D, "desired_goal": 5-D}`` (float32)
    and the reward is sparse: 0 within ``distance_threshold`` of the goal on (x, y), -1 elsewhere. ``info`` holds
    ``"is_success"`` and ``"distance"`` after every reset and step (all three from
    :class:`~sb3_gcsl.envs.goal_env.GoalEnvMixin`, the distance on ``goal_dims`` = (x, y)).

    :param continuous: ``Box(2)`` engine throttles instead of ``Discrete(4)`` engine choices
    :param render_mode: ``None`` or ``"rgb_array"`` (the goal is drawn as a red disc)
    :param frame_skip: simulator steps per action (2 in the paper)
    :param distance_threshold: success radius on (x, y)
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": FPS // 2}

    def __init__(
        self,
        continuous: bool = False,
        render_mode: str | None = None,
        frame_skip: int = 2,
        distance_threshold: float = SUCCESS_THRESHOLD,
    ) -> None:
        # The distance is measured on the goal's (x, y)
        self._init_goal_task(distance_threshold, slice(0, 2), render_mode)
        if frame_skip < 1:
            raise ValueError(f"frame_skip must be at least 1, got {frame_skip}")
        self.lander_env = LunarLander(render_mode=render_mode, continuous=continuous)
        self.continuous = continuous
        self.frame_skip = frame_skip
        self.action_space = self.lander_env.action_space

        low, high = self.lander_env.observation_space.low.copy(), self.lander_env.observation_space.high.copy()
        # Position and angle: see the module docstring
        low[[0, 1, 4]], high[[0, 1, 4]] = -np.inf, np.inf
        goal_indices = list(GOAL_STATE_INDICES)
        goal_space = spaces.Box(low[goal_indices], high[goal_indices], dtype=np.float32)
        self.observation_space = spaces.Dict(
            {
                "observation": spaces.Box(low, high, dtype=np.float32),
                "achieved_goal": goal_space,
                "desired_goal": goal_space,
            }
        )
        self._state = np.zeros(8, dtype=np.float32)
        self._goal = np.zeros(len(GOAL_STATE_INDICES), dtype=np.float32)

    @property
    def pad_x_range(self) -> tuple[float, float]:
        """The normalised x coordinates of the two flags, which bound the goals."""
        half_width = VIEWPORT_W / SCALE / 2
        return (self.lander_env.helipad_x1 - half_width) / half_width, (self.lander_env.helipad_x2 - half_width) / half_width

    def _sample_goal(self) -> np.ndarray:
        x_min, x_max = self.pad_x_range
        x = self.np_random.normal(0.0, GOAL_X_STD)
        # Rejection sampling truncates the normal to the pad (about two draws on average)
        while not x_min <= x <= x_max:
            x = self.np_random.normal(0.0, GOAL_X_STD)
        if self.np_random.random() < 0.5:
            return np.array([x, 0.0, 0.0, 1.0, 1.0], dtype=np.float32)
        height = min(HOVER_MIN_HEIGHT + abs(self.np_random.normal(0.0, HOVER_HEIGHT_STD)), HOVER_MAX_HEIGHT)
        return np.array([x, height, self.np_random.normal(0.0, HOVER_ANGLE_STD), 0.0, 0.0], dtype=np.float32)

    def _get_obs(self) -> dict[str, np.ndarray]:
        return {
            "observation": self._state.copy(),
            "achieved_goal": self._state[list(GOAL_STATE_INDICES)],
            "desired_goal": self._goal.copy(),
        }

    def _get_info(self) -> dict[str, Any]:
        return self._goal_info(self._state[list(GOAL_STATE_INDICES)], self._goal)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, np.ndarray], dict]:
        super().reset(seed=seed)
        # Seed the simulator from this env's generator so that terrain and goal draws are not the same stream
        lander_seed = None if seed is None else int(self.np_random.integers(2**31))
        self._state, _ = self.lander_env.reset(seed=lander_seed)
        self._goal = self._sample_goal()
        return self._get_obs(), self._get_info()

    def step(self, action: int | np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict]:
        for _ in range(self.frame_skip):
            # The inner env's termination is ignored: see the module docstring
            self._state, *_ = self.lander_env.step(action)
        obs = self._get_obs()
        return obs, self._reward(obs), False, False, self._get_info()

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        frame = self.lander_env.render()
        column, row = self.goal_to_pixels(self._goal[:2])
        rows, columns = np.ogrid[: frame.shape[0], : frame.shape[1]]
        frame[(rows - row) ** 2 + (columns - column) ** 2 <= GOAL_MARKER_RADIUS_PX**2] = (220, 30, 30)
        return frame

    def render_state(self, goal: np.ndarray) -> np.ndarray:
        """
        Render the lander placed at a goal's (x, y, angle) (the paper's goal images: the sim set to the goal, then
        rendered), without the goal marker and engine particles; then put the bodies back where they were.

        :param goal: a goal ``(x, y, angle, left contact, right contact)``; the contacts are not drawn
        :return: gymnasium's frame (400 x 600 x 3, uint8); needs ``render_mode="rgb_array"``
        """
        if self.render_mode is None:
            raise ValueError("render_state needs render_mode='rgb_array'.")
        lander_env = self.lander_env
        lander, legs = lander_env.lander, lander_env.legs
        bodies = [lander, *legs]
        saved = [(tuple(body.position), float(body.angle)) for body in bodies]
        # The legs keep their pose relative to the lander's body
        relative = [(lander.GetLocalPoint(leg.position), leg.angle - lander.angle) for leg in legs]
        half_width, half_height = VIEWPORT_W / SCALE / 2, VIEWPORT_H / SCALE / 2
        lander.position = (
            float(goal[0]) * half_width + half_width,
            float(goal[1]) * half_height + lander_env.helipad_y + LEG_DOWN / SCALE,
        )
        lander.angle = float(goal[2])
        for leg, (local_point, angle) in zip(legs, relative, strict=True):
            leg.position = lander.GetWorldPoint(local_point)
            leg.angle = lander.angle + angle
        particles, lander_env.particles = lander_env.particles, []
        try:
            frame = lander_env.render()
        finally:
            lander_env.particles = particles
            for body, (position, angle) in zip(bodies, saved, strict=True):
                body.position, body.angle = position, angle
        return frame

    @staticmethod
    def goal_to_pixels(xy: np.ndarray) -> tuple[float, float]:
        """
        Image coordinates (column, row) of a normalised (x, y) position of the lander's centre.

        :param xy: normalised position, as in the state
        :return: column and row in the rendered frame
        """
        world_x = (xy[0] + 1.0) * VIEWPORT_W / SCALE / 2
        # The state's y is measured from the pad's height (H / 4) plus the leg length
        world_y = xy[1] * VIEWPORT_H / SCALE / 2 + VIEWPORT_H / SCALE / 4 + LEG_DOWN / SCALE
        return world_x * SCALE, VIEWPORT_H - world_y * SCALE

    def layout(self) -> dict[str, Any]:
        """
        Geometry for plots, in the normalised (x, y) coordinates of the goals (current terrain: call after reset).

        :return: ``walls`` (the terrain as line segments), ``regions`` (the pad, where goals lie, as a
            ``(x_min, y_min, x_max, y_max)`` box), ``xlim`` and ``ylim``, and ``xy_indices`` (the goal components
            that are x and y)
        """
        if self.lander_env.moon is None:
            raise ValueError("The terrain is drawn at reset: call reset() before layout()")
        half_width, half_height = VIEWPORT_W / SCALE / 2, VIEWPORT_H / SCALE / 2
        ground_offset = self.lander_env.helipad_y + LEG_DOWN / SCALE

        def to_state(point: tuple[float, float]) -> tuple[float, float]:
            return (point[0] - half_width) / half_width, (point[1] - ground_offset) / half_height

        walls = [(to_state(poly[0]), to_state(poly[1])) for poly in self.lander_env.sky_polys]
        x_min, x_max = self.pad_x_range
        return {
            "walls": walls,
            "regions": [(x_min, 0.0, x_max, HOVER_MAX_HEIGHT)],
            "xlim": (-1.0, 1.0),
            "ylim": (min(y for wall in walls for _, y in wall) - 0.05, 1.5),
            "xy_indices": (0, 1),
        }

    def close(self) -> None:
        self.lander_env.close()
