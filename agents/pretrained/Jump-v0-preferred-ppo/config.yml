config_name: Jump-v0-preferred
env_id: Jump-v0
algo: ppo
seed: 1
timesteps: 800000
hyperparams:
  n_timesteps: 800000
  n_envs: 4
  vec_env: native
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 0.0003
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: -0.5
  env_kwargs:
    posture: preferred
  base_env: Jump-v0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 43d2af51d7dc58f4fbc290057f5c368d86dbc315
command: python -m agents.train --env Jump-v0-preferred --algo ppo --seed 1 --timesteps
  800000
