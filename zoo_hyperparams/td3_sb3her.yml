# TD3 + SB3's standard HER (Figure 3's "TD3 + SB3 HER", what SB3 users run):
#   python -m rl_zoo3.train --algo td3 --env ENV_ID --gym-packages sb3_gcsl.envs -conf zoo_hyperparams/td3_sb3her.yml
# HerReplayBuffer relabels with 'future' goals (4 per transition, the current one included) and recomputes the env's
# sparse 0/-1 reward with its vectorised compute_reward; no relabel is terminal. The paper's relabeling and reward
# (Appendix A.2) are zoo_hyperparams/td3.yml, the same hyperparameters otherwise (tests/test_baselines.py checks that).
# Actor and critics use GCSL's [400, 300] MLP; same budgets as gcsl.yml. gamma and the normal action noise
# below are the HER paper's. Not for GoalLunarLander-v0 (discrete actions).

GoalFourRooms-v0: &td3-sb3-her
  n_timesteps: !!float 2e5
  policy: MultiInputPolicy
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.98
  learning_starts: 1000
  noise_type: normal
  noise_std: 0.2
  replay_buffer_class: HerReplayBuffer
  replay_buffer_kwargs: "dict(goal_selection_strategy='future', n_sampled_goal=4)"
  policy_kwargs: "dict(net_arch=[400, 300])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

GoalPusher-v0:
  <<: *td3-sb3-her
  n_timesteps: !!float 1e6

GoalLunarLanderContinuous-v0:
  <<: *td3-sb3-her

# Fetch observations (positions and velocities in different units) are normalized for TD3, as in rl-zoo3's own
# Fetch entries (hyperparams/her.yml, sac.yml); docs/RESULTS.md says why.
FetchReach-v4: &td3-sb3-her-fetch
  <<: *td3-sb3-her
  n_timesteps: !!float 2e4
  gamma: 0.95
  normalize: "dict(norm_obs=True, norm_reward=False)"

# rl-zoo3's budget for its FetchPush entries (docs/robotics.md).
FetchPush-v4:
  <<: *td3-sb3-her-fetch
  n_timesteps: !!float 1e6

# The anchor of docs/robotics.md's maze comparisons, at this budget.
PointMaze_UMaze-v3: &point-maze
  <<: *td3-sb3-her
  n_timesteps: !!float 1e5
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper

PointMaze_Medium-v3:
  <<: *point-maze
  n_timesteps: !!float 2e5
