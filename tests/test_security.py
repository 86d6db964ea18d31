"""What GCSL adds to SB3's saved state is plain JSON data: loading it unpickles nothing beyond what SB3 itself does."""

import json
import zipfile
from pathlib import Path
from typing import Any

from stable_baselines3 import TD3

from sb3_gcsl import GCSL
from tests.goal_envs import small_gcsl_kwargs

GCSL_ENTRIES = (
    "random_exploration_steps",
    "exploration_alpha",
    "exploration_epsilon",
    "ema_decay",
    "_default_train_freq",
    "_default_gradient_steps",
)


def saved_data(path: Path) -> dict[str, Any]:
    """The ``data`` entry of a saved model, parsed as JSON (nothing unpickled)."""
    with zipfile.ZipFile(path) as archive:
        return json.loads(archive.read("data"))


def is_plain(value: Any) -> bool:
    """Whether ``value`` is made of JSON numbers, strings, booleans, null, lists and dicts, with no pickled object."""
    if isinstance(value, dict):
        return ":serialized:" not in value and all(is_plain(item) for item in value.values())
    if isinstance(value, list):
        return all(is_plain(item) for item in value)
    return value is None or isinstance(value, (bool, int, float, str))


def pickled_entries(data: dict[str, Any]) -> set[str]:
    return {key for key, value in data.items() if isinstance(value, dict) and ":serialized:" in value}


def test_gcsl_entries_are_plain_data(tmp_path):
    policy_kwargs = dict(
        net_arch=[16], n_bins=[3, 5], discretization="factorized", max_joint_actions=50, horizon_conditioned=True
    )
    GCSL(
        "MultiInputPolicy",
        "PointGoal-v0",
        **small_gcsl_kwargs(
            learning_starts=20,
            random_exploration_steps=30,
            exploration_alpha=0.5,
            exploration_epsilon=0.1,
            replay_buffer_kwargs=dict(max_relabel_horizon=7),
            policy_kwargs=policy_kwargs,
        ),
    ).learn(40).save(tmp_path / "gcsl.zip")
    TD3("MultiInputPolicy", "PointGoal-v0", buffer_size=100, learning_starts=100).learn(40).save(tmp_path / "td3.zip")
    gcsl, td3 = saved_data(tmp_path / "gcsl.zip"), saved_data(tmp_path / "td3.zip")

    assert set(gcsl) - set(td3) == set(GCSL_ENTRIES)
    assert all(is_plain(gcsl[key]) for key in GCSL_ENTRIES)
    assert gcsl["policy_kwargs"] == {**policy_kwargs, "max_horizon": 20}  # filled from the env's time limit
    assert gcsl["replay_buffer_kwargs"] == {"max_relabel_horizon": 7}
    assert is_plain(gcsl["policy_kwargs"]) and is_plain(gcsl["replay_buffer_kwargs"])
    # The pickled entries are the ones SB3 saves for every off-policy algorithm (classes, spaces, schedules, ...)
    assert pickled_entries(gcsl) <= pickled_entries(td3)
