# HGCSL (sb3_gcsl.HGCSL: a high level that proposes subgoals, GCSL's policy to reach them) for the RL Baselines3 Zoo:
# python -m rl_zoo3.train --algo hgcsl --env ENV_ID -conf zoo_hyperparams/hgcsl.yml
# (add --gym-packages sb3_gcsl.envs for the Goal* envs, --gym-packages gymnasium_robotics for PointMaze).
#
# Every entry has the library's defaults (gcsl.yml's gymnasium-robotics entries) with subgoals a fifth of the
# episode ahead: 10 of GoalFourRooms-v0's 50 steps, 60 of PointMaze_UMaze-v3's 300. HGCSL is built for long horizons
# offline (docs/hierarchical.md); these entries make it run online through the zoo.

GoalFourRooms-v0:
  n_timesteps: !!float 2e5
  policy: MultiInputPolicy
  learning_starts: 1000
  subgoal_steps: 10
  monitor_kwargs: "dict(info_keywords=('is_success',))"

# PointMaze reports info["success"]: the wrapper copies it to info["is_success"], as in gcsl.yml
PointMaze_UMaze-v3:
  n_timesteps: !!float 1e5
  policy: MultiInputPolicy
  learning_starts: 1000
  subgoal_steps: 60
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"
