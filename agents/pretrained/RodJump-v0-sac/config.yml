config_name: RodJump-v0
env_id: RodJump-v0
algo: sac
seed: 0
timesteps: 20000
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
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
    - 64
    - 64
  env_kwargs: {}
  base_env: RodJump-v0
git_revision: 65d547fb97f088466e994fccf5dc57654cba4170 (dirty)
command: python -m agents.train --env RodJump-v0 --algo sac --seed 0 --timesteps 20000
