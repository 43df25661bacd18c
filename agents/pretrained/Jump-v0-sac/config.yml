config_name: Jump-v0
env_id: Jump-v0
algo: sac
seed: 0
timesteps: 30000
hyperparams:
  n_timesteps: 300000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  gamma: 0.999
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  normalize: true
  policy_kwargs:
    net_arch:
    - 256
    - 256
  env_kwargs: {}
  base_env: Jump-v0
git_revision: 64a499599a9d183679e58e0d3d00513c10506a80 (dirty)
command: python -m agents.train --env Jump-v0 --algo sac --seed 0 --timesteps 30000
