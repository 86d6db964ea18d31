"""
Named configurations of ``GCSL``: keyword arguments that reproduce a published method, in one place.

``GCSL("MultiInputPolicy", env, **get_preset("ogbench-gcbc"))`` builds OGBench's GCBC (Park et al., ICLR 2025,
``impls/agents/gcbc.py``); ``get_preset("gaussian-512")`` is the Gaussian configuration that ``from_demonstrations``
points to where the data's episodes are far from the env's time limit (docs/recipe.md). Each call returns a fresh
dict, so a model never shares (or changes) a preset's ``policy_kwargs``; override an entry by updating the dict (for
example a smaller ``batch_size``).
"""

from typing import Any

from sb3_gcsl.common.torch_layers import KeysExtractor, TanhGELU


def _ogbench_gcbc() -> dict[str, Any]:
    """
    OGBench's GCBC: a Gaussian actor with a constant standard deviation of 1 (``const_std=True``, no tanh), a
    [512, 512, 512] MLP with tanh-approximated GELU and OGBench's init over ``concat(observation, goal)``,
    time-invariant (no horizon input), Adam 3e-4, batch 1,024, and goals drawn as OGBench's ``GCDataset`` draws
    them for its actor (``actor_p_trajgoal=1``, ``actor_geom_sample=False``: a state, then a goal from its future).
    OGBench trains it for 1M gradient steps; the number of steps is the caller's (``train_offline``). No value function
    weighs its samples (``advantage_weights=False``, whatever the time limit).
    """
    return dict(
        learning_rate=3e-4,
        advantage_weights=False,
        batch_size=1024,
        policy_kwargs=dict(
            action_head="gaussian",
            learn_std=False,
            horizon_conditioned=False,
            net_arch=[512, 512, 512],
            activation_fn=TanhGELU,
            weight_init="xavier",
            features_extractor_class=KeysExtractor,
            features_extractor_kwargs=dict(keys=("observation", "desired_goal")),
        ),
        replay_buffer_kwargs=dict(goal_sampling="future"),
    )


def _gaussian_512() -> dict[str, Any]:
    """
    A Gaussian over continuous actions, time-invariant, a [512, 512, 512] MLP and Adam 3e-4 (OGBench's GCBC's sizes),
    with GCSL's ReLU, learned std, PyTorch's init, uniform (t, t + h) pairs and no WGCSL weights: the benchmark's
    ``gaussian-512`` variant.
    """
    return dict(
        learning_rate=3e-4,
        advantage_weights=False,
        policy_kwargs=dict(action_head="gaussian", horizon_conditioned=False, net_arch=[512, 512, 512]),
    )


_PRESETS = {"ogbench-gcbc": _ogbench_gcbc, "gaussian-512": _gaussian_512}
PRESETS = tuple(_PRESETS)


def get_preset(name: str) -> dict[str, Any]:
    """
    :param name: one of ``PRESETS``: ``"ogbench-gcbc"``, ``"gaussian-512"``
    :return: ``GCSL`` keyword arguments (a fresh dict)
    """
    if name not in _PRESETS:
        raise ValueError(f"Unknown preset {name!r}; the presets are {PRESETS}.")
    return _PRESETS[name]()
