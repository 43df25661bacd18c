config_name: RodJump-v0-random-start-saturating
env_id: RodJump-v0
algo: sac
seed: 0
timesteps: 300000
hyperparams:
  base_env: RodJump-v0
  n_timesteps: 300000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  gamma: 1.0
  time_feature: true
  replay_buffer_kwargs:
    handle_timeout_termination: false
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
    use_sde: false
  exploring_starts:
    fraction: 0.5
    release_angle_max: 1.4
    draw: release_angle
  eval_start_angles:
    n: 20
    include_ends: true
  best_model_metric: worst_fraction
  env_kwargs:
    start_angle_range:
    - 0.0
    - 1.55
  action_map: saturating
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 0aa38917f2bfa564976f0f0c1baa04499b87b56b (dirty)
command: python -m agents.train --env RodJump-v0-random-start-saturating --algo sac
  --seed 0 --timesteps 300000
