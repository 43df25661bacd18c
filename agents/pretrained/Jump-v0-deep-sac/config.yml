config_name: Jump-v0-deep-pink-rest-bootstrap-1step
env_id: Jump-v0
algo: sac
seed: 0
timesteps: 150000
hyperparams:
  n_timesteps: 150000
  n_envs: 1
  vec_env: native
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  gamma: 1.0
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto_0.01
  n_steps: 1
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
    - 128
    - 128
    optimizer_kwargs:
      foreach: true
    use_sde: false
  env_kwargs:
    control_dt: 0.03
    posture: deep
  base_env: Jump-v0
  time_feature: true
  replay_buffer_kwargs:
    handle_timeout_termination: false
  pink_noise: true
  passive_lead_in:
    fraction: 0.5
    max_time: 0.5
  action_map: saturating
  rest_option: bootstrap
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: a35610d4719a872809a5f5e73e201f482d2084c5 (dirty)
command: python -m agents.train --env Jump-v0-deep-pink-rest-bootstrap-1step --algo
  sac --seed 0 --timesteps 150000
