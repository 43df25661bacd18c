config_name: RodJump-v0
env_id: RodJump-v0
algo: tqc
seed: 2
timesteps: 30000
hyperparams:
  n_timesteps: 30000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  top_quantiles_to_drop_per_net: 2
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
    - 64
    - 64
    use_sde: false
  env_kwargs: {}
  base_env: RodJump-v0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 9b763629160b6618774890f6d69ca70f515660e3 (dirty)
command: python -m agents.train --env RodJump-v0 --algo tqc --seed 2 --timesteps 30000
