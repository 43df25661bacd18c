config_name: Jump-v0
env_id: Jump-v0
algo: ppo
seed: 0
timesteps: 800000
hyperparams:
  n_timesteps: 2000000
  n_envs: 4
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
  env_kwargs: {}
  base_env: Jump-v0
git_revision: 251ad770b2e8e9ba242c67c2f22f8b74f730acfb
command: python -m agents.train --env Jump-v0 --algo ppo --seed 0 --timesteps 800000
  --hyperparams 'gamma=1.0'
