"""
Training from a fixed dataset: the offline defaults (``OFFLINE_DEFAULTS``), ``GCSL.from_demonstrations`` (a model
built with them, its replay buffer holding the data), ``add_demonstrations`` and ``train_offline`` (gradient steps
with no env interaction, the ``train/*`` values averaged over each log interval, callbacks called per gradient step,
an optional progress bar).
"""

import sys
import time
import warnings
from typing import TYPE_CHECKING, Any, TypeVar

from stable_baselines3.common.callbacks import CallbackList, ProgressBarCallback
from stable_baselines3.common.type_aliases import GymEnv, MaybeCallback
from stable_baselines3.common.utils import configure_logger

from sb3_gcsl.common.datasets import count_transitions, prepare_episodes
from sb3_gcsl.common.validation import check_int

if TYPE_CHECKING:
    from sb3_gcsl.gcsl.gcsl import GCSL

SelfOffline = TypeVar("SelfOffline", bound="OfflineTraining")

# What GCSL.from_demonstrations sets where its caller does not: the configuration that reached the most goals when
# trained offline on OGBench's datasets and on FetchReach-v4 demonstrations (docs/recipe.md; the online defaults are
# GCSL's own). A categorical head over 9 bins per Box action dimension, goals drawn as "a state, then a goal from its
# own future" (OGBench's rule), acting with the moving average of the trained weights, and no WGCSL weights (the
# online default on long time limits, unmeasured offline).
OFFLINE_DEFAULTS: dict[str, Any] = dict(
    policy_kwargs=dict(n_bins=9),
    replay_buffer_kwargs=dict(goal_sampling="future"),
    ema_decay=0.999,
    advantage_weights=False,
)


def with_offline_defaults(kwargs: dict[str, Any]) -> dict[str, Any]:
    """
    :param kwargs: keyword arguments of ``GCSL``
    :return: a copy with ``OFFLINE_DEFAULTS`` filled in where ``kwargs`` leaves them unset (``n_bins`` only for the
        categorical head)
    """
    merged = {**kwargs, **{key: kwargs.get(key, OFFLINE_DEFAULTS[key]) for key in ("ema_decay", "advantage_weights")}}
    for key in ("policy_kwargs", "replay_buffer_kwargs"):
        merged[key] = {**OFFLINE_DEFAULTS[key], **(kwargs.get(key) or {})}
    if merged["policy_kwargs"].get("action_head", "categorical") != "categorical":
        del merged["policy_kwargs"]["n_bins"]
    return merged


def _point_to_the_gaussian_configuration(model: "GCSL", episode_length: float) -> None:
    """
    Warn where the data's episodes are less than half or more than twice the env's time limit and the policy is
    categorical: on such data (OGBench's stitch datasets, 200-step episodes for a limit of 1,000, and cube-single-play,
    1,000 for 200) the Gaussian configuration ``get_preset("gaussian-512")`` reached more goals (docs/recipe.md).

    :param model: the model built by ``from_demonstrations``
    :param episode_length: the data's mean episode length
    """
    if not model.points_to_the_gaussian_configuration or model.horizon is None or model.policy.discretizer is None:
        return
    if not 0.5 <= episode_length / model.horizon <= 2.0:
        warnings.warn(
            f"The data's episodes ({episode_length:.0f} steps on average) are far from the env's time limit "
            f"({model.horizon}): on such data (OGBench's stitch and cube datasets) the Gaussian configuration "
            '**sb3_gcsl.presets.get_preset("gaussian-512") reached more goals than the offline defaults (docs/recipe.md).',
            stacklevel=3,
        )


class OfflineTraining:
    """GCSL's methods for data it did not collect (see the module docstring)."""

    # Whether from_demonstrations points to get_preset("gaussian-512") on data whose episodes are far from the time limit
    points_to_the_gaussian_configuration = True

    @classmethod
    def from_demonstrations(cls: type[SelfOffline], policy: Any, env: GymEnv | str, source: Any, **kwargs: Any) -> SelfOffline:
        """
        The offline path: ``cls(policy, env, **kwargs)`` with the offline defaults (``OFFLINE_DEFAULTS``: 9 bins,
        goals from each state's own future, acting with the moving average of the weights, no WGCSL weights) wherever
        ``kwargs`` leaves them unset, a replay buffer of the data's size (at least one episode per env) unless
        ``buffer_size`` is given, and ``source`` added to it (``add_demonstrations``). Train it with ``train_offline``.

        :param policy: the policy (``"MultiInputPolicy"``)
        :param env: the env the data was recorded on (its spaces, time limit and goals)
        :param source: what ``add_demonstrations`` takes (episodes, a Minari dataset or its id)
        :param kwargs: other keyword arguments of the algorithm; they take precedence over the offline defaults
        :return: the model, its replay buffer holding the data
        """
        episodes, n_episodes, transitions = count_transitions(source)
        given_weights = "advantage_weights" in kwargs
        kwargs = with_offline_defaults(kwargs)
        if cls._fixed_advantage_weights is not None and not given_weights:  # type: ignore[attr-defined]
            del kwargs["advantage_weights"]  # WGCSL's and HGCSL's are their own
        if "buffer_size" in kwargs:
            model = cls(policy, env, **kwargs)  # type: ignore[call-arg]
        else:  # sized once the model knows its time limit and envs (a placeholder passes the constructor's check)
            model = cls(policy, env, buffer_size=sys.maxsize, _init_setup_model=False, **kwargs)  # type: ignore[call-arg]
            model.buffer_size = max(transitions, (model.horizon or 1) * model.n_envs)  # type: ignore[attr-defined]
            model._setup_model()  # type: ignore[attr-defined]
        with warnings.catch_warnings():  # the bins are the measured choice: their mapping error is no news here
            warnings.filterwarnings("ignore", message="add_demonstrations mapped")
            model.add_demonstrations(episodes)  # type: ignore[attr-defined]
        _point_to_the_gaussian_configuration(model, transitions / max(n_episodes, 1))
        return model

    def add_demonstrations(self: "GCSL", source: Any) -> int:
        """
        Put whole episodes (demonstrations, offline data) into the replay buffer as finished trajectories, so that
        relabeling uses them at once (paper Section 5.4: GCSL "simply adds the expert data to the initial dataset").
        Every episode is checked first (observation keys and shapes, T + 1 observations for T actions, finite values,
        actions inside the action space): on an error nothing is added. Continuous actions are mapped to the nearest
        of the policy's bins, and the mapping error is reported in one warning. See ``docs/demonstrations.md``.

        :param source: a ``minari.MinariDataset`` with the model's spaces, the id of a local Minari dataset, or an
            iterable of episodes laid out as Minari's ``EpisodeData`` (objects or dicts with ``observations``, a dict of
            arrays with T + 1 rows, the initial observation first, and ``actions``, T rows in the env's action space)
        :return: the number of transitions added
        """
        episodes, mapping = prepare_episodes(source, self.policy)
        self.replay_buffer.add_episodes(episodes)
        if mapping is not None:
            mapping.warn_if_inexact(self.policy.discretizer.sizes)  # type: ignore[union-attr]
        return sum(len(actions) for _, actions in episodes)

    def train_offline(
        self: SelfOffline,
        gradient_steps: int,
        batch_size: int | None = None,
        callback: MaybeCallback = None,
        log_interval: int = 1000,
        tb_log_name: str = "GCSL_offline",
        progress_bar: bool = False,
        total_gradient_steps: int | None = None,
    ) -> SelfOffline:
        """
        GCSL's supervised update on what the replay buffer holds (e.g. after ``add_demonstrations``), with no env
        interaction: ``num_timesteps`` does not move and the env is never reset or stepped. ``learn`` can follow,
        online, with the same buffer.

        Callbacks get one ``on_step`` call per gradient step, so their step counters (``n_calls``, e.g. the
        ``eval_freq`` of ``GoalEvalCallback`` or ``EvalCallback``) count gradient steps here.

        :param gradient_steps: number of gradient steps
        :param batch_size: minibatch size (None: the model's ``batch_size``)
        :param callback: callback(s) called after every gradient step (SB3's ``MaybeCallback``)
        :param log_interval: number of gradient steps between two dumps of the ``train/*`` values (their means over
            the interval), with ``train/n_updates`` as the step; 0 dumps once at the end
        :param tb_log_name: name of the tensorboard run
        :param progress_bar: display a progress bar of the gradient steps (tqdm and rich)
        :param total_gradient_steps: the gradient steps a learning-rate schedule runs over (its remaining progress from
            1 to 0), counted from the model's first update (``model._n_updates``, saved with it), so that training in
            segments, or on from a checkpoint, follows one schedule; None: this call's ``gradient_steps``
        :return: the trained model
        """
        check_int("gradient_steps", gradient_steps, low=1)
        check_int("log_interval", log_interval)
        if total_gradient_steps is not None:
            check_int("total_gradient_steps", total_gradient_steps, low=1)
        batch_size = self.batch_size if batch_size is None else batch_size
        check_int("batch_size", batch_size, low=1)
        if self.replay_buffer is None or not self._has_finished_episode():
            raise RuntimeError(
                "train_offline needs finished episodes in the replay buffer: call model.add_demonstrations(...) first."
            )

        if self.num_timesteps == 0 and self.ema_decay == 0 and self.replay_buffer.goal_sampling == "pairs":
            warnings.warn(
                "train_offline on a model with GCSL's online defaults (uniform (t, t + h) pairs, no moving average): "
                "GCSL.from_demonstrations(policy, env, data) builds the offline defaults, which reached more goals "
                "offline (docs/recipe.md).",
                stacklevel=2,
            )
        if total_gradient_steps is None:
            first, total_gradient_steps = 0, gradient_steps
        else:
            first = self._n_updates  # type: ignore[attr-defined]
        offline_training_loop(
            self, gradient_steps, batch_size, callback, log_interval, tb_log_name, progress_bar, (first, total_gradient_steps)
        )
        return self


def offline_training_loop(
    model: "GCSL",
    gradient_steps: int,
    batch_size: int,
    callback: MaybeCallback,
    log_interval: int,
    tb_log_name: str,
    progress_bar: bool,
    schedule: tuple[int, int],
) -> None:
    """
    ``GCSL.train_offline``'s loop (its arguments checked): ``gradient_steps`` calls of ``model.train(1)``, each
    followed by one ``callback.on_step()`` (whose ``locals`` hold the ``model``); the ``train/*`` values are averaged
    over each ``log_interval`` steps and dumped with the total number of gradient steps as the x-axis. ``schedule`` is
    (the schedule's steps already done, its length): the first step's remaining progress is 1 - done / length.
    """
    if not model._custom_logger:
        model._logger = configure_logger(model.verbose, model.tensorboard_log, tb_log_name, True)
    callback = model._init_callback(callback)
    if progress_bar:
        callback = CallbackList([callback, _GradientStepProgressBar()])
        callback.init_callback(model)
    logger = model.logger
    start_time = time.time()
    sums: dict[str, float] = {}
    n_summed = 0
    callback.on_training_start(locals(), globals())
    for step in range(gradient_steps):
        model._current_progress_remaining = max(0.0, 1.0 - (schedule[0] + step) / schedule[1])
        model.train(gradient_steps=1, batch_size=batch_size)
        # train() records the values of its one step: average them over the log interval, as train(n) does over n
        for key, value in logger.name_to_value.items():
            if key.startswith("train/") and key != "train/n_updates" and isinstance(value, (int, float)):
                sums[key] = sums.get(key, 0.0) + value
        n_summed += 1
        if log_interval > 0 and (step + 1) % log_interval == 0:
            _dump_offline_logs(model, sums, n_summed, start_time, step + 1)
            sums, n_summed = {}, 0
        callback.update_locals(locals())
        if not callback.on_step():
            break
    if n_summed > 0:
        _dump_offline_logs(model, sums, n_summed, start_time, step + 1)
    callback.on_training_end()


class _GradientStepProgressBar(ProgressBarCallback):
    """SB3's progress bar, counting gradient steps."""

    def _on_training_start(self) -> None:
        from tqdm import TqdmExperimentalWarning
        from tqdm.rich import tqdm

        # SB3 silences this warning with a filter at import, which a reset of the filters (pytest, -W) undoes
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TqdmExperimentalWarning)
            self.pbar = tqdm(total=self.locals["gradient_steps"])

    def _on_step(self) -> bool:
        self.pbar.update(1)
        return True


def _dump_offline_logs(model: "GCSL", sums: dict[str, float], n_summed: int, start_time: float, steps: int) -> None:
    logger = model.logger
    for key, total in sums.items():
        logger.record(key, total / max(n_summed, 1), exclude=logger.name_to_excluded.get(key))
    elapsed = max(time.time() - start_time, 1e-9)
    logger.record("time/gradient_steps", steps)
    logger.record("time/gradient_steps_per_second", int(steps / elapsed))
    logger.record("time/time_elapsed", int(elapsed), exclude="tensorboard")
    logger.dump(step=model._n_updates)
