config_name: RodJump-v0-random-start-long
env_id: RodJump-v0
algo: ppo
seed: 0
timesteps: 2000000
hyperparams:
  base_env: RodJump-v0
  n_timesteps: 2000000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.01
  learning_rate: 0.0003
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: 0.0
  exploring_starts:
    fraction: 0.5
    release_angle_max: 1.4
    draw: speed
  eval_start_angles:
    n: 40
    include_ends: true
  best_model_metric: worst_fraction
  env_kwargs:
    start_angle_range:
    - 0.0
    - 1.55
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: b71659aa17a69826edf7aef80c8e7aa64dc87d44 (dirty)
command: python -m agents.train --env RodJump-v0-random-start-long --algo ppo --seed
  0 --timesteps 2000000
