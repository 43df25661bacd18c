config_name: Jump-v0-rest-init-8envs
env_id: Jump-v0
algo: ppo
seed: 1
timesteps: 2000000
hyperparams:
  n_timesteps: 2000000
  n_envs: 8
  vec_env: native
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.99
  n_epochs: 10
  ent_coef: 0.01
  learning_rate: 0.0003
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch:
    - 128
    - 128
    log_std_init: 0.0
  env_kwargs: {}
  base_env: Jump-v0
  ent_coef_hold_timesteps: 1300000
  ent_coef_anneal_timesteps: 1900000
  action_mean_init: -2.0
run:
  eval_freq: 10000
  eval_episodes: 5
  save_freq: 10000
git_revision: 7d320c69d6203e2028e3db3f1f8a02575b661c91 (dirty)
command: python -m agents.train --env Jump-v0-rest-init-8envs --algo ppo --seed 1
  --timesteps 2000000
