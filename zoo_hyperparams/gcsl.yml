# GCSL (sb3_gcsl.GCSL) for the RL Baselines3 Zoo: python -m rl_zoo3.train --algo gcsl --env ENV_ID -conf zoo_hyperparams/gcsl.yml
# (add --gym-packages sb3_gcsl.envs for the Goal* envs, --gym-packages gymnasium_robotics for Fetch / PointMaze).
#
# The paper's tasks use the paper's method as the authors' code runs it (Appendix A.1 and github dibyaghosh/gcsl):
# a time-invariant policy (horizon_conditioned=False), a [400, 300] ReLU MLP over 3 bins per action dimension,
# Adam 5e-4, batch 256, one gradient step per env step done after each episode (the defaults train_freq=None,
# gradient_steps=-1), a buffer of 20,000 trajectories x 50 steps, training from step 1,000, uniformly random
# actions for the first 10,000 steps, then actions sampled from the policy, as the paper's text says (the authors'
# code collects with the most likely action instead: exploration_alpha: .inf; compared in docs/RESULTS.md); budgets
# 2e5 steps for navigation and Lunar Lander, 1e6 for pushing.
# The gymnasium-robotics entries use the library's defaults, which condition the policy on the remaining horizon
# (the paper's time-varying policy) and sample actions from it (docs/robotics.md).
# monitor_kwargs: rl_zoo3 logs is_success in monitor.csv only for gym.envs.robotics / panda_gym entry points.

GoalFourRooms-v0: &gcsl-paper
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

GoalPusher-v0:
  <<: *gcsl-paper
  n_timesteps: !!float 1e6

GoalLunarLander-v0:
  <<: *gcsl-paper

GoalLunarLanderContinuous-v0:
  <<: *gcsl-paper

# Not in the paper: the library's defaults (time-varying policy, actions sampled from it), as a user gets them.
# FetchReach: the library's defaults at the budget of HER agents' entries (docs/robotics.md#fetchreach-v4).
FetchReach-v4: &gcsl-defaults
  n_timesteps: !!float 2e4
  policy: MultiInputPolicy
  learning_starts: 1000
  monitor_kwargs: "dict(info_keywords=('is_success',))"

# rl-zoo3's budget for its FetchPush entries (docs/robotics.md).
FetchPush-v4:
  <<: *gcsl-defaults
  n_timesteps: !!float 1e6

# The point mazes: 300-step episodes in the small maze, 600-step ones in the medium maze (docs/robotics.md), over
# 100 steps: the defaults weigh samples by WGCSL's weights there, one gradient step per 2 env steps (docs/recipe.md).
# PointMaze reports info["success"]; the wrapper copies it to info["is_success"] for SB3's success rates, but
# rl_zoo3 puts the Monitor under env_wrapper, so monitor.csv logs the env's own "success".
PointMaze_UMaze-v3: &gcsl-point-maze
  <<: *gcsl-defaults
  n_timesteps: !!float 1e5
  env_wrapper: sb3_gcsl.envs.wrappers.IsSuccessWrapper
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper

PointMaze_Medium-v3:
  <<: *gcsl-point-maze
  n_timesteps: !!float 2e5
