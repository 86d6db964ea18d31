# TD3-HER as the paper describes it (Appendix A.2; Figure 3's "TD3-HER (paper)"):
#   python -m rl_zoo3.train --algo td3 --env ENV_ID --gym-packages sb3_gcsl.envs -conf zoo_hyperparams/td3.yml
# sb3_gcsl.baselines.PaperHerReplayBuffer relabels every sampled transition with the commanded goal, its own next
# achieved goal s' (reward 1 and terminal) or a later achieved goal of the episode, reward 0 otherwise, with the
# paper's probabilities (the buffer's defaults, docs/zoo.md). rl_zoo3 evals replay_buffer_class in rl_zoo3.exp_manager, where a dotted name is undefined but
# get_class_by_name (rl_zoo3.utils) is imported: hence the call. SB3's own HER (future goals, the env's 0/-1 reward)
# is zoo_hyperparams/td3_sb3her.yml, the same hyperparameters otherwise (tests/test_baselines.py checks that).
# Actor and critics use GCSL's [400, 300] MLP; same budgets as gcsl.yml. gamma and the normal action noise
# below are the HER paper's. Not for GoalLunarLander-v0 (discrete actions).

GoalFourRooms-v0: &td3-paper-her
  n_timesteps: !!float 2e5
  policy: MultiInputPolicy
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  gamma: 0.98
  learning_starts: 1000
  noise_type: normal
  noise_std: 0.2
  replay_buffer_class: "get_class_by_name('sb3_gcsl.baselines.PaperHerReplayBuffer')"
  replay_buffer_kwargs: "dict(original_goal_prob=0.1, next_goal_prob=0.5, future_goal_prob=0.4)"
  policy_kwargs: "dict(net_arch=[400, 300])"
  monitor_kwargs: "dict(info_keywords=('is_success',))"

GoalPusher-v0:
  <<: *td3-paper-her
  n_timesteps: !!float 1e6

GoalLunarLanderContinuous-v0:
  <<: *td3-paper-her

# Fetch observations (positions and velocities in different units) are normalized for TD3, as in rl-zoo3's own
# Fetch entries (hyperparams/her.yml, sac.yml); docs/RESULTS.md says why.
FetchReach-v4: &td3-paper-her-fetch
  <<: *td3-paper-her
  n_timesteps: !!float 2e4
  gamma: 0.95
  normalize: "dict(norm_obs=True, norm_reward=False)"

FetchPush-v4:
  <<: *td3-paper-her-fetch
  n_timesteps: !!float 1e6

PointMaze_UMaze-v3: &point-maze
  <<: *td3-paper-her
  n_timesteps: !!float 1e5
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper

PointMaze_Medium-v3:
  <<: *point-maze
  n_timesteps: !!float 2e5
