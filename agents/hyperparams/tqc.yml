# TQC hyperparameters keyed by env id (rl-baselines3-zoo layout; sb3-contrib's TQC). Start:
# this project's SAC settings (sac.yml) with zoo's TQC additions (hyperparams/tqc.yml:
# top_quantiles_to_drop_per_net 2, 25 quantiles, 2 critics, the defaults); changes commented.
RodJump-v0:
  n_timesteps: 30000      # as SAC's
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3   # as SAC's (zoo Pendulum-v1)
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2  # zoo's default: drop 2 of 25 quantiles a critic
  normalize: {norm_obs: true, norm_reward: false}  # as SAC's: replayed rewards must not drift
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {}

Jump-v0: &jump_tqc
  n_timesteps: 150000     # as SAC's: its seeds were within 2.1 points of 300k at 150k
  n_envs: 1
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  learning_rate: 3.0e-4   # zoo Hopper-v3
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99             # as SAC's, whose 0.995-1 tries all gave the same quick push
  tau: 0.005
  train_freq: 2           # one gradient step per two env steps, as SAC's: fits a session
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
  n_steps: 5              # 5-step returns, as SAC's
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [128, 128]
    optimizer_kwargs: {foreach: true}  # torch's multi-tensor Adam, as SAC's
  env_kwargs: {}

# Exploration remedy, no reference used: SAC's best Jump-v0 config (sac.yml Jump-v0-pink) on
# TQC: undiscounted, the remaining time observed, pink rollout noise (agents.pink_noise).
Jump-v0-pink: &jump_tqc_pink
  <<: *jump_tqc
  base_env: Jump-v0
  gamma: 1.0              # under 0.99 the quick push is worth more than the optimum
  time_feature: true      # with gamma 1 the time limit is part of the state
  replay_buffer_kwargs: {handle_timeout_termination: false}  # truncations are terminals
  ent_coef: auto_0.01     # as SAC's: from 1 it took ~70k steps to fall to its working ~1e-4
  pink_noise: true

# SAC's best Jump-v0 config (sac.yml Jump-v0-pink-rest-bootstrap-1step) on TQC, whose dropped
# top quantiles curb the critic's overestimation: relaxed lead-ins under the saturating map,
# 30 ms control steps, the rest option in the rollouts and the one-step targets.
Jump-v0-pink-rest-bootstrap-1step:
  <<: *jump_tqc_pink
  n_timesteps: 300000     # the issue's off-policy budget: its seeds gained 4 points from 150k
  passive_lead_in: {fraction: 0.5, max_time: 0.5}  # as SAC's: half the rollouts begin relaxed
  action_map: saturating  # rest at a <= -0.9, a finite mean for the squashed Gaussian
  env_kwargs: {control_dt: 0.03}  # the optimum held per 30 ms step keeps 99.3 %
  rest_option: bootstrap
  n_steps: 1              # SAC's 5-step critic stayed 0.04 below its backup of resting
