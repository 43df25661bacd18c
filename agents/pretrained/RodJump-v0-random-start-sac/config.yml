config_name: RodJump-v0-random-start
env_id: RodJump-v0
algo: sac
seed: 2
timesteps: 150000
hyperparams:
  base_env: RodJump-v0
  n_timesteps: 150000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  gamma: 1.0
  time_feature: true
  replay_buffer_kwargs:
    handle_timeout_termination: false
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
    - 64
    - 64
  exploring_starts:
    fraction: 0.5
    release_angle_max: 1.4
    draw: release_angle
  eval_start_angles:
    n: 20
    include_ends: true
  best_model_metric: worst_fraction
  env_kwargs:
    start_angle_range:
    - 0.0
    - 1.55
git_revision: 13fa2263d47dd57c4803c328715abfab34dd7ebb (dirty)
command: python -m agents.train --env RodJump-v0-random-start --algo sac --seed 2
  --timesteps 150000
