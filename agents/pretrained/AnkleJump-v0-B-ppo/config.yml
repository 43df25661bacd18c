config_name: AnkleJump-v0-B-edge-pink-lambda-8envs
env_id: AnkleJump-v0
algo: ppo
seed: 0
timesteps: 2000000
hyperparams:
  base_env: AnkleJump-v0
  n_timesteps: 2000000
  n_envs: 8
  vec_env: native
  policy: MlpPolicy
  n_steps: 512
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.995
  n_epochs: 10
  ent_coef: 0.01
  learning_rate: 0.0003
  clip_range: 0.2
  normalize: true
  time_feature: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    log_std_init: 0.0
  env_kwargs:
    model: B
  action_mean_init: -1.0
  pink_noise: true
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: a35610d4719a872809a5f5e73e201f482d2084c5 (dirty)
command: python -m agents.train --env AnkleJump-v0-B-edge-pink-lambda-8envs --algo
  ppo --seed 0 --timesteps 2000000
