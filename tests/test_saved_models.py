"""Models saved by earlier versions (``tests/fixtures``, written before the package's modules moved) load and act alike."""

from pathlib import Path

import numpy as np
import pytest

from sb3_gcsl import GCSL, WGCSL

FIXTURES = Path(__file__).parent / "fixtures"


@pytest.mark.parametrize("algo", [GCSL, WGCSL])
def test_saved_model_predicts_the_saved_actions(algo):
    inputs = dict(np.load(FIXTURES / "saved_model_inputs.npz"))
    name = f"{algo.__name__.lower()}_fourrooms"
    saved = np.load(FIXTURES / "saved_model_actions.npz")
    model = algo.load(FIXTURES / name)
    steps = np.arange(len(saved[name]))
    actions, _ = model.predict(inputs, state=steps, deterministic=True)
    np.testing.assert_array_equal(actions, saved[name])
    obs_tensor, _ = model.policy.obs_to_tensor(inputs)
    logits = model.policy(obs_tensor, model.policy.remaining_horizons(steps)).detach().numpy()
    np.testing.assert_allclose(logits, saved[f"{name}_logits"], rtol=1e-6, atol=1e-6)
