# SAC + SB3's standard HER on the gymnasium-robotics goal envs (what rl-zoo3 users run on them):
#   python -m rl_zoo3.train --algo sac --env ENV_ID --gym-packages gymnasium_robotics sb3_gcsl.envs -conf zoo_hyperparams/sac_sb3her.yml
# The settings of zoo_hyperparams/td3_sb3her.yml (HerReplayBuffer with 'future' goals, the networks, optimizer,
# batch, gamma and budgets below), SAC's own defaults otherwise (a learned entropy coefficient and SAC's target
# entropy, tau and training frequency), so that the two
# off-policy baselines differ only in the algorithm.

# rl-zoo3's budget for its FetchPush entries (docs/robotics.md).
FetchPush-v4:
  n_timesteps: !!float 1e6
  policy: MultiInputPolicy
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.95
  learning_starts: 1000
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[400, 300])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"
  normalize: "dict(norm_obs=True, norm_reward=False)"

PointMaze_UMaze-v3: &sac-sb3-her-point-maze
  n_timesteps: !!float 1e5
  policy: MultiInputPolicy
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.98
  learning_starts: 1000
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[400, 300])"
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper

PointMaze_Medium-v3:
  <<: *sac-sb3-her-point-maze
  n_timesteps: !!float 2e5
