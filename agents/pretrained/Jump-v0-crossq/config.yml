config_name: Jump-v0
env_id: Jump-v0
algo: crossq
seed: 2
timesteps: 150000
hyperparams:
  n_timesteps: 150000
  n_envs: 1
  vec_env: native
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  train_freq: 2
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  policy_delay: 3
  n_steps: 5
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
      pi:
      - 128
      - 128
      qf:
      - 256
      - 256
    renorm_warmup_steps: 5000
    use_sde: false
  env_kwargs: {}
  base_env: Jump-v0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 88d1a3ff5a85458f9b5fb78388e616a2b7be439e (dirty)
command: python -m agents.train --env Jump-v0 --algo crossq --seed 2 --timesteps 150000
