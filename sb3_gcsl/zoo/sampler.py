"""
Optuna sampler of GCSL hyperparameters for ``python -m rl_zoo3.train --algo gcsl -optimize``.

Like rl_zoo3's own samplers, :func:`sample_gcsl_params` draws named trial parameters and
:func:`convert_gcsl_params` turns them into GCSL keyword arguments; the converter alone rebuilds them from a stored
trial (``--storage ... --study-name ... --trial-id N``).
"""

from typing import Any

import optuna

from sb3_gcsl.common.horizon import DEFAULT_HORIZON

# Policy sizes; "paper" is the authors' MLP (paper Appendix A.1, [400, 300] ReLU).
NET_ARCHS = {"small": [64, 64], "medium": [256, 256], "paper": [400, 300], "big": [512, 512, 512]}
# Environment steps per training block of the sampled trials: the horizon of every paper task (one block per
# episode there). A block of steps, unlike an episode, lets ``gradient_steps`` express a ratio to env steps.
TRAIN_BLOCK_STEPS = DEFAULT_HORIZON


def sample_gcsl_params(trial: optuna.Trial, n_actions: int, n_envs: int, additional_args: dict) -> dict[str, Any]:
    """
    Sample GCSL hyperparameters (rl_zoo3 ``HYPERPARAMS_SAMPLER`` signature).

    :param trial: the Optuna trial
    :param n_actions: action dimension of a Box action space (unused: GCSL has no action noise)
    :param n_envs: number of training envs (unused: the gradient-step ratio is counted per env)
    :param additional_args: rl_zoo3's extra arguments (HER replay buffer settings, unused)
    :return: keyword arguments for ``GCSL``
    """
    trial.suggest_float("learning_rate", 1e-4, 3e-3, log=True)
    trial.suggest_categorical("batch_size", [64, 128, 256, 512])
    trial.suggest_categorical("net_arch", list(NET_ARCHS))
    # Odd counts keep a bin at the action space's centre (zero force for symmetric boxes)
    trial.suggest_int("n_bins", 3, 9, step=2)
    # pi_explore proportional to pi^alpha: below 1 flatter (more exploration), above 1 greedier
    trial.suggest_float("exploration_alpha", 0.25, 4.0, log=True)
    trial.suggest_categorical("gradient_steps_per_env_step", [0.25, 0.5, 1.0, 2.0])
    trial.suggest_categorical("learning_starts", [250, 1000, 5000])
    trial.suggest_categorical("random_exploration_steps", [0, 2000, 10_000, 20_000])
    return convert_gcsl_params(trial.params)


def convert_gcsl_params(sampled_params: dict[str, Any]) -> dict[str, Any]:
    """
    Turn sampled trial parameters into GCSL keyword arguments (rl_zoo3 ``HYPERPARAMS_CONVERTER`` signature).

    :param sampled_params: the trial's parameters, as drawn by :func:`sample_gcsl_params`
    :return: keyword arguments for ``GCSL``
    """
    hyperparams = dict(sampled_params)
    net_arch = NET_ARCHS[hyperparams.pop("net_arch")]
    n_bins = hyperparams.pop("n_bins")
    gradient_steps_per_env_step = hyperparams.pop("gradient_steps_per_env_step")
    return {
        **hyperparams,
        "train_freq": (TRAIN_BLOCK_STEPS, "step"),
        "gradient_steps": max(1, round(gradient_steps_per_env_step * TRAIN_BLOCK_STEPS)),
        "policy_kwargs": {"net_arch": net_arch, "n_bins": n_bins},
    }
