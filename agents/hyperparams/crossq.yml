# CrossQ hyperparameters keyed by env id (rl-baselines3-zoo layout; sb3-contrib's CrossQ:
# batch-renormalised critics, no target network). Start: zoo's CrossQ settings (learning rate
# 1e-3, policy_delay 3, the defaults) on this project's SAC budgets; changes commented.
RodJump-v0: &rod_crossq
  n_timesteps: 30000      # as SAC's
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3   # zoo's CrossQ default
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  policy_delay: 3         # zoo's: one actor update per three critic updates
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    # sb3-contrib's default critic is 2 x 2048 units; 256 keeps a CPU step near SAC's cost.
    net_arch: {pi: [64, 64], qf: [256, 256]}
  env_kwargs: {}

# RodJump-v0's settings with a 5k-pass batch-renorm warm-up: sb3-contrib's 100k (plain batch
# normalisation until then) outlasts the whole 30k-step run (docs/rl-rod.md).
RodJump-v0-short-warmup:
  <<: *rod_crossq
  base_env: RodJump-v0
  policy_kwargs:
    net_arch: {pi: [64, 64], qf: [256, 256]}
    renorm_warmup_steps: 5000  # the 5k-step batch-norm phase of the BatchRenorm paper

Jump-v0: &jump_crossq
  n_timesteps: 150000     # as SAC's: its seeds were within 2.1 points of 300k at 150k
  n_envs: 1
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  train_freq: 2           # one gradient step per two env steps, as SAC's: fits a session
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  policy_delay: 3
  n_steps: 5              # 5-step returns, as SAC's
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    # Wider critics than the actor, as CrossQ's; 256 not 512: 34 against 76 ms a step here.
    net_arch: {pi: [128, 128], qf: [256, 256]}
    renorm_warmup_steps: 5000  # as RodJump-v0-short-warmup: 97 % on the rod where 100k gave 75 %
  env_kwargs: {}

# Exploration remedy, no reference used: SAC's best Jump-v0 config (sac.yml Jump-v0-pink) on
# CrossQ: undiscounted, the remaining time observed, pink rollout noise (agents.pink_noise).
Jump-v0-pink:
  <<: *jump_crossq
  base_env: Jump-v0
  gamma: 1.0              # under 0.99 the quick push is worth more than the optimum
  time_feature: true      # with gamma 1 the time limit is part of the state
  replay_buffer_kwargs: {handle_timeout_termination: false}  # truncations are terminals
  ent_coef: auto_0.01     # as SAC's: from 1 it took ~70k steps to fall to its working ~1e-4
  pink_noise: true
