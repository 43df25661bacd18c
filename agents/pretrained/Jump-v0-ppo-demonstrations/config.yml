config_name: Jump-v0-reference-starts
env_id: Jump-v0
algo: ppo
seed: 1
timesteps: 1200000
hyperparams:
  base_env: Jump-v0
  n_timesteps: 800000
  n_envs: 4
  vec_env: dummy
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
  reference_starts:
    fraction: 0.5
    anneal_timesteps: 480000
  env_kwargs: {}
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 8b907f511954148e561789681867803a9d1d749e (dirty)
command: python -m agents.train --env Jump-v0-reference-starts --algo ppo --seed 1
  --timesteps 800000
