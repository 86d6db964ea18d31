"""The paper's convolutional encoder as GCSLPolicy's default for image keys, and image models end to end."""

import platform
import subprocess
import sys

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.torch_layers import CombinedExtractor
from torch import nn

import sb3_gcsl.envs  # noqa: F401  (registers GoalLunarLanderImage-v0)
import tests.goal_envs  # noqa: F401  (registers PointGoalImage-v0)
from sb3_gcsl import GCSL, GCSLPolicy
from sb3_gcsl.common.torch_layers import GoalImageExtractor

IMAGE = spaces.Box(0, 255, (3, 84, 84), np.uint8)  # channels first, as after VecTransposeImage
ACTIONS = spaces.Box(-1, 1, (2,), np.float32)


def image_goal_space(**extra: spaces.Space) -> spaces.Dict:
    return spaces.Dict({"observation": IMAGE, "achieved_goal": IMAGE, "desired_goal": IMAGE, **extra})


def test_encoder_layout():
    extractor = GoalImageExtractor(image_goal_space(state=spaces.Box(-1, 1, (8,), np.float32)))
    convs = [layer for layer in extractor.encoder if isinstance(layer, nn.Conv2d)]
    assert [(c.in_channels, c.out_channels, c.kernel_size, c.stride) for c in convs] == [
        (3, 16, (5, 5), (2, 2)),
        (16, 32, (3, 3), (2, 2)),
        (32, 32, (3, 3), (2, 2)),
    ]
    assert sum(isinstance(layer, nn.ReLU) for layer in extractor.encoder) == 3
    # 84 -> 40 -> 19 -> 9: 32 * 9 * 9 features per image, three images, then the 8-D state
    assert extractor.image_dim == 2592 and extractor.features_dim == 3 * 2592 + 8
    assert extractor.image_keys == [
        "achieved_goal",
        "desired_goal",
        "observation",
    ]  # Dict spaces sort their keys and extractor.other_keys == ["state"]
    # one encoder for all images: 16*3*25+16 + 32*16*9+32 + 32*32*9+32 parameters in all
    assert sum(p.numel() for p in extractor.parameters()) == 15_104
    obs = {key: th.rand(5, *IMAGE.shape) for key in ("observation", "achieved_goal", "desired_goal")}
    obs["state"] = th.rand(5, 8)
    features = extractor(obs)
    assert features.shape == (5, 3 * 2592 + 8)
    # shared weights: each image key's features are the encoder's output on that image
    for index, key in enumerate(extractor.image_keys):
        th.testing.assert_close(features[:, index * 2592 : (index + 1) * 2592], extractor.encoder(obs[key]))
    th.testing.assert_close(features[:, -8:], obs["state"])


def test_policy_default_extractor_and_normalization():
    policy = GCSLPolicy(image_goal_space(), ACTIONS, lambda _: 1e-3)
    assert isinstance(policy.features_extractor, GoalImageExtractor) and policy.normalize_images
    # uint8 images are divided by 255 before the encoder (SB3's preprocess_obs)
    obs = {key: th.full((2, *IMAGE.shape), 255, dtype=th.uint8) for key in ("observation", "achieved_goal", "desired_goal")}
    features = policy.extract_features(obs, policy.features_extractor)
    ones = th.ones(2, *IMAGE.shape)
    th.testing.assert_close(features[:, :2592], policy.features_extractor.encoder(ones))
    # float images in [0, 1] without normalization, as SB3's CombinedExtractor with normalized_image=True
    float_image = spaces.Box(0, 1, (3, 84, 84), np.float32)
    float_space = spaces.Dict({"observation": float_image, "achieved_goal": float_image, "desired_goal": float_image})
    unnormalized = GCSLPolicy(float_space, ACTIONS, lambda _: 1e-3, normalize_images=False)
    assert isinstance(unnormalized.features_extractor, GoalImageExtractor)
    assert unnormalized.features_extractor_kwargs == {"normalized_image": True}
    # state spaces keep SB3's CombinedExtractor
    state = spaces.Box(-1, 1, (2,), np.float32)
    state_policy = GCSLPolicy(
        spaces.Dict(dict.fromkeys(("observation", "achieved_goal", "desired_goal"), state)), ACTIONS, lambda _: 1e-3
    )
    assert isinstance(state_policy.features_extractor, CombinedExtractor)


@pytest.mark.parametrize(
    "observation_space, match",
    [
        (image_goal_space(wrist=spaces.Box(0, 255, (3, 64, 64), np.uint8)), "need one shape"),
        (spaces.Dict({"observation": spaces.Box(0, 255, (3, 12, 12), np.uint8)}), "too small"),
        (spaces.Dict({"observation": spaces.Box(-1, 1, (2,), np.float32)}), "at least one image key"),
    ],
)
def test_extractor_errors(observation_space, match):
    with pytest.raises(ValueError, match=match):
        GoalImageExtractor(observation_space)


def test_image_model_save_load_predict(tmp_path):
    # PointGoalImage-v0 has a 36x36x1 image key beside 2-D state and goals; SB3 transposes it to 1x36x36
    model = GCSL("MultiInputPolicy", "PointGoalImage-v0", learning_starts=40, policy_kwargs=dict(net_arch=[32]), seed=0)
    extractor = model.policy.features_extractor
    assert isinstance(extractor, GoalImageExtractor) and extractor.image_keys == ["image"]
    assert extractor.features_dim == 32 * 3 * 3 + 3 * 2  # 36 -> 16 -> 7 -> 3
    model.learn(80)
    env = model.get_env()
    obs = env.reset()
    assert obs["image"].shape == (1, 1, 36, 36)
    action, _ = model.predict(obs, deterministic=True)
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model", env=env)
    assert isinstance(loaded.policy.features_extractor, GoalImageExtractor)
    np.testing.assert_array_equal(loaded.predict(obs, deterministic=True)[0], action)
    for name, value in model.policy.state_dict().items():
        th.testing.assert_close(loaded.policy.state_dict()[name], value)


def test_skip_keys_leave_a_key_out_of_the_features():
    extractor = GoalImageExtractor(image_goal_space(state=spaces.Box(-1, 1, (8,), np.float32)), skip_keys=("achieved_goal",))
    assert extractor.image_keys == ["desired_goal", "observation"] and extractor.other_keys == ["state"]
    assert extractor.features_dim == 2 * 2592 + 8
    obs = {key: th.rand(2, *IMAGE.shape) for key in ("observation", "achieved_goal", "desired_goal")}
    obs["state"] = th.rand(2, 8)
    assert extractor(obs).shape == (2, 2 * 2592 + 8)
    with pytest.raises(ValueError, match="not keys of the observation space"):
        GoalImageExtractor(image_goal_space(), skip_keys=("goal_image",))


@pytest.mark.slow
def test_image_env_policy_skips_the_achieved_goal_that_is_the_observation(tmp_path):
    # GoalLunarLanderImage-v0: achieved_goal is the observation image (achieved_goal_key), so it is encoded once
    model = GCSL("MultiInputPolicy", "GoalLunarLanderImage-v0", buffer_size=500, learning_starts=60, seed=0)
    assert model.replay_buffer.achieved_goal_key == "observation"
    extractor = model.policy.features_extractor
    assert extractor.image_keys == ["desired_goal", "observation"] and extractor.other_keys == ["state"]
    model.learn(120)
    model.save(tmp_path / "model")
    loaded = GCSL.load(tmp_path / "model")
    assert loaded.policy.features_extractor.image_keys == ["desired_goal", "observation"]
    # Asked for explicitly, the achieved goal image is encoded as well
    both = GCSL(
        "MultiInputPolicy",
        "GoalLunarLanderImage-v0",
        buffer_size=500,
        policy_kwargs=dict(features_extractor_kwargs=dict(skip_keys=())),
    )
    assert both.policy.features_extractor.image_keys == ["achieved_goal", "desired_goal", "observation"]


KEEP_FREED_MEMORY = """
import resource
import sys
import torch as th
from torch import nn
from sb3_gcsl.common.memory import keep_freed_memory

th.set_num_threads(1)
if sys.argv[1] == "keep":
    assert keep_freed_memory()
th.manual_seed(0)
# Gradient steps of a conv encoder whose first feature map (512 x 16 x 40 x 40 floats, 52 MB) exceeds glibc's largest
# mmap threshold (32 MiB), as at batch 256 with an observation and a goal image
net = nn.Sequential(
    nn.Conv2d(3, 16, 5, stride=2), nn.ReLU(), nn.Conv2d(16, 32, 3, stride=2), nn.ReLU(), nn.Flatten(),
    nn.Linear(32 * 19 * 19, 8),
)
images = th.rand(512, 3, 84, 84)

def step():
    net.zero_grad()
    net(images).square().mean().backward()

for _ in range(3):  # warm-up
    step()
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(5):
    step()
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.slow
@pytest.mark.skipif(sys.platform != "linux" or platform.libc_ver()[0] != "glibc", reason="a glibc malloc setting")
def test_keep_freed_memory_reuses_large_blocks():
    # In fresh interpreters: the setting is the whole process's. Without it, each step faults its large tensors' pages
    # in again (about 570,000 page faults in 5 steps here); with it, the steps reuse memory already faulted in
    # (0 to 20,000 here)
    def page_faults(setting: str) -> int:
        command = [sys.executable, "-c", KEEP_FREED_MEMORY, setting]
        return int(subprocess.run(command, capture_output=True, text=True, check=True).stdout)

    assert 10 * page_faults("keep") < page_faults("default")
