"""Replay buffer that relabels stored trajectories with the states they actually reached."""

import warnings
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import BaseBuffer
from stable_baselines3.common.vec_env import VecEnv, VecNormalize
from stable_baselines3.her.her_replay_buffer import HerReplayBuffer

from sb3_gcsl.common.spaces import check_achieved_goal_key, check_goal_observation_space
from sb3_gcsl.common.type_aliases import GCSLNextSamples, GCSLReplayBufferSamples
from sb3_gcsl.common.validation import is_int, is_real

# GCSLReplayBuffer's arrays besides ``observations`` with one row per transition slot: (buffer_size, n_envs, ...)
_TRANSITION_ARRAYS = ("actions", "next_achieved_goals", "steps_to_end")

# How GCSLReplayBuffer draws a relabeled (t, h): see its ``goal_sampling`` parameter
GOAL_SAMPLING = ("pairs", "future")


def _unsupported(name: str, reason: str) -> Any:
    """A method of ``HerReplayBuffer`` / ``DictReplayBuffer`` that cannot work on ``GCSLReplayBuffer``: it raises why."""

    def method(self: "GCSLReplayBuffer", *args: Any, **kwargs: Any) -> Any:
        raise NotImplementedError(f"{type(self).__name__}.{name} is not supported: {reason}")

    method.__name__ = method.__qualname__ = name
    method.__doc__ = f"Not supported (raises ``NotImplementedError``): {reason}"
    return method


_NO_TRANSITIONS = (
    "the buffer stores no next_observations, rewards or dones, only what relabeling needs; sample() draws relabeled "
    "(state, action, goal, horizon) tuples."
)
_NO_HER_GOALS = (
    "HER's goal relabeling reads episode bounds (ep_start, ep_length), infos and next_observations, which this buffer "
    "does not store; sample() relabels with the reached states instead (_sample_pairs)."
)


class GCSLReplayBuffer(HerReplayBuffer):
    """
    Replay buffer for Goal-Conditioned Supervised Learning (Ghosh et al., 2021, Algorithm 1).

    It stores whole trajectories, one column per env, and relabels on the fly: a sample is a stored state s_t,
    its action a_t, a horizon h with 1 <= h <= (steps left in s_t's episode) and the goal g = achieved goal of
    s_{t+h}. By default every such (t, t+h) pair in the buffer is equally likely: the uniform distribution over the
    dataset D of Algorithm 1 (for fixed-length episodes this is also "pick a trajectory, then two of its time steps"),
    which weights a state by the number of states after it; ``goal_sampling="future"`` draws the state first, then
    its goal (OGBench's rule). Only finished episodes are sampled, so the unwritten future of a running episode is
    never used.

    Memory: only what relabeling needs is stored: the observation dict without ``desired_goal`` (every sample
    replaces the commanded goal by a reached one, so it is never read), the action and the *next* achieved goal
    (the goal of the last state of an episode lives nowhere else), plus one int32 per transition, the number of
    later states in its episode. There are no ``next_observations``, rewards, dones or info dicts, unlike
    ``HerReplayBuffer``.
    When the buffer is full, new transitions overwrite the oldest ones; the surviving tail of a partly
    overwritten episode stays usable, because relabeling only looks forward in time.

    Why a ``HerReplayBuffer``: it is HER's hindsight relabeling without rewards, so code that asks
    ``isinstance(buffer, HerReplayBuffer)`` to spot a goal-relabeling buffer (one that needs ``set_env`` after
    unpickling and ``truncate_last_trajectory`` before a restart) gets the right answer. SB3 itself asks only in
    ``OffPolicyAlgorithm._setup_model`` and ``load_replay_buffer``, which GCSL replaces (they insist on an env, and
    SB3's ``load_replay_buffer`` reads ``dones`` and ``handle_timeout_termination``, which this buffer lacks).
    ``HerReplayBuffer.__init__`` is skipped: it would allocate ``next_observations``, rewards, dones and an info dict
    per transition. What is inherited and relied on: ``HerReplayBuffer.__getstate__`` / ``__setstate__``, which leave
    the env out of the pickle that ``save_replay_buffer`` writes (``GCSL.load_replay_buffer`` sets it again; the
    overrides here also pickle only the filled rows), ``set_env``, and ``BaseBuffer``'s ``size``, ``to_torch`` and
    observation normalisation. The inherited methods that read arrays this buffer does not have (HER's goal sampling and
    virtual transitions, ``DictReplayBuffer._get_samples``) raise ``NotImplementedError`` saying so; ``reset`` and
    ``extend`` are overridden to work on stored trajectories (``tests/test_buffer.py`` checks every method of
    ``HerReplayBuffer``).

    :param buffer_size: maximum number of stored transitions (over all envs)
    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: action space
    :param env: the training env (unused for relabeling: GCSL needs no reward; kept for ``HerReplayBuffer`` API)
    :param device: PyTorch device of the sampled tensors
    :param n_envs: number of parallel envs
    :param optimize_memory_usage: not supported (the buffer is already compact); must be False
    :param max_relabel_horizon: largest relabeling horizon h; ``None`` for no limit, ``1`` for the paper's
        inverse-model ablation
    :param relabel_discount: weight each sample by ``relabel_discount ** h``, WGCSL's discounted relabeling weight
        (Yang et al., ICLR 2022), which favours near goals; ``None`` weighs every sample 1 (the paper's GCSL)
    :param goal_sampling: how a relabeled (t, h) is drawn. ``"pairs"`` (the paper's): uniformly over all valid
        (t, t+h) pairs, 1 <= h <= the states after s_t. ``"future"`` (OGBench's ``GCDataset`` with
        ``actor_p_trajgoal=1``, ``actor_geom_sample=False``, the sampling of its GCBC): a stored transition t
        uniformly, then the goal index ``round(u * min(t + 1, L) + (1 - u) * L)`` for u uniform in [0, 1), where L
        is the last transition of t's episode: uniform over t+1..L with half weight at both ends, and h = 0 (the goal
        is s_t's own achieved goal) at t = L; as in OGBench, the state after the last action is never a goal
    :param achieved_goal_key: an observation key whose entry *is* the achieved goal (e.g. ``"observation"`` in an
        image env whose achieved goal is the observation image): then the buffer stores neither ``achieved_goal`` nor
        next achieved goals per transition, but reads the achieved goal of a state from that key, and the next
        achieved goal of step t from the stored observation of step t+1. Only an episode's last next observation is
        stored besides (one entry of that key per finished episode, in ``end_goals``), so each image is stored once.
        The key's space must have the shape and dtype of ``achieved_goal``'s. ``None``: store ``achieved_goal`` and
        the next achieved goals (any goal env)
    """

    # HER's relabeling and DictReplayBuffer's transition sampling read arrays this buffer does not allocate
    _get_samples = _unsupported("_get_samples", _NO_TRANSITIONS)
    _get_real_samples = _unsupported("_get_real_samples", _NO_HER_GOALS)
    _get_virtual_samples = _unsupported("_get_virtual_samples", _NO_HER_GOALS)
    _sample_goals = _unsupported("_sample_goals", _NO_HER_GOALS)
    _compute_episode_length = _unsupported("_compute_episode_length", _NO_HER_GOALS)

    def __init__(
        self,
        buffer_size: int,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        env: VecEnv | None = None,
        device: th.device | str = "auto",
        n_envs: int = 1,
        optimize_memory_usage: bool = False,
        max_relabel_horizon: int | None = None,
        relabel_discount: float | None = None,
        achieved_goal_key: str | None = None,
        goal_sampling: str = "pairs",
    ):
        check_goal_observation_space(observation_space)
        check_achieved_goal_key(observation_space, achieved_goal_key)
        if optimize_memory_usage:
            raise ValueError("GCSLReplayBuffer does not support optimize_memory_usage=True; it stores no next_observations.")
        if max_relabel_horizon is not None and (not is_int(max_relabel_horizon) or max_relabel_horizon < 1):
            raise ValueError(f"max_relabel_horizon must be None or an int >= 1, got {max_relabel_horizon!r}.")
        if relabel_discount is not None and (not is_real(relabel_discount) or not 0.0 < relabel_discount <= 1.0):
            raise ValueError(f"relabel_discount must be None or a number in (0, 1] such as 0.98, got {relabel_discount!r}.")
        if goal_sampling not in GOAL_SAMPLING:
            raise ValueError(f"goal_sampling must be one of {GOAL_SAMPLING}, got {goal_sampling!r}.")
        if goal_sampling == "future" and max_relabel_horizon is not None:
            raise ValueError(
                "max_relabel_horizon caps the horizons of goal_sampling='pairs'; goal_sampling='future' follows "
                "OGBench's rule, which has no cap: pass one of the two."
            )
        if not is_int(buffer_size) or buffer_size < n_envs:
            raise ValueError(f"buffer_size must be an int of at least n_envs={n_envs}, got {buffer_size!r}.")
        # Skip HerReplayBuffer/DictReplayBuffer allocations (next_observations, infos, ...): only BaseBuffer's bookkeeping
        BaseBuffer.__init__(self, buffer_size, observation_space, action_space, device, n_envs=n_envs)
        self.env = env
        self.max_relabel_horizon = max_relabel_horizon
        self.relabel_discount = relabel_discount
        self.achieved_goal_key = achieved_goal_key
        self.goal_sampling = goal_sampling

        not_stored = ("desired_goal",) if achieved_goal_key is None else ("desired_goal", "achieved_goal")
        self.observations = {
            key: np.zeros((self.buffer_size, self.n_envs, *shape), dtype=observation_space[key].dtype)
            for key, shape in self.obs_shape.items()
            if key not in not_stored
        }
        self.actions = np.zeros(
            (self.buffer_size, self.n_envs, self.action_dim), dtype=self._maybe_cast_dtype(action_space.dtype)
        )
        goal_space = observation_space["achieved_goal"]
        self.next_achieved_goals: np.ndarray | None = None
        if achieved_goal_key is None:
            self.next_achieved_goals = np.zeros((self.buffer_size, self.n_envs, *goal_space.shape), dtype=goal_space.dtype)
        # With achieved_goal_key: the next achieved goal of each episode's last step, keyed by its flat slot
        # row * n_envs + env (an entry exists exactly where steps_to_end == 1), and the latest next achieved goal of
        # every env, which becomes its entry when the running episode ends (or is truncated)
        self.end_goals: dict[int, np.ndarray] = {}
        self._running_next_goals = (
            None if achieved_goal_key is None else np.zeros((self.n_envs, *goal_space.shape), dtype=goal_space.dtype)
        )
        # Number of later states in the transition's episode (0: its episode has not ended yet, so it is not sampled)
        self.steps_to_end = np.zeros((self.buffer_size, self.n_envs), dtype=np.int32)
        self._running_lengths = np.zeros(self.n_envs, dtype=np.int64)
        self._longest_episode = 0

    def add(  # type: ignore[override]
        self,
        obs: dict[str, np.ndarray],
        next_obs: dict[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[dict[str, Any]],
    ) -> None:
        """
        Store one step of every env. ``next_obs`` must hold the true last observation of finished episodes
        (SB3's ``terminal_observation``), which ``OffPolicyAlgorithm`` takes care of. Rewards and infos are ignored.

        :param obs: observation dict before the step (its ``desired_goal`` is not stored)
        :param next_obs: observation dict after the step
        :param action: actions taken (scaled to [-1, 1] for Box spaces)
        :param reward: unused
        :param done: whether each env's episode ended with this step (terminated or truncated)
        :param infos: unused
        """
        for key, stored in self.observations.items():
            stored[self.pos] = np.asarray(obs[key]).reshape((self.n_envs, *self.obs_shape[key]))
        self.actions[self.pos] = np.asarray(action).reshape((self.n_envs, self.action_dim))
        if self.next_achieved_goals is None:
            self._forget_end_goals(np.array([self.pos]))
            self._running_next_goals[:] = np.asarray(next_obs[self.achieved_goal_key]).reshape(  # type: ignore[index]
                self._running_next_goals.shape  # type: ignore[union-attr]
            )
        else:
            self.next_achieved_goals[self.pos] = np.asarray(next_obs["achieved_goal"]).reshape(
                self.next_achieved_goals.shape[1:]
            )
        self.steps_to_end[self.pos] = 0
        self.pos += 1
        if self.pos == self.buffer_size:
            self.full = True
            self.pos = 0
        self._running_lengths += 1
        for env_idx in np.flatnonzero(done):
            self._end_episode(int(env_idx))

    def _end_episode(self, env_idx: int) -> None:
        """Make the just-finished episode of env ``env_idx`` sampleable (only its last ``buffer_size`` steps survive)."""
        length = int(min(self._running_lengths[env_idx], self.buffer_size))
        rows = (self.pos - length + np.arange(length)) % self.buffer_size
        self.steps_to_end[rows, env_idx] = np.arange(length, 0, -1)
        if self._running_next_goals is not None:
            self.end_goals[int(rows[-1]) * self.n_envs + env_idx] = self._running_next_goals[env_idx].copy()
        self._longest_episode = max(self._longest_episode, length)
        self._running_lengths[env_idx] = 0

    def _forget_end_goals(self, rows: np.ndarray) -> None:
        """Drop the stored last next achieved goals of the given rows (about to be overwritten), in every env column."""
        if self.end_goals:
            for slot in (rows[:, None] * self.n_envs + np.arange(self.n_envs)).ravel():
                self.end_goals.pop(int(slot), None)

    def extend(  # type: ignore[override]
        self,
        obs: dict[str, np.ndarray],
        next_obs: dict[str, np.ndarray],
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        infos: list[list[dict[str, Any]]],
    ) -> None:
        """
        Store several consecutive steps of every env, as that many calls of ``add``: every argument has a leading
        axis of steps (``BaseBuffer.extend`` cannot split observation dicts along it).

        :param obs: observation dict, each entry of shape (n_steps, n_envs, ...)
        :param next_obs: next observation dict, same shapes
        :param action: actions, shape (n_steps, n_envs, ...)
        :param reward: unused, shape (n_steps, n_envs)
        :param done: episode ends, shape (n_steps, n_envs)
        :param infos: unused, one list of n_envs dicts per step
        """
        for step in range(len(action)):
            self.add(
                {key: value[step] for key, value in obs.items()},
                {key: value[step] for key, value in next_obs.items()},
                action[step],
                reward[step],
                done[step],
                infos[step],
            )

    def reset(self) -> None:
        """Forget every stored transition and running episode (the arrays are kept and overwritten later)."""
        super().reset()
        self.end_goals.clear()
        self.steps_to_end[:] = 0
        self._running_lengths[:] = 0
        self._longest_episode = 0

    def truncate_last_trajectory(self) -> None:
        """
        End the running episode of every env where one is running, so that steps stored before a restart
        (``load_replay_buffer``, a new ``learn`` that resets the env) are kept as a shorter trajectory and never
        glued to the next episode.
        """
        running = np.flatnonzero(self._running_lengths > 0)
        if len(running) > 0:
            warnings.warn(f"The running trajectory of env(s) {running.tolist()} in the replay buffer was ended early.")
        for env_idx in running:
            self._end_episode(int(env_idx))

    def __getstate__(self) -> dict[str, Any]:
        """
        State for pickling (``save_replay_buffer``): without the env, as ``HerReplayBuffer`` (an env need not be
        picklable), and with only the filled rows of the per-transition arrays, so that a file holds the stored
        transitions rather than the preallocated ``buffer_size`` rows. Once the buffer is full every row is filled.
        """
        state = super().__getstate__()
        if not self.full:
            state["observations"] = {key: values[: self.pos] for key, values in self.observations.items()}
            for name in _TRANSITION_ARRAYS:
                if state[name] is not None:
                    state[name] = state[name][: self.pos]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """
        Restore a pickled buffer: the env is None (``GCSL.load_replay_buffer`` sets it), and the per-transition
        arrays get their ``buffer_size`` rows again (zeros after the saved ones), ready for ``add``.

        :param state: the state written by ``__getstate__``
        """
        state.setdefault("achieved_goal_key", None)  # buffers pickled before achieved_goal_key existed
        state.setdefault("end_goals", {})
        state.setdefault("_running_next_goals", None)
        state.setdefault("goal_sampling", "pairs")
        super().__setstate__(state)

        def full_size(values: np.ndarray) -> np.ndarray:
            if len(values) == self.buffer_size:
                return values
            grown = np.zeros((self.buffer_size, *values.shape[1:]), dtype=values.dtype)
            grown[: len(values)] = values
            return grown

        self.observations = {key: full_size(values) for key, values in self.observations.items()}
        for name in _TRANSITION_ARRAYS:
            if getattr(self, name) is not None:
                setattr(self, name, full_size(getattr(self, name)))

    def sample(self, batch_size: int, env: VecNormalize | None = None) -> GCSLReplayBufferSamples:  # type: ignore[override]
        """
        Sample relabeled tuples of the stored episodes, by the rule of ``goal_sampling``.

        :param batch_size: number of tuples
        :param env: VecNormalize wrapper whose observation statistics normalize the sample, if any
        :return: observations with the relabeled goal in ``desired_goal``, actions, horizons and weights
        """
        return self._get_pair_samples(*self._sample_pairs(batch_size), env)

    def sample_with_next(
        self, batch_size: int, env: VecNormalize | None = None
    ) -> tuple[GCSLReplayBufferSamples, GCSLNextSamples]:
        """
        Sample relabeled tuples as ``sample`` does, together with the next state s_{t+1} of each tuple's transition
        under the same relabeled goal, for algorithms that bootstrap a goal-conditioned value (``sb3_gcsl.WGCSL``).
        s_{t+1} is the stored observation one row later in the same env column; an episode's last step has none stored
        (only its achieved goal is): there ``has_next`` is False and the next observation is meaningless.

        :param batch_size: number of tuples
        :param env: VecNormalize wrapper whose observation statistics normalize both observation dicts, if any
        :return: the samples, and their next states
        """
        rows, env_indices, horizons = self._sample_pairs(batch_size)
        goals = self._relabeled_goals(rows, env_indices, horizons)
        next_rows = (rows + 1) % self.buffer_size
        next_observations = self._stored_observations(next_rows, env_indices)
        next_observations["desired_goal"] = goals
        next_observations = self._normalize_obs(next_observations, env)  # type: ignore[assignment]
        return self._get_pair_samples(rows, env_indices, horizons, env), GCSLNextSamples(
            observations={key: self.to_torch(values, copy=False) for key, values in next_observations.items()},
            has_next=self.to_torch(self.steps_to_end[rows, env_indices] > 1, copy=False),
            achieved_goals=self._next_achieved_goals(rows, env_indices),
            goals=goals,
        )

    def sample_subgoals(
        self, batch_size: int, subgoal_steps: int, env: VecNormalize | None = None
    ) -> tuple[GCSLReplayBufferSamples, GCSLReplayBufferSamples, th.Tensor]:
        """
        Sample for a hierarchical policy (``sb3_gcsl.HGCSL``): pairs (s_t, g = s_{t+h}) drawn as ``sample`` draws them,
        and from each

        - the low level's tuple (s_t, a_t, s_{t+k}, k), k = min(``subgoal_steps``, the states after t in its episode):
          the state ``subgoal_steps`` later or the episode's last one (HIQL's and hierarchical flow BC's min(t + k, end));
        - the high level's input, s_t with g and h, and its target, the achieved goal at t + min(``subgoal_steps``, h):
          the subgoal, never beyond the goal.

        :param batch_size: number of pairs
        :param subgoal_steps: steps from a state to its subgoal
        :param env: VecNormalize wrapper whose observation statistics normalize the observations, if any
        :return: the low level's samples, the high level's (the pairs' tuples: g in ``desired_goal``, h in
            ``horizons``) and its targets (unnormalized goals)
        """
        rows, env_indices, horizons = self._sample_pairs(batch_size)
        low_horizons = np.minimum(subgoal_steps, self.steps_to_end[rows, env_indices]).astype(np.int64)
        stored = self._stored_observations(rows, env_indices)  # gathered once for both levels
        low = self._get_pair_samples(rows, env_indices, low_horizons, env, stored)
        high = self._get_pair_samples(rows, env_indices, horizons, env, stored)
        subgoals = self._relabeled_goals(rows, env_indices, np.minimum(subgoal_steps, horizons))
        return low, high, self.to_torch(subgoals, copy=False)

    def sample_achieved_goals(self, n_goals: int) -> np.ndarray:
        """
        :param n_goals: number of goals
        :return: the achieved goals of uniformly drawn states of the stored finished episodes, unnormalized
        """
        rows, env_indices, _ = self._draw(n_goals, lambda n_draws: np.ones(n_draws, dtype=np.int64))
        return self._relabeled_goals(rows, env_indices, np.zeros(n_goals, dtype=np.int64))

    def _get_pair_samples(
        self,
        rows: np.ndarray,
        env_indices: np.ndarray,
        horizons: np.ndarray,
        env: VecNormalize | None,
        stored: dict[str, np.ndarray] | None = None,
    ) -> GCSLReplayBufferSamples:
        """
        The relabeled tuples of the pairs drawn by ``_sample_pairs`` (arguments and result as in ``sample``); ``stored``:
        the slots' ``_stored_observations`` when the caller has them already (never modified here).
        """
        observations = dict(self._stored_observations(rows, env_indices) if stored is None else stored)
        observations["desired_goal"] = self._relabeled_goals(rows, env_indices, horizons)
        observations = self._normalize_obs(observations, env)  # type: ignore[assignment]
        # Fancy indexing already made fresh arrays: no second copy
        return GCSLReplayBufferSamples(
            observations={key: self.to_torch(values, copy=False) for key, values in observations.items()},
            actions=self.to_torch(self.actions[rows, env_indices], copy=False),
            horizons=self.to_torch(horizons, copy=False),
            weights=self.to_torch(self.relabel_weights(horizons), copy=False),
        )

    def _stored_observations(self, rows: np.ndarray, env_indices: np.ndarray) -> dict[str, np.ndarray]:
        """The stored observation dict (without ``desired_goal``) of the given slots, as fresh arrays."""
        observations = {key: values[rows, env_indices] for key, values in self.observations.items()}
        if self.achieved_goal_key is not None:
            observations["achieved_goal"] = observations[self.achieved_goal_key]  # shared, never modified
        return observations

    def _next_achieved_goals(self, rows: np.ndarray, env_indices: np.ndarray) -> np.ndarray:
        """
        The achieved goal of the state after each given (finished-episode) step, unnormalized: stored per step, or with
        ``achieved_goal_key`` the stored observation one row later, except at an episode's last step (``end_goals``).
        """
        if self.next_achieved_goals is not None:
            return self.next_achieved_goals[rows, env_indices]
        goals = self.observations[self.achieved_goal_key][(rows + 1) % self.buffer_size, env_indices]  # type: ignore[index]
        (last,) = np.nonzero(self.steps_to_end[rows, env_indices] == 1)
        for index in last:
            goals[index] = self.end_goals[int(rows[index]) * self.n_envs + int(env_indices[index])]
        return goals

    def _relabeled_goals(self, rows: np.ndarray, env_indices: np.ndarray, horizons: np.ndarray) -> np.ndarray:
        """
        The goal of each pair, unnormalized: the achieved goal h steps after s_t (the next achieved goal of step
        t+h-1), or s_t's own achieved goal where h = 0 (``goal_sampling="future"`` at an episode's last step).
        """
        goals = self._next_achieved_goals((rows + np.maximum(horizons, 1) - 1) % self.buffer_size, env_indices)
        (current,) = np.nonzero(horizons == 0)
        if len(current) > 0:
            goals[current] = self.observations[self.achieved_goal_key or "achieved_goal"][rows[current], env_indices[current]]
        return goals

    def relabel_weights(self, horizons: np.ndarray) -> np.ndarray:
        """
        :param horizons: relabeling horizons h of a batch
        :return: the weight of each sample in the supervised loss (float32): 1, or ``relabel_discount ** h``
        """
        if self.relabel_discount is None:
            return np.ones(len(horizons), dtype=np.float32)
        return np.power(self.relabel_discount, horizons).astype(np.float32)

    def _sample_pairs(self, batch_size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Draw (row, env, h) by the rule of ``goal_sampling``. The cost depends on the batch size only, not on the
        number of stored transitions.
        """
        if self._longest_episode == 0:
            raise RuntimeError(
                "Unable to sample before the end of the first episode. Choose learning_starts larger than the "
                "episode length, or make sure the env ends its episodes (e.g. a TimeLimit)."
            )
        if self.goal_sampling == "future":
            rows, env_indices, _ = self._draw(batch_size, lambda n_draws: np.ones(n_draws, dtype=np.int64))
            # OGBench's index arithmetic relative to t: the goal lies in [min(t + 1, L), L], L = t + steps_to_end - 1
            last = self.steps_to_end[rows, env_indices].astype(np.int64) - 1
            distances = np.random.rand(batch_size)
            horizons = np.round(np.minimum(1, last) * distances + last * (1 - distances)).astype(np.int64)
            return rows, env_indices, horizons
        return self._draw(batch_size, lambda n_draws: np.random.randint(1, self._h_max() + 1, size=n_draws))

    def _h_max(self) -> int:
        """The largest horizon of a valid pair: the longest stored episode, capped by ``max_relabel_horizon``."""
        if self.max_relabel_horizon is None:
            return self._longest_episode
        return min(self._longest_episode, self.max_relabel_horizon)

    def _draw(self, batch_size: int, draw_horizons: Callable[[int], np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """
        Draw (row, env, h) by rejection: a uniform slot and a horizon from ``draw_horizons`` are kept when h is at
        most the slot's number of later states (0 in running episodes and unwritten slots).

        :param batch_size: number of draws to keep
        :param draw_horizons: n -> n candidate horizons, each at least 1 (so that only finished episodes' slots pass)
        :return: rows, env indices and horizons of the kept draws
        """
        n_rows = self.buffer_size if self.full else self.pos
        rows, env_indices, horizons = (np.empty(0, dtype=np.int64) for _ in range(3))
        while True:
            for _ in range(100):
                n_draws = 3 * (batch_size - len(rows)) + 16
                cand_rows = np.random.randint(0, n_rows, size=n_draws)
                cand_envs = np.random.randint(0, self.n_envs, size=n_draws)
                cand_h = draw_horizons(n_draws)
                keep = cand_h <= self.steps_to_end[cand_rows, cand_envs]
                rows = np.concatenate((rows, cand_rows[keep]))
                env_indices = np.concatenate((env_indices, cand_envs[keep]))
                horizons = np.concatenate((horizons, cand_h[keep]))
                if len(rows) >= batch_size:
                    return rows[:batch_size], env_indices[:batch_size], horizons[:batch_size]
            # Rare: the longest episode ever seen was overwritten, so acceptance is low; refresh the bound
            self._longest_episode = int(self.steps_to_end[:n_rows].max())
            if self._longest_episode == 0:
                break
        raise RuntimeError("The replay buffer holds no finished episode any more (all were overwritten); enlarge buffer_size.")

    def add_episodes(self, episodes: Sequence[tuple[dict[str, np.ndarray], np.ndarray]]) -> None:
        """
        Store whole finished episodes (demonstrations, offline data), sampleable at once.

        All envs share the row index ``pos``, so the episodes go into one block of rows from ``pos`` on: each episode
        in one env column, on contiguous rows, spread over the columns so that the block is as short as possible.
        An episode that is running in a column (online data) is moved to the end of that column's block, so it
        continues there with the next ``add`` and is neither cut nor glued to a demonstration; its old rows are left
        unsampled. The block overwrites the oldest rows, like ``add``. Nothing is written unless every episode is
        valid and the block fits in the buffer.

        :param episodes: ``(observations, actions)`` pairs: ``observations`` a dict with T + 1 rows per stored key
            (the initial observation first; ``desired_goal`` is not needed), ``actions`` T >= 1 rows as stored
            (scaled to [-1, 1] for Box spaces)
        """
        lengths = []
        for index, (observations, actions) in enumerate(episodes):
            length = len(actions)
            if length < 1:
                raise ValueError(f"Episode {index} has no action: an episode needs at least one step.")
            if np.asarray(actions).reshape(length, -1).shape[1] != self.action_dim:
                raise ValueError(
                    f"Episode {index}: actions of shape {np.shape(actions)} do not have {self.action_dim} entries per step."
                )
            for key in self.observations:
                if key not in observations:
                    raise ValueError(f"Episode {index} lacks observations['{key}'].")
                expected = (length + 1, *self.obs_shape[key])
                if np.shape(observations[key]) != expected:
                    raise ValueError(
                        f"Episode {index}: observations['{key}'] has shape {np.shape(observations[key])}, expected "
                        f"{expected} (T + 1 observations for T = {length} actions)."
                    )
            lengths.append(length)
        if not lengths:
            return

        running = np.minimum(self._running_lengths, self.buffer_size).astype(np.int64)
        fill, columns = running.copy(), []
        for length in lengths:  # longest-first would pack tighter; in order keeps the episodes' order per column
            column = int(np.argmin(fill))
            columns.append(column)
            fill[column] += length
        block = int(fill.max())
        if block > self.buffer_size:
            raise ValueError(
                f"The {len(lengths)} episodes ({sum(lengths)} transitions, {block} rows over {self.n_envs} env column(s), "
                f"running episodes included) do not fit into buffer_size={self.buffer_size}; enlarge buffer_size."
            )

        # Copy the running episodes first: the block may overwrite their rows
        running_steps = {}
        for env_idx in np.flatnonzero(running):
            rows = (self.pos - running[env_idx] + np.arange(running[env_idx])) % self.buffer_size
            running_steps[env_idx] = (
                {key: values[rows, env_idx] for key, values in self.observations.items()},
                self.actions[rows, env_idx],
                None if self.next_achieved_goals is None else self.next_achieved_goals[rows, env_idx],
            )
        block_rows = (self.pos + np.arange(block)) % self.buffer_size
        self.steps_to_end[block_rows] = 0
        self._forget_end_goals(block_rows)
        offsets = np.zeros(self.n_envs, dtype=np.int64)
        for (observations, actions), column, length in zip(episodes, columns, lengths, strict=True):
            rows = block_rows[offsets[column] : offsets[column] + length]
            for key, stored in self.observations.items():
                stored[rows, column] = np.asarray(observations[key])[:-1]
            self.actions[rows, column] = np.asarray(actions).reshape(length, self.action_dim)
            if self.next_achieved_goals is None:
                key = self.achieved_goal_key
                last_goal = np.array(observations[key][-1], dtype=self.observations[key].dtype)  # type: ignore[index]
                self.end_goals[int(rows[-1]) * self.n_envs + column] = last_goal
            else:
                self.next_achieved_goals[rows, column] = np.asarray(observations["achieved_goal"])[1:]
            self.steps_to_end[rows, column] = np.arange(length, 0, -1)
            offsets[column] += length
        for env_idx, (observations, actions, next_goals) in running_steps.items():
            rows = block_rows[block - running[env_idx] :]
            for key, stored in self.observations.items():
                stored[rows, env_idx] = observations[key]
            self.actions[rows, env_idx] = actions
            if self.next_achieved_goals is not None:
                self.next_achieved_goals[rows, env_idx] = next_goals
        self._running_lengths[:] = running
        self.full = self.full or self.pos + block >= self.buffer_size
        self.pos = (self.pos + block) % self.buffer_size
        self._longest_episode = max(self._longest_episode, *lengths)
