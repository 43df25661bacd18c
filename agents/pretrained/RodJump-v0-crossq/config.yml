config_name: RodJump-v0-short-warmup
env_id: RodJump-v0
algo: crossq
seed: 1
timesteps: 30000
hyperparams:
  n_timesteps: 30000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  policy_delay: 3
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
      pi:
      - 64
      - 64
      qf:
      - 256
      - 256
    renorm_warmup_steps: 5000
    use_sde: false
  env_kwargs: {}
  base_env: RodJump-v0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 43d2af51d7dc58f4fbc290057f5c368d86dbc315
command: python -m agents.train --env RodJump-v0-short-warmup --algo crossq --seed
  1 --timesteps 30000
