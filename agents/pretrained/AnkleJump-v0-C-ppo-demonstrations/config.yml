config_name: AnkleJump-v0-C-reference-starts
env_id: AnkleJump-v0
algo: ppo
seed: 1
timesteps: 600000
hyperparams:
  base_env: AnkleJump-v0
  n_timesteps: 600000
  n_envs: 4
  vec_env: dummy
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
  time_feature: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: -0.5
  env_kwargs:
    model: C
  reference_starts:
    fraction: 0.5
    anneal_timesteps: 360000
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: a4202bc4ab4370e5f1abe7a38e8d02ba34d4a256 (dirty)
command: python -m agents.train --env AnkleJump-v0-C-reference-starts --algo ppo --seed
  1 --timesteps 600000
