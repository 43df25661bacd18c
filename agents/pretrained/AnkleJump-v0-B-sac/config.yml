config_name: AnkleJump-v0-B-lead-in-saturating
env_id: AnkleJump-v0
algo: sac
seed: 1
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
    n_steps: 5
    gamma: 1.0
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto_0.01
  n_steps: 5
  normalize:
    norm_obs: true
    norm_reward: true
  policy_kwargs:
    net_arch:
    - 64
    - 64
    use_sde: false
  env_kwargs:
    model: B
  passive_lead_in:
    fraction: 0.5
    max_time: 1.0
  action_map: saturating
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: fb0f234859571b2f5a9658c3cbe72acf1fafb810 (dirty)
command: python -m agents.train --env AnkleJump-v0-B-lead-in-saturating --algo sac
  --seed 1 --timesteps 150000
