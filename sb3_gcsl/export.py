"""Export of a trained GCSL policy to ONNX, to act with ``onnxruntime`` and numpy alone (no SB3, torch or pickle)."""

import copy
import importlib.util
import os
import warnings

import numpy as np
import torch as th
from gymnasium import spaces
from torch import nn

from sb3_gcsl.gcsl import GCSL
from sb3_gcsl.gcsl.policies import GCSLPolicy
from sb3_gcsl.hgcsl.policies import HGCSLPolicy

HORIZON_INPUT = "remaining_horizon"
ACTION_OUTPUT = "action"


class GreedyActionModule(nn.Module):
    """
    The greedy action of a ``GCSLPolicy`` in the env's action space, as one torch module: what
    ``policy.predict(obs, deterministic=True)`` returns, for export to ONNX.

    Its inputs are the observation dict's entries in the order of ``policy.observation_space`` (each with a batch
    dimension, in the space's dtype), then the remaining horizon (shape (batch,), float32) for a horizon-conditioned
    policy. It preprocesses them as SB3 does (``preprocess_obs``, inside the policy's features extractor), takes the
    most likely bin of the logits and maps it to an env action: Box actions unscaled to the space's bounds and clipped,
    Discrete and MultiDiscrete actions as ints of the space's dtype.

    :param policy: the trained policy (it is used as is: pass a copy on the CPU, in evaluation mode, to export it)
    """

    def __init__(self, policy: GCSLPolicy):
        super().__init__()
        self.policy = policy
        self.observation_keys = list(policy.observation_space.spaces)
        self.takes_horizon = policy.horizon_conditioned
        action_space = policy.action_space
        self.action_dtype = _torch_dtype(action_space.dtype)
        self.is_box = isinstance(action_space, spaces.Box)
        if self.is_box:
            # SB3's unscale_action computes in the dtype numpy gives float32 actions and the bounds
            compute_dtype = _torch_dtype(np.result_type(np.float32, action_space.low.dtype))
            self.register_buffer("low", th.as_tensor(action_space.low, dtype=compute_dtype), persistent=False)
            self.register_buffer("high", th.as_tensor(action_space.high, dtype=compute_dtype), persistent=False)

    def forward(self, *inputs: th.Tensor) -> th.Tensor:
        """
        :param inputs: the observation entries (in ``observation_keys`` order), then the remaining horizons if the
            policy is horizon-conditioned
        :return: greedy actions in the env's action space, shape ``(batch, *action_space.shape)``
        """
        n_keys = len(self.observation_keys)
        obs = dict(zip(self.observation_keys, inputs[:n_keys], strict=True))
        # The remaining horizon, capped as predict caps it (max_command_horizon)
        horizons = th.clamp(inputs[n_keys], max=self.policy.command_cap) if self.takes_horizon else None
        if isinstance(self.policy, HGCSLPolicy):  # both levels: the most likely subgoal, then the action towards it
            obs = self.policy.towards_subgoals(obs, horizons, deterministic=True)
        actions = self.policy.greedy_actions(self.policy(obs, horizons))
        if self.is_box:
            actions = actions.to(self.low.dtype)
            actions = self.low + (0.5 * (actions + 1.0) * (self.high - self.low))
            actions = th.minimum(th.maximum(actions, self.low), self.high)
        return actions.to(self.action_dtype)


def export_onnx(model: GCSL | GCSLPolicy, path: str | os.PathLike, opset_version: int = 17) -> None:
    """
    Export a trained GCSL policy to an ONNX file that returns its greedy action, so that it can be deployed with
    ``onnxruntime`` and numpy alone (``model.save`` / ``GCSL.load`` unpickle and need SB3).

    The ONNX model has one input per key of ``model.observation_space`` (named after the key, in the key space's
    dtype, batch dimension first and of any size), plus ``"remaining_horizon"`` (float32, shape (batch,)) for a
    horizon-conditioned policy: the number of steps left in the episode, ``max_horizon`` - steps taken (at least 1).
    Its output ``"action"`` is what ``model.predict(obs, deterministic=True)`` returns for a batch of observations
    at that horizon: the most likely action, in the env's action space (Box actions unscaled and clipped to the
    bounds, Discrete and MultiDiscrete actions as ints). Observation preprocessing (flattening, one-hot encoding,
    division of images by 255) is part of the graph; wrappers outside the policy (e.g. ``VecNormalize``) are not.

    :param model: a ``GCSL`` model (its ``acting_policy`` is exported) or a ``GCSLPolicy``
    :param path: the ``.onnx`` file to write
    :param opset_version: ONNX opset of the graph
    """
    policy = getattr(model, "acting_policy", model)  # a model with ema_decay acts with the averaged weights
    if not isinstance(policy, GCSLPolicy):
        raise TypeError(
            f"export_onnx needs a GCSL model or a GCSLPolicy, got {type(model).__name__}. "
            "Load a saved model first: model = GCSL.load(path)."
        )
    if not isinstance(policy.observation_space, spaces.Dict):
        raise TypeError(f"export_onnx needs a Dict observation space, got {type(policy.observation_space).__name__}.")
    if importlib.util.find_spec("onnx") is None:
        raise ImportError("export_onnx needs the onnx package: pip install 'sb3-gcsl[onnx]' (or pip install onnx).")
    if isinstance(policy, HGCSLPolicy) and not policy.ready:
        raise RuntimeError("An HGCSL policy has subgoals only after training: train (or load a trained model) first.")
    policy = copy.deepcopy(policy).to("cpu")
    policy.set_training_mode(False)
    module = GreedyActionModule(policy)
    example_inputs = [_example_input(space) for space in policy.observation_space.spaces.values()]
    input_names = list(module.observation_keys)
    if module.takes_horizon:
        example_inputs.append(th.ones(2, dtype=th.float32))
        input_names.append(HORIZON_INPUT)
    dynamic_axes = {name: {0: "batch"} for name in [*input_names, ACTION_OUTPUT]}
    with warnings.catch_warnings():
        # The TorchScript-based exporter (dynamo=False) is deprecated in favour of torch.export's, which gives the same
        # graph here but takes seconds instead of a fraction of one and needs the onnxscript package too
        warnings.simplefilter("ignore", DeprecationWarning)
        th.onnx.export(
            module,
            tuple(example_inputs),
            os.fspath(path),
            input_names=input_names,
            output_names=[ACTION_OUTPUT],
            dynamic_axes=dynamic_axes,
            opset_version=opset_version,
            dynamo=False,
        )


def _torch_dtype(dtype: np.dtype) -> th.dtype:
    """The torch dtype of a numpy dtype (e.g. of a space)."""
    return th.from_numpy(np.zeros(0, dtype=dtype)).dtype


def _example_input(space: spaces.Space) -> th.Tensor:
    """A batch of two observations of ``space`` (its sample's shape and dtype) to trace the graph with."""
    sample = np.stack([np.asarray(space.sample()) for _ in range(2)])
    return th.as_tensor(sample)
