"""An interrupted save (the process killed while writing) leaves the previously saved model and buffer loadable."""

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from sb3_gcsl import GCSL

ROOT = Path(__file__).parent.parent

# Saves a model and its buffer with the logits of one observation, trains on, then saves again with the writing stalled
# after its first bytes, so that the test can kill the process mid-save
WORKER = textwrap.dedent(
    """
    import pickle, sys, time
    from pathlib import Path
    import numpy as np
    import tests.conftest  # noqa: F401  (registers PointGoal-v0)
    from stable_baselines3.common import save_util
    from sb3_gcsl import GCSL

    folder, target = Path(sys.argv[1]), sys.argv[2]
    model = GCSL("MultiInputPolicy", "PointGoal-v0", policy_kwargs=dict(net_arch=[16], horizon_conditioned=False),
                 learning_starts=50, random_exploration_steps=50, buffer_size=1000, seed=0)
    model.learn(200)
    model.save(folder / "model")
    model.save_replay_buffer(folder / "buffer")
    obs = {key: np.zeros((1, 2), dtype=np.float32) for key in model.observation_space.spaces}
    np.save(folder / "logits.npy", model.policy(model.policy.obs_to_tensor(obs)[0]).detach().numpy())
    np.save(folder / "size.npy", model.replay_buffer.size())
    model.learn(200, reset_num_timesteps=False)

    def stalled_write(obj, file, *args, **kwargs):
        file.write(b"partial")
        file.flush()
        (folder / "stalled").touch()
        time.sleep(120)

    if target == "model":
        save_util.th.save = stalled_write
        model.save(folder / "model")
    else:
        save_util.pickle.dump = stalled_write
        model.save_replay_buffer(folder / "buffer")
    """
)


@pytest.mark.parametrize("target", ["model", "buffer"])
def test_killed_save_leaves_the_previous_file(target, tmp_path):
    process = subprocess.Popen([sys.executable, "-c", WORKER, str(tmp_path), target], cwd=ROOT)
    try:
        deadline = time.monotonic() + 180
        while not (tmp_path / "stalled").exists():
            assert process.poll() is None, "the worker ended before its stalled save"
            assert time.monotonic() < deadline, "the worker never reached its stalled save"
            time.sleep(0.1)
        process.kill()
        process.wait(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    model = GCSL.load(tmp_path / "model")
    obs = {key: np.zeros((1, 2), dtype=np.float32) for key in model.observation_space.spaces}
    logits = model.policy(model.policy.obs_to_tensor(obs)[0]).detach().numpy()
    np.testing.assert_array_equal(logits, np.load(tmp_path / "logits.npy"))  # the first model, whole
    model.load_replay_buffer(tmp_path / "buffer")
    assert model.replay_buffer.size() == int(np.load(tmp_path / "size.npy"))
