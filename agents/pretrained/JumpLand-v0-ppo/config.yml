config_name: JumpLand-v0
env_id: JumpLand-v0
algo: ppo
seed: 2
timesteps: 1000000
hyperparams:
  n_timesteps: 1000000
  n_envs: 4
  vec_env: native
  policy: MlpPolicy
  n_steps: 512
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
  base_env: JumpLand-v0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: aea62b127a7f77887f06fdf7be0e01c5bbcf209c
command: python -m agents.train --env JumpLand-v0 --algo ppo --seed 2 --timesteps
  1000000
