"""Features extractors of goal-conditioned policies with image observations and image goals."""

from collections.abc import Sequence
from typing import Any

import torch as th
from gymnasium import spaces
from stable_baselines3.common.preprocessing import get_flattened_obs_dim, is_image_space
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

# The paper's convolutional encoder (Ghosh et al., Appendix A.1): kernels, channels and (our choice) strides
ENCODER_KERNELS = (5, 3, 3)
ENCODER_CHANNELS = (16, 32, 32)
ENCODER_STRIDES = (2, 2, 2)


def image_keys(observation_space: spaces.Dict, normalized_image: bool = False) -> list[str]:
    """
    :param observation_space: a ``Dict`` observation space
    :param normalized_image: whether images may already be floats in [0, 1] (then only their shape is checked)
    :return: the keys whose spaces SB3 treats as images (``is_image_space``), in the space's order
    """
    return [
        key
        for key, space in observation_space.spaces.items()
        if is_image_space(space, check_channels=False, normalized_image=normalized_image)
    ]


class GoalImageExtractor(BaseFeaturesExtractor):
    """
    Features of a goal-conditioned observation dict whose observation and goals may be images (the paper's image
    experiments, Figure 4): every image key goes through **one shared** convolutional encoder, the paper's three
    layers (kernels 5, 3, 3; channels 16, 32, 32; ReLU after each) with strides 2, 2, 2, then flattened; the
    features of the keys are concatenated with the other keys, flattened (``get_flattened_obs_dim``).
    For an 84x84 image the feature maps are 40x40, 19x19 and 9x9, so each image gives 32 * 9 * 9 = 2592 features;
    a 36x36 image gives 32 * 3 * 3 = 288. Sharing the encoder between the observation image and the goal images
    embeds a state and a goal alike, which is what a goal-reaching policy compares, and keeps the parameter count
    that of one encoder (16*3*25+16 + 32*16*9+32 + 32*32*9+32 = 15,104 for RGB).

    Images arrive channels first (SB3's ``VecTransposeImage`` transposes channel-last ones), divided by 255 by the
    policy's ``normalize_images`` (SB3's ``preprocess_obs``). All image keys must have one shape.

    :param observation_space: the (transposed) ``Dict`` observation space
    :param normalized_image: whether images are already floats in [0, 1] (set by the policy when
        ``normalize_images=False``, as SB3 does for its ``CombinedExtractor``)
    :param skip_keys: observation keys left out of the features. GCSL skips ``achieved_goal`` when it is the
        observation image itself (``GCSLReplayBuffer(achieved_goal_key=...)``, the image envs): encoding the same image
        twice adds nothing and costs a third of the encoder's work
    """

    def __init__(self, observation_space: spaces.Dict, normalized_image: bool = False, skip_keys: Sequence[str] = ()):
        if not isinstance(observation_space, spaces.Dict):
            raise TypeError(f"GoalImageExtractor needs a Dict observation space, got {type(observation_space).__name__}.")
        unknown = sorted(set(skip_keys) - set(observation_space.spaces))
        if unknown:
            raise ValueError(f"skip_keys {unknown} are not keys of the observation space ({list(observation_space.spaces)}).")
        keys = [key for key in image_keys(observation_space, normalized_image) if key not in skip_keys]
        if not keys:
            raise ValueError(
                f"GoalImageExtractor needs at least one image key (a uint8 Box of shape (C, H, W)); the observation space "
                f"has none: {observation_space}. Use SB3's CombinedExtractor for state observations."
            )
        shapes = {observation_space[key].shape for key in keys}
        if len(shapes) > 1:
            raise ValueError(
                f"GoalImageExtractor shares one encoder between the image keys {keys}, so they need one shape; got "
                f"{sorted(shapes)}."
            )
        (shape,) = shapes
        layers: list[nn.Module] = []
        in_channels = shape[0]
        for kernel, channels, stride in zip(ENCODER_KERNELS, ENCODER_CHANNELS, ENCODER_STRIDES, strict=True):
            layers += [nn.Conv2d(in_channels, channels, kernel_size=kernel, stride=stride), nn.ReLU()]
            in_channels = channels
        encoder = nn.Sequential(*layers, nn.Flatten())
        try:
            with th.no_grad():
                image_dim = int(encoder(th.zeros(1, *shape)).shape[1])
        except RuntimeError as error:
            raise ValueError(
                f"Images of shape {shape} are too small for the encoder (kernels {ENCODER_KERNELS}, strides "
                f"{ENCODER_STRIDES}): they need at least 17x17 pixels, channels first."
            ) from error
        other_keys = [key for key in observation_space.spaces if key not in keys and key not in skip_keys]
        other_dims = {key: get_flattened_obs_dim(observation_space[key]) for key in other_keys}
        super().__init__(observation_space, features_dim=image_dim * len(keys) + sum(other_dims.values()))
        self.encoder = encoder
        self.image_keys = keys
        self.other_keys = other_keys
        self.image_dim = image_dim

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:  # type: ignore[override]
        """
        :param observations: the preprocessed observation dict (images as floats, channels first)
        :return: features, shape (batch, features_dim): the encoded images in ``image_keys`` order, then the other keys
        """
        batch_size = observations[self.image_keys[0]].shape[0]
        # One encoder call for all image keys: stack them along the batch axis
        images = th.cat([observations[key] for key in self.image_keys], dim=0)
        encoded = self.encoder(images).reshape(len(self.image_keys), batch_size, self.image_dim)
        features = [encoded[index] for index in range(len(self.image_keys))]
        features += [th.flatten(observations[key], start_dim=1) for key in self.other_keys]
        return th.cat(features, dim=1)


class KeysExtractor(BaseFeaturesExtractor):
    """
    Features of a state-based observation dict: the flattened entries of the given keys, concatenated in that order.
    Unlike SB3's ``CombinedExtractor``, which flattens every key in the space's order, it leaves keys out: for an env
    whose ``achieved_goal`` is a copy of its ``observation`` (OGBench's envs), ``keys=("observation", "desired_goal")``
    gives the network OGBench's input ``concat(observation, goal)``.

    :param observation_space: a ``Dict`` observation space
    :param keys: the keys to use, in order
    """

    def __init__(self, observation_space: spaces.Dict, keys: Sequence[str] = ("observation", "desired_goal")):
        if not isinstance(observation_space, spaces.Dict):
            raise TypeError(f"KeysExtractor needs a Dict observation space, got {type(observation_space).__name__}.")
        keys = list(keys)
        unknown = [key for key in keys if key not in observation_space.spaces]
        if not keys or unknown:
            raise ValueError(
                f"KeysExtractor's keys {keys} must be a non-empty list of keys of the observation space "
                f"({list(observation_space.spaces)})."
            )
        super().__init__(observation_space, features_dim=sum(get_flattened_obs_dim(observation_space[key]) for key in keys))
        self.keys = keys

    def forward(self, observations: dict[str, th.Tensor]) -> th.Tensor:  # type: ignore[override]
        """
        :param observations: the preprocessed observation dict
        :return: features, shape (batch, features_dim)
        """
        return th.cat([th.flatten(observations[key], start_dim=1) for key in self.keys], dim=1)


class TanhGELU(nn.GELU):
    """GELU with the tanh approximation: JAX's ``nn.gelu`` default, the activation of OGBench's networks."""

    def __init__(self) -> None:
        super().__init__(approximate="tanh")


WEIGHT_INITS = ("default", "xavier")


def init_mlp(mlp: nn.Sequential, weight_init: str, output_gain: float = 0.1) -> None:
    """
    Initialise an MLP's linear layers.

    :param mlp: the MLP (its ``nn.Linear`` layers, the last one being the output layer)
    :param weight_init: ``"default"`` (PyTorch's, left as it is) or ``"xavier"``: Xavier-uniform weights and zero
        biases, the output layer's weights scaled by ``output_gain``. With the default gain of 0.1 this is OGBench's
        init (Flax ``variance_scaling(1, "fan_avg", "uniform")`` kernels, ``variance_scaling(0.01, ...)`` for the
        actor's output layer, zero biases)
    :param output_gain: gain of the output layer's Xavier-uniform init
    """
    if weight_init not in WEIGHT_INITS:
        raise ValueError(f"weight_init must be one of {WEIGHT_INITS}, got {weight_init!r}.")
    if weight_init == "default":
        return
    linears = [module for module in mlp if isinstance(module, nn.Linear)]
    for index, linear in enumerate(linears):
        nn.init.xavier_uniform_(linear.weight, gain=output_gain if index == len(linears) - 1 else 1.0)
        nn.init.zeros_(linear.bias)


def skip_duplicate_image(
    env: VecEnv, observation_space: spaces.Dict, replay_buffer_kwargs: dict[str, Any], policy_kwargs: dict[str, Any]
) -> None:
    """
    When the achieved goal is an observation image (the image envs' ``achieved_goal_key``, or
    ``replay_buffer_kwargs``), the default image encoder leaves ``achieved_goal`` out of the policy's input: it is
    that same image. Decided at construction and written into the kwargs (saved with the model), so that a loaded model
    keeps its layout.

    :param env: the model's env
    :param observation_space: its observation space
    :param replay_buffer_kwargs: the model's replay buffer kwargs (``achieved_goal_key`` is set from the env's)
    :param policy_kwargs: the model's policy kwargs (``features_extractor_kwargs`` gains ``skip_keys``)
    """
    if "achieved_goal_key" not in replay_buffer_kwargs and env.has_attr("achieved_goal_key"):
        replay_buffer_kwargs["achieved_goal_key"] = env.get_attr("achieved_goal_key", indices=[0])[0]
    key = replay_buffer_kwargs.get("achieved_goal_key")
    extractor = policy_kwargs.get("features_extractor_class")
    if (
        key in image_keys(observation_space)
        and key != "achieved_goal"
        and (extractor is None or issubclass(extractor, GoalImageExtractor))
    ):
        policy_kwargs["features_extractor_kwargs"] = {
            "skip_keys": ("achieved_goal",),
            **policy_kwargs.get("features_extractor_kwargs", {}),
        }
