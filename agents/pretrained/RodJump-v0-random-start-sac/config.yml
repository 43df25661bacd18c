config_name: RodJump-v0-random-start
env_id: RodJump-v0
algo: sac
seed: 0
timesteps: 150000
hyperparams:
  base_env: RodJump-v0
  n_timesteps: 60000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  gamma: 1.0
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
  exploring_starts:
    fraction: 0.5
    release_angle_max: 1.4
    draw: release_angle
  env_kwargs:
    start_angle_range:
    - 0.0
    - 1.55
  time_feature: true
  replay_buffer_kwargs:
    handle_timeout_termination: false
git_revision: 2c48cdcb0e97359ca18ff70b2e484c5f62c86718 (dirty)
command: 'python -m agents.train --env RodJump-v0-random-start --algo sac --seed 0
  --timesteps 150000 --hyperparams ''gamma=1.0'' --hyperparams ''time_feature=true''
  --hyperparams ''replay_buffer_kwargs={"handle_timeout_termination": false}'''
