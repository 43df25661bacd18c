# SAC hyperparameters keyed by env id (rl-baselines3-zoo layout). Start: zoo's SAC settings for
# continuous control (hyperparams/sac.yml, e.g. Pendulum-v1, Hopper-v3); changes commented.
RodJump-v0:
  n_timesteps: 30000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3   # zoo Pendulum-v1
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99            # (0.999 with reward normalisation: 25 % of optimum at 30k steps)
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  # Observations only: normalising rewards that sit in the replay buffer with a running
  # scale that keeps changing made the targets drift (zoo does the same for SAC).
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {}

RodJump-v0-random-start:
  base_env: RodJump-v0
  n_timesteps: 150000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 100000
  batch_size: 256
  # Undiscounted, with the remaining time in the observation (agents.scoring.time_feature) and
  # time-limit truncations as terminals.  Tried (seed 0): gamma 0.995 (65.5 % at 150k; with
  # it pushing at once beats the optimum's discounted return from every start up to 0.5 rad,
  # scripts/discount_bias.py); gamma 1 or 0.999 without the time feature: the rod lay still
  # until the time limit in every training episode from ~35k steps on (-78 % of the optimum
  # at 10k-50k), also with truncations as terminals: lying still loops onto itself, so its
  # value is a fixed point of the backup that nothing pins down.  This config: 99.3 / 99.3 /
  # 99.4 % from 32 start angles (seeds 0 / 1 / 2), worst starts 98.5 / 99.0 / 98.2 % (all at
  # 1.55 rad; best models at 130k / 150k / 150k).  With the best model picked on the mean
  # return over 5 random starts instead (the same training runs): 99.3 / 96.3 / 96.3 %, from
  # 1.55 rad 96.5 / -2.7 / -2.8 % (pushing at once).  A final-model rule is not safe: PPO's
  # seed 1 ends lying on the horizontal to the time limit (<= 0 % from every start, ppo.yml).
  gamma: 1.0
  time_feature: true
  replay_buffer_kwargs: {handle_timeout_termination: false}
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [64, 64]
  # Training only: half the episodes start as if lowering from rest (agents.wrappers).
  # (Without: 58.5 % of the optimum at 60k steps, seed 0: the policy pushed at once.)
  # Lowering from the top of the range is learned last: the checkpoints of all 3 seeds push at
  # once from 1.55 rad up to 120k-130k steps.  release_angle_max 1.55 (seed 1) did not change
  # that: its checkpoints up to 130k push at once from 1.55 rad, its final model gets 92.8 %.
  exploring_starts: {fraction: 0.5, release_angle_max: 1.4, draw: release_angle}
  # The best model is the one whose worst of 20 validation starts, evenly spaced from 0 to
  # 1.55 rad with both ends, is highest (agents.callbacks.JumpEvalCallback): the target is
  # "from each start", and 1.55 rad is the start learned last.  The validation angles share
  # only the two ends with the 32-angle scoring grid of agents.evaluate --start-angles.
  eval_start_angles: {n: 20, include_ends: true}
  best_model_metric: worst_fraction
  env_kwargs:
    start_angle_range: [0.0, 1.55]   # see ppo.yml

Jump-v0:
  n_timesteps: 300000
  n_envs: 1
  policy: MlpPolicy
  # Tried first (60k steps, stopped): lr 1e-3, tau 0.01, 1-step returns; evaluation returns
  # (rise of H, m) 0.28, -0.25, -0.14, -0.12, 0.38, -0.14 at 10k-60k (optimum ~0.54).
  learning_rate: 3.0e-4   # zoo Hopper-v3
  buffer_size: 300000
  batch_size: 256
  # Tried (seed 0, stopped at 120k steps, eval % of optimum at 120k): gamma 0.999, 77.2 %;
  # gamma 0.999 with target_entropy -24 (saturated, bang-bang-like excitations), 75.9 %;
  # this config had 78.6 % at 120k and 81.2 % at 300k.  All three lift off early (0.35-0.39 s).
  # gamma 0.99 is biased: with it the discounted return of this SAC policy (0.389) beats
  # PPO's (0.380) and the optimum's (0.249) (scripts/discount_bias.py).  Undiscounted runs
  # (seed 0, stopped; this config: 78.1 % at 100k, 78.7 % at 130k) learned more slowly:
  # gamma 1, 70.2 % / 71.2 %; gamma 1, target_entropy -4, 70.7 % / 75.4 %; the same with
  # passive starts (agents.wrappers.PassiveStarts, fraction 0.5, up to 0.25 s), 67.0 % at 100k.
  # gamma 1 with the time feature and truncations as terminals: 72.1 % at 100k, 81.4 % at 300k
  # (resumed; lift-off 0.38 s, countermovement 0.7 cm).
  # More (seed 0, stopped; this config 77.5 % at 90k, 78.1 % at 100k): gamma 0.995, 72.4 % at
  # 90k; the same with env_kwargs control_dt 0.02 (20 ms control steps), 71.5 % at 90k; gamma
  # 0.999 continued to 170k, 77.8 %; gSDE (use_sde, train_freq 8, gradient_steps 4,
  # log_std_init -2: noise held for 8 steps), 75.2 % at 100k, 74.5 % at 130k; target_entropy
  # 0, 73.9 % at 100k, and with gamma 0.999, 70.2 %; n_steps 20 with gamma 0.999, 73.7 % at
  # 100k, and with gamma 1, 70.1 %; action_map rectified (agents.scoring.RectifiedAction),
  # 73.8 % at 100k; gamma 1, time feature, truncations as terminals and ent_coef auto_0.01
  # (the coefficient starts at 0.01, not 1; it settles near 1e-4), 74.2 % at 50k, 78.1 % at
  # 100k; train_freq 1 (one gradient step per env step; 75-80 min for 300k steps), 79.5 % at
  # 100k, and with the undiscounted settings just before, 79.2 %.  Every run converged to the
  # same early lift-off (0.34-0.42 s; the optimum: 0.79 s, PPO: 0.49-0.86 s).
  gamma: 0.99
  tau: 0.005
  train_freq: 2           # one gradient step per two env steps: 300k steps fit in a session
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  # 5-step returns (SB3's NStepReplayBuffer, discounted with gamma).  Seed 0 was run with
  # replay_buffer_class NStepReplayBuffer and {n_steps: 5}: the same, as that buffer's own
  # gamma defaults to 0.99 (agents.train now hands it the configured gamma).
  n_steps: 5
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [128, 128]
  env_kwargs: {}

