# TRPO (sb3-contrib), the paper's on-policy baseline (Appendix A.2): python -m rl_zoo3.train --algo trpo --env ENV_ID -conf zoo_hyperparams/trpo.yml
# No relabeling: TRPO learns from the paper's epsilon-ball indicator reward r = 1[d(s, g) < eps], 1 within the
# success radius and 0 elsewhere: sb3_gcsl.envs.wrappers.IndicatorReward reads it from info["is_success"] (the envs'
# own step reward is 0/-1; see docs/RESULTS.md, "TRPO's reward"). rl_zoo3's Monitor sits inside env_wrapper, so
# monitor.csv and the zoo's evaluations keep the env's 0/-1 rewards; success is read from info, whichever reward.
# Policy and value function use GCSL's [400, 300] MLP; same budgets as gcsl.yml. The batch size n_steps is the one
# docs/zoo.md's TRPO batch size sweep chose.

GoalFourRooms-v0: &trpo-eps-ball
  n_timesteps: !!float 2e5
  policy: MultiInputPolicy
  n_steps: 1024
  policy_kwargs: "dict(net_arch=dict(pi=[400, 300], vf=[400, 300]))"
  env_wrapper: sb3_gcsl.envs.wrappers.IndicatorReward
  monitor_kwargs: "dict(info_keywords=('is_success',))"

GoalPusher-v0:
  <<: *trpo-eps-ball
  n_timesteps: !!float 1e6

GoalLunarLanderContinuous-v0:
  <<: *trpo-eps-ball

FetchReach-v4:
  <<: *trpo-eps-ball
  n_timesteps: !!float 5e4

FetchPush-v4:
  <<: *trpo-eps-ball
  n_timesteps: !!float 1e6

PointMaze_UMaze-v3:
  <<: *trpo-eps-ball
  n_timesteps: !!float 3e5
  env_wrapper: [sb3_gcsl.envs.wrappers.IsSuccessWrapper, sb3_gcsl.envs.wrappers.IndicatorReward]
  monitor_kwargs: "dict(info_keywords=('success',))"  # the Monitor sits inside env_wrapper
