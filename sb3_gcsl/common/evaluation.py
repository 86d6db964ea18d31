"""The paper's evaluation protocol: distance to the goal at the last step of greedy episodes, and success."""

import os
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.callbacks import BaseCallback, EventCallback
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv, sync_envs_normalization


def final_distance(info: dict[str, Any], last_obs: dict[str, np.ndarray]) -> float:
    """
    Distance to the goal at the last step of an episode.

    :param info: the info of the last step
    :param last_obs: the observation of the last step (before any auto-reset)
    :return: ``info["distance"]`` when the env reports it, else ``||achieved_goal - desired_goal||``
    """
    if "distance" in info:
        return float(info["distance"])
    return float(np.linalg.norm(np.asarray(last_obs["achieved_goal"]) - np.asarray(last_obs["desired_goal"])))


def evaluate_goal_policy(
    model: Any,
    env: gym.Env | VecEnv,
    n_eval_episodes: int = 50,
    deterministic: bool = True,
    distance_threshold: float | None = None,
) -> dict[str, Any]:
    """
    Run ``n_eval_episodes`` episodes and measure the final distance to the goal and the success rate.

    The episodes run in SB3's ``evaluate_policy``, whose ``callback`` (called for every env after every step, as
    for SB3's ``EvalCallback``) reads the final distance and success of each finished episode. So, as there,
    episodes are spread evenly over the envs of a VecEnv (so that short episodes do not dominate),
    ``model.predict`` gets the recurrent ``state`` and ``episode_start`` back (a horizon-conditioned GCSL policy
    counts the steps taken in ``state``), and an episode ends where a ``Monitor`` says so, if the env has one. The
    last step's observation is read from ``info["terminal_observation"]``, as VecEnvs reset finished envs
    automatically.

    :param model: anything with SB3's ``predict(obs, state, episode_start, deterministic)``
    :param env: a goal env (Dict observation with ``achieved_goal`` and ``desired_goal``) or a VecEnv of them
    :param n_eval_episodes: number of episodes
    :param deterministic: greedy actions (the paper's evaluation) instead of sampled ones
    :param distance_threshold: if given, success means a final distance below it; otherwise success is
        the env's ``info["is_success"]`` at the last step
    :return: ``success_rate`` and ``final_distance`` (means), and per episode ``successes``,
        ``final_distances`` and ``episode_lengths``
    """
    if n_eval_episodes < 1:
        raise ValueError(f"n_eval_episodes must be at least 1, got {n_eval_episodes}")
    distances: list[float] = []
    successes: list[bool] = []

    def record_episode_end(locals_: dict[str, Any], _globals: dict[str, Any]) -> None:
        info = locals_["info"]
        # evaluate_policy counts an episode where it ends, or where its Monitor reports it (Atari-style life losses)
        if not locals_["done"] or (locals_["is_monitor_wrapped"] and "episode" not in info):
            return
        distance = final_distance(info, info["terminal_observation"])
        if distance_threshold is not None:
            success = distance < distance_threshold
        elif "is_success" in info:
            success = bool(info["is_success"])
        else:
            raise ValueError(
                "The env reports no info['is_success']: pass distance_threshold, or wrap the env "
                "(sb3_gcsl.envs.wrappers.make_goal_env)"
            )
        distances.append(distance)
        successes.append(success)

    _, lengths = evaluate_policy(
        model,
        env,
        n_eval_episodes=n_eval_episodes,
        deterministic=deterministic,
        callback=record_episode_end,
        return_episode_rewards=True,
        warn=False,
    )
    return {
        "success_rate": float(np.mean(successes)),
        "final_distance": float(np.mean(distances)),
        "successes": np.array(successes),
        "final_distances": np.array(distances),
        "episode_lengths": np.array(lengths, dtype=int),
    }


class GoalEvalCallback(EventCallback):
    """
    Periodic goal-reaching evaluation, in the style of SB3's ``EvalCallback``.

    Every ``eval_freq`` calls (steps of the training VecEnv; gradient steps in ``GCSL.train_offline``) it runs
    ``evaluate_goal_policy``, records ``eval/success_rate`` and ``eval/final_distance``, appends to
    ``<log_path>/evaluations.npz`` (timesteps, gradient_steps, success_rate, final_distance and the per-episode arrays)
    and ``<log_path>/evaluations.csv``, and saves
    ``<best_model_save_path>/best_model`` on a new best (highest success rate, then lowest final distance).

    :param eval_env: the env to evaluate on (a goal env or a VecEnv of them)
    :param callback_on_new_best: called after a new best evaluation
    :param callback_after_eval: called after every evaluation
    :param n_eval_episodes: episodes per evaluation (50 in the paper)
    :param eval_freq: evaluate every ``eval_freq`` calls; 0 or less never evaluates
    :param log_path: folder for ``evaluations.npz`` and ``evaluations.csv`` (none written if None)
    :param best_model_save_path: folder for ``best_model.zip`` (not saved if None)
    :param deterministic: greedy actions
    :param distance_threshold: see ``evaluate_goal_policy``
    :param verbose: 1 prints each evaluation
    """

    def __init__(
        self,
        eval_env: gym.Env | VecEnv,
        callback_on_new_best: BaseCallback | None = None,
        callback_after_eval: BaseCallback | None = None,
        n_eval_episodes: int = 50,
        eval_freq: int = 10_000,
        log_path: str | None = None,
        best_model_save_path: str | None = None,
        deterministic: bool = True,
        distance_threshold: float | None = None,
        verbose: int = 1,
    ) -> None:
        super().__init__(callback_after_eval, verbose=verbose)
        self.callback_on_new_best = callback_on_new_best
        if self.callback_on_new_best is not None:
            self.callback_on_new_best.parent = self
        if not isinstance(eval_env, VecEnv):
            eval_env = DummyVecEnv([lambda: eval_env])  # type: ignore[list-item, return-value]
        self.eval_env = eval_env
        self.n_eval_episodes = n_eval_episodes
        self.eval_freq = eval_freq
        self.log_path = log_path
        self.best_model_save_path = best_model_save_path
        self.deterministic = deterministic
        self.distance_threshold = distance_threshold
        self.best_score = (-np.inf, -np.inf)
        self.last_result: dict[str, Any] = {}
        self.evaluations: dict[str, list] = {
            "timesteps": [],
            # The model's gradient steps so far: the x-axis of evaluations during GCSL.train_offline, which takes no
            # env steps
            "gradient_steps": [],
            "success_rate": [],
            "final_distance": [],
            "successes": [],
            "final_distances": [],
            "episode_lengths": [],
        }

    def _init_callback(self) -> None:
        for path in (self.log_path, self.best_model_save_path):
            if path is not None:
                os.makedirs(path, exist_ok=True)
        if self.callback_on_new_best is not None:
            self.callback_on_new_best.init_callback(self.model)

    def _on_step(self) -> bool:
        if self.eval_freq <= 0 or self.n_calls % self.eval_freq != 0:
            return True
        if self.model.get_vec_normalize_env() is not None:
            sync_envs_normalization(self.training_env, self.eval_env)
        result = evaluate_goal_policy(
            self.model, self.eval_env, self.n_eval_episodes, self.deterministic, self.distance_threshold
        )
        self.last_result = result
        self.evaluations["timesteps"].append(self.num_timesteps)
        self.evaluations["gradient_steps"].append(int(getattr(self.model, "_n_updates", 0)))
        for key in list(self.evaluations)[2:]:
            self.evaluations[key].append(result[key])
        if self.log_path is not None:
            self._save_evaluations()

        if self.verbose >= 1:
            print(
                f"Eval num_timesteps={self.num_timesteps}, success rate={100 * result['success_rate']:.1f}%, "
                f"final distance={result['final_distance']:.4f}"
            )
        self.logger.record("eval/success_rate", result["success_rate"])
        self.logger.record("eval/final_distance", result["final_distance"])
        self.logger.record("time/total_timesteps", self.num_timesteps, exclude="tensorboard")
        self.logger.dump(self.num_timesteps)

        continue_training = True
        score = (result["success_rate"], -result["final_distance"])
        if score > self.best_score:
            self.best_score = score
            if self.verbose >= 1:
                print("New best goal-reaching performance!")
            if self.best_model_save_path is not None:
                self.model.save(os.path.join(self.best_model_save_path, "best_model"))
            if self.callback_on_new_best is not None:
                continue_training = self.callback_on_new_best.on_step()
        if self.callback is not None:
            continue_training = continue_training and self._on_event()
        return continue_training

    def _save_evaluations(self) -> None:
        assert self.log_path is not None
        np.savez(os.path.join(self.log_path, "evaluations.npz"), **{k: np.array(v) for k, v in self.evaluations.items()})
        table = np.column_stack([self.evaluations[k] for k in ("timesteps", "success_rate", "final_distance")])
        np.savetxt(
            os.path.join(self.log_path, "evaluations.csv"),
            table,
            delimiter=",",
            header="timesteps,success_rate,final_distance",
            comments="",
            fmt=["%d", "%.6f", "%.6f"],
        )

    def update_child_locals(self, locals_: dict[str, Any]) -> None:
        """
        Update the references to the local variables.

        :param locals_: the local variables during rollout collection
        """
        if self.callback:
            self.callback.update_locals(locals_)
