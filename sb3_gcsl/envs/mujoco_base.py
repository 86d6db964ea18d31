"""Shared base of the MuJoCo goal environments (``GoalFourRooms-v0``, ``GoalPusher-v0``).

Both tasks follow the same goal-env contract (the one SB3's ``HerReplayBuffer`` and GCSL rely on):

- ``Dict`` observation ``{"observation", "achieved_goal", "desired_goal"}`` of float32 boxes; the goal space
  is the state space (paper, Appendix A.3), so ``observation`` and ``achieved_goal`` hold the same state;
- a sparse epsilon-ball reward computed by one vectorised ``compute_reward`` from ``compute_distance``,
  which is also what ``info["distance"]`` and ``info["is_success"]`` are made of, so the three never disagree;
- episodes never terminate: the paper scores the distance at the *last* step of a fixed horizon
  (``TimeLimit`` from the registration truncates at 50 steps).

Rendering (``render_mode="rgb_array"``) uses MuJoCo's offscreen renderer, which needs an OpenGL backend. mujoco
picks it from the ``MUJOCO_GL`` environment variable when it is first imported, and this package leaves the choice to
you: without a display (a server, CI), set ``MUJOCO_GL=egl`` (headless: a GPU driver or Mesa's software rasteriser)
or ``osmesa`` in the shell, or in Python before anything imports mujoco (``os.environ.setdefault("MUJOCO_GL",
"egl")``). On Debian/Ubuntu, EGL with Mesa's software renderer comes from
``apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0``. Without a working backend everything but
``render()`` still works, and ``render()`` raises a ``RuntimeError`` saying this. Call ``env.close()`` when done
rendering: it frees the GL context.
"""

import os
from typing import Any, ClassVar

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from sb3_gcsl.envs.goal_env import GoalEnvMixin


def wall_geoms_xml(boxes: list[tuple[float, float, float, float]], z: float, half_height: float) -> str:
    """
    MJCF box geoms (class ``wall``, named ``wall0``, ``wall1``, ...) for walls seen from above.

    :param boxes: ``(x centre, y centre, x half-size, y half-size)`` of each wall
    :param z: height of the walls' centres
    :param half_height: half of the walls' height
    :return: one ``<geom>`` line per wall
    """
    return "\n".join(
        f'    <geom class="wall" name="wall{i}" pos="{x:.4f} {y:.4f} {z}" size="{sx:.4f} {sy:.4f} {half_height}"/>'
        for i, (x, y, sx, sy) in enumerate(boxes)
    )


class MujocoGoalEnv(GoalEnvMixin, gym.Env[dict[str, np.ndarray], np.ndarray]):
    """
    Base class of a MuJoCo goal-reaching task with a sparse epsilon-ball reward.

    Subclasses define the model, how an action drives it, the start state, the goal distribution and the walls
    (``_apply_action``, ``_reset_state``, ``_sample_goal``, ``_get_state``, ``_wall_boxes``); the state doubles as
    achieved goal. Reward, ``is_success`` and ``distance`` come from :class:`~sb3_gcsl.envs.goal_env.GoalEnvMixin`.

    :param model_xml: MJCF model; it must contain a camera named ``"top"`` and a site named ``"goal"``
        (moved to the desired goal so that renders show it)
    :param frame_skip: simulator steps per action
    :param state_low: lower bound of the state (= goal) space
    :param state_high: upper bound of the state (= goal) space
    :param goal_dims: indices of the goal coordinates the distance is measured on
    :param distance_threshold: success radius (epsilon of the epsilon-ball reward)
    :param render_mode: ``None`` or ``"rgb_array"``
    :param width: width in pixels of rendered frames
    :param height: height in pixels of rendered frames
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        model_xml: str,
        frame_skip: int,
        state_low: np.ndarray,
        state_high: np.ndarray,
        goal_dims: slice,
        distance_threshold: float,
        render_mode: str | None = None,
        width: int = 84,
        height: int = 84,
    ) -> None:
        self._init_goal_task(distance_threshold, goal_dims, render_mode)
        if width < 1 or height < 1:
            raise ValueError(f"width and height must be positive, got {width}x{height}")
        self.width = width
        self.height = height
        self.frame_skip = frame_skip

        self.model = mujoco.MjModel.from_xml_string(model_xml)
        self.data = mujoco.MjData(self.model)
        # The offscreen framebuffer must be at least as large as the requested frames.
        self.model.vis.global_.offwidth = max(self.model.vis.global_.offwidth, width)
        self.model.vis.global_.offheight = max(self.model.vis.global_.offheight, height)
        self._goal_site_id = self.model.site("goal").id
        self._renderer: mujoco.Renderer | None = None

        state_space = spaces.Box(np.float32(state_low), np.float32(state_high), dtype=np.float32)
        self.observation_space = spaces.Dict(
            {"observation": state_space, "achieved_goal": state_space, "desired_goal": state_space}
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.model.nu,), dtype=np.float32)
        self.goal = np.zeros(state_space.shape, dtype=np.float32)

    @property
    def dt(self) -> float:
        """Simulated seconds per environment step."""
        return self.model.opt.timestep * self.frame_skip

    def _apply_action(self, action: np.ndarray) -> None:
        """Write the (clipped) action into ``self.data.ctrl``."""
        raise NotImplementedError

    def _reset_state(self) -> None:
        """Set ``self.data.qpos`` / ``qvel`` / ``ctrl`` to a start state drawn from ``self.np_random``."""
        raise NotImplementedError

    def _sample_goal(self) -> np.ndarray:
        """Draw a desired goal from ``self.np_random`` (shape of the state, float32)."""
        raise NotImplementedError

    def _get_state(self) -> np.ndarray:
        """Current state (= achieved goal) as a new float32 array."""
        raise NotImplementedError

    def _wall_boxes(self) -> list[tuple[float, float, float, float]]:
        """The model's walls, seen from above, as ``(x centre, y centre, x half-size, y half-size)`` boxes."""
        raise NotImplementedError

    def _set_state(self, state: np.ndarray) -> None:
        """Write a state (= goal) into ``self.data.qpos`` (for :meth:`render_state`)."""
        raise NotImplementedError

    def render_state(self, state: np.ndarray) -> np.ndarray:
        """
        Render the sim set to ``state`` (a goal: the paper's goal images), then put the sim back as it was.

        :param state: a state (= goal) of the env
        :return: the frame, as :meth:`render` (needs ``render_mode="rgb_array"``)
        """
        qpos, qvel = self.data.qpos.copy(), self.data.qvel.copy()
        self._set_state(np.asarray(state))
        mujoco.mj_forward(self.model, self.data)
        try:
            frame = self.render()
        finally:
            self.data.qpos[:], self.data.qvel[:] = qpos, qvel
            mujoco.mj_forward(self.model, self.data)
        if frame is None:
            raise ValueError("render_state needs render_mode='rgb_array'.")
        return frame

    def layout(self) -> dict[str, Any]:
        """
        Geometry for plots (:mod:`sb3_gcsl.plotting`), in the coordinates of the goal.

        :return: ``boxes`` (the walls as filled ``(x_min, y_min, x_max, y_max)`` boxes), ``regions`` (the bounds of
            the plotted goal coordinates, as one such box), ``xlim`` and ``ylim``, and ``xy_indices`` (the goal
            components plotted as x and y: the first two of ``goal_dims``)
        """
        goal_space = self.observation_space["desired_goal"]
        xy_indices = tuple(range(goal_space.shape[0]))[self.goal_dims][:2]
        low, high = goal_space.low[list(xy_indices)], goal_space.high[list(xy_indices)]
        boxes = [(x - half_x, y - half_y, x + half_x, y + half_y) for x, y, half_x, half_y in self._wall_boxes()]
        corners = np.array([box[:2] for box in boxes] + [box[2:] for box in boxes] + [low, high])
        margin = 0.05 * float(np.max(high - low))
        return {
            "boxes": boxes,
            "regions": [(float(low[0]), float(low[1]), float(high[0]), float(high[1]))],
            "xlim": (float(corners[:, 0].min()) - margin, float(corners[:, 0].max()) + margin),
            "ylim": (float(corners[:, 1].min()) - margin, float(corners[:, 1].max()) + margin),
            "xy_indices": xy_indices,
        }

    def _get_obs_and_info(self) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        state = self._get_state()
        obs = {"observation": state, "achieved_goal": state.copy(), "desired_goal": self.goal.copy()}
        return obs, self._goal_info(state, self.goal)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        self._reset_state()
        self.goal = self._sample_goal()
        # The goal coordinates are (x, y) positions in both tasks: draw the marker there.
        self.model.site_pos[self._goal_site_id, :2] = self.goal[self.goal_dims]
        mujoco.mj_forward(self.model, self.data)
        return self._get_obs_and_info()

    def step(self, action: np.ndarray) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        self._apply_action(np.clip(action, -1.0, 1.0))
        mujoco.mj_step(self.model, self.data, nstep=self.frame_skip)
        obs, info = self._get_obs_and_info()
        return obs, self._reward(obs), False, False, info

    def render(self) -> np.ndarray | None:
        """Top-down RGB frame (``height`` x ``width`` x 3, uint8) with the goal marker, or None without a render mode."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' to the constructor.")
            return None
        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(self.model, height=self.height, width=self.width)
            except mujoco.FatalError as error:
                raise RuntimeError(
                    f"MuJoCo could not create an OpenGL context with MUJOCO_GL={os.environ.get('MUJOCO_GL')!r} ({error}). "
                    "Without a display, set MUJOCO_GL=egl (or osmesa) before mujoco is first imported; see "
                    "sb3_gcsl.envs.mujoco_base."
                ) from error
        self._renderer.update_scene(self.data, camera="top")
        return self._renderer.render().copy()

    def close(self) -> None:
        # Free the GL context explicitly: leaving it to interpreter shutdown makes EGL raise in __del__.
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
