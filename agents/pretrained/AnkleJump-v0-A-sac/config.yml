config_name: AnkleJump-v0-A-rest-bootstrap-1step
env_id: AnkleJump-v0
algo: sac
seed: 2
timesteps: 150000
hyperparams:
  base_env: AnkleJump-v0
  n_timesteps: 150000
  n_envs: 1
  vec_env: native
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 150000
  batch_size: 256
  gamma: 1.0
  time_feature: true
  replay_buffer_kwargs:
    handle_timeout_termination: false
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto_0.01
  n_steps: 1
  normalize:
    norm_obs: true
    norm_reward: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    use_sde: false
  env_kwargs:
    model: A
  passive_lead_in:
    fraction: 0.5
    max_time: 1.0
  action_map: saturating
  rest_option: bootstrap
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 9a45348d422884a4394f71a328d825e81810a284
command: python -m agents.train --env AnkleJump-v0-A-rest-bootstrap-1step --algo sac
  --seed 2 --timesteps 150000
