"""RL Baselines3 Zoo (``rl_zoo3``) integration: ``--algo gcsl`` and its Optuna sampler.

Nothing to import: installing sb3-gcsl puts ``sb3_gcsl_zoo.pth`` into site-packages, whose import hook
(:mod:`sb3_gcsl.zoo._hook`) registers GCSL in ``rl_zoo3`` when, and only when, ``rl_zoo3`` is imported.
See ``docs/zoo.md``.
"""
