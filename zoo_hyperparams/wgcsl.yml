# WGCSL (sb3_gcsl.WGCSL, docs/wgcsl.md) for the RL Baselines3 Zoo:
# python -m rl_zoo3.train --algo wgcsl --env ENV_ID -conf zoo_hyperparams/wgcsl.yml
# (add --gym-packages sb3_gcsl.envs for the Goal* envs, --gym-packages gymnasium_robotics for Fetch and PointMaze).
#
# Every entry has WGCSL's weights with the defaults of the WGCSL authors' code: gamma = 1 - 1/T, the discounted
# relabeling weight gamma^h, clipped exponentiated advantages and the best-advantage filter (WGCSL's defaults,
# docs/wgcsl.md). The policy differs by entry: GoalFourRooms-v0 and FetchReach-v4 use GCSL's paper settings (gcsl.yml's
# paper entries: the time-invariant policy); PointMaze and FetchPush use the library's defaults (the time-varying
# policy) with one gradient step per 2 env steps. Results: docs/wgcsl.md and docs/robotics.md.

GoalFourRooms-v0: &wgcsl-paper
  n_timesteps: !!float 2e5
  policy: MultiInputPolicy
  learning_rate: !!float 5e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 1000
  random_exploration_steps: 10000
  gradient_steps: -1
  policy_kwargs: "dict(net_arch=[400, 300], n_bins=3, horizon_conditioned=False)"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

FetchReach-v4:
  <<: *wgcsl-paper
  n_timesteps: !!float 5e4

# gcsl.yml's PointMaze entry (the library's defaults, the time-varying policy) with WGCSL's weights and defaults
# (gamma = 1 - 1/300 for the 300-step episodes), and one gradient step per 2 env steps (train_freq 2, gradient_steps 1:
# WGCSL's value network trains beside the policy): the wgcsl_half row of docs/robotics.md.
PointMaze_UMaze-v3: &wgcsl-point-maze
  n_timesteps: !!float 1e5
  policy: MultiInputPolicy
  learning_starts: 1000
  train_freq: 2
  gradient_steps: 1
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper

# The same in the medium maze (600-step episodes: gamma = 1 - 1/600), at the budget of docs/robotics.md's runs.
PointMaze_Medium-v3:
  <<: *wgcsl-point-maze
  n_timesteps: !!float 2e5

# gcsl.yml's FetchPush entry (the library's defaults) with WGCSL's weights (gamma = 1 - 1/50) and half the gradient
# steps, as in the mazes, at gcsl.yml's budget (docs/robotics.md).
FetchPush-v4:
  n_timesteps: !!float 1e6
  policy: MultiInputPolicy
  learning_starts: 1000
  train_freq: 2
  gradient_steps: 1
  monitor_kwargs: "dict(info_keywords=('is_success',))"
