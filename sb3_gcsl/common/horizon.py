"""
The remaining horizon h of the time-varying policy pi(a | s, g, h): the episode length it falls back on, and the count
of steps taken in each env's episode, from which h = max_horizon - steps taken.
"""

import numpy as np

# The paper's horizon T, for every task (Appendix A.3). Also the episode length assumed where an env has no time limit
# and one is needed (GCSL's steps per training block with several envs, WGCSL's gamma = 1 - 1/T)
DEFAULT_HORIZON = 50


def time_limit(env) -> int | None:
    """
    :param env: a VecEnv
    :return: the episode length of its first env's ``TimeLimit`` (``spec.max_episode_steps``), if it has one
    """
    spec = env.get_attr("spec", indices=[0])[0]
    return None if spec is None else spec.max_episode_steps


class EpisodeStepCounter:
    """
    Steps taken in each env's current episode, the input from which a horizon-conditioned policy gets its remaining
    horizon (``GCSLPolicy.remaining_horizons``). GCSL counts its rollouts with one, from the envs' ``dones``;
    ``GCSLPolicy.predict`` counts the loops that pass it no ``state`` with another, so that a ``predict`` call inside
    training (a callback's) cannot change the horizons of the rollouts. Deployed policies (ONNX) can count with one too.

    :param n_envs: number of envs
    """

    def __init__(self, n_envs: int = 1):
        self.steps = np.zeros(n_envs, dtype=np.int64)

    def reset(self, n_envs: int) -> None:
        """
        Start new episodes in ``n_envs`` envs.

        :param n_envs: number of envs
        """
        self.steps = np.zeros(n_envs, dtype=np.int64)

    def restart(self, episode_starts: np.ndarray) -> None:
        """
        :param episode_starts: bool per env, True where an episode starts now (its count goes back to 0)
        """
        self.steps[np.asarray(episode_starts, dtype=bool).reshape(-1)] = 0

    def advance(self, dones: np.ndarray | None = None) -> None:
        """
        Count one step in every env; the envs whose episode ended at it (``dones``) start a new one.

        :param dones: bool per env (None: no episode ended)
        """
        self.steps += 1
        if dones is not None:
            self.restart(dones)
