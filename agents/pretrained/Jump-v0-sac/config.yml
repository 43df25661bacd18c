config_name: Jump-v0
env_id: Jump-v0
algo: sac
seed: 0
timesteps: 300000
hyperparams:
  n_timesteps: 300000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  gamma: 0.99
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  replay_buffer_class: NStepReplayBuffer
  replay_buffer_kwargs:
    n_steps: 5
  normalize:
    norm_obs: true
    norm_reward: false
  policy_kwargs:
    net_arch:
    - 128
    - 128
  env_kwargs: {}
  base_env: Jump-v0
git_revision: 2496ad12db55ce05bd9d3a1ec65eb1a38f009c81 (dirty)
command: python -m agents.train --env Jump-v0 --algo sac --seed 0 --timesteps 300000
