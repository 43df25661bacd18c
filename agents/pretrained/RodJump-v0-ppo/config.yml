config_name: RodJump-v0
env_id: RodJump-v0
algo: ppo
seed: 0
timesteps: 200000
hyperparams:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  gamma: 0.999
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 0.0003
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -1.0
  env_kwargs: {}
  base_env: RodJump-v0
git_revision: 0b79f6734c6960f4ffe08db5dc90b2be492ccbeb (dirty)
command: python -m agents.train --env RodJump-v0 --algo ppo --seed 0 --timesteps 200000
