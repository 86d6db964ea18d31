"""
GCSL's supervised update on a fixed buffer (``GCSL.train_offline``): gradient steps with no env interaction, the
``train/*`` values averaged over each log interval, callbacks called per gradient step, an optional progress bar.
"""

import time
import warnings
from typing import TYPE_CHECKING

from stable_baselines3.common.callbacks import CallbackList, ProgressBarCallback
from stable_baselines3.common.type_aliases import MaybeCallback
from stable_baselines3.common.utils import configure_logger

if TYPE_CHECKING:
    from sb3_gcsl.gcsl.gcsl import GCSL


def offline_training_loop(
    model: "GCSL",
    gradient_steps: int,
    batch_size: int,
    callback: MaybeCallback,
    log_interval: int,
    tb_log_name: str,
    progress_bar: bool,
) -> None:
    """
    ``GCSL.train_offline``'s loop (its arguments checked): ``gradient_steps`` calls of ``model.train(1)``, each
    followed by one ``callback.on_step()`` (whose ``locals`` hold the ``model``); the ``train/*`` values are averaged
    over each ``log_interval`` steps and dumped with the total number of gradient steps as the x-axis.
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
        model._current_progress_remaining = 1.0 - step / gradient_steps  # a learning rate schedule runs over the steps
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
