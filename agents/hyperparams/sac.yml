# SAC hyperparameters keyed by env id (rl-baselines3-zoo layout). Start: zoo's SAC settings for
# continuous control (hyperparams/sac.yml, e.g. Pendulum-v1, Hopper-v3); changes commented.
# The runs behind the comments: docs/rl-jump.md, docs/rl-rod.md, docs/discounting.md.
RodJump-v0: &rod_sac
  n_timesteps: 30000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3   # zoo Pendulum-v1
  buffer_size: 100000
  batch_size: 256
  gamma: 0.99            # 0.999 with reward normalisation did worse (docs/rl-rod.md)
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  # Observations only: replayed rewards under a drifting running scale made the targets drift.
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {}

# Its pushes stop short of the bound under tanh: 99.24 %, 99.97 % with the actions scaled by
# 1.05 (scripts/action_gain.py); this map reaches the bounds at a = +-0.9 (agents.scoring).
RodJump-v0-saturating:
  <<: *rod_sac
  base_env: RodJump-v0
  action_map: saturating

RodJump-v0-random-start: &rod_random_sac
  base_env: RodJump-v0
  n_timesteps: 150000
  n_envs: 1
  policy: MlpPolicy
  learning_rate: 1.0e-3
  buffer_size: 100000
  batch_size: 256
  # Undiscounted: with 0.995 pushing at once beats lowering first (docs/discounting.md).
  gamma: 1.0
  # Remaining time in the observation: without it the rod learned to lie still (docs/rl-rod.md).
  time_feature: true
  replay_buffer_kwargs: {handle_timeout_termination: false}  # truncations are terminals
  tau: 0.02
  train_freq: 1
  gradient_steps: 1
  learning_starts: 1000
  ent_coef: auto
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [64, 64]
  # Training only: half the episodes start as if lowering from rest; without, it pushed at once.
  exploring_starts: {fraction: 0.5, release_angle_max: 1.4, draw: release_angle}
  # Best model = highest worst of 20 validation starts: the target is "from each start".
  eval_start_angles: {n: 20, include_ends: true}
  best_model_metric: worst_fraction
  env_kwargs:
    start_angle_range: [0.0, 1.55]   # see ppo.yml

# The issue's whole off-policy budget: lowering from the top of the range is learned last (every
# seed pushed at once from 1.55 rad up to 120-130k steps), and 1.55 rad is each seed's worst start.
RodJump-v0-random-start-long:
  <<: *rod_random_sac
  n_timesteps: 300000

# The long run's SAC pushed at excitation 0.94-0.999 where the optimum's is 1: tanh reaches the
# affine map's bounds only asymptotically (scripts/action_gain.py); this map reaches them at 0.9.
RodJump-v0-random-start-saturating:
  <<: *rod_random_sac
  n_timesteps: 300000
  action_map: saturating

Jump-v0: &jump_sac
  # The issue allows 300k; the earlier model's seeds were within 2.1 points of their 300k score
  # at 150k (docs/rl-jump.md), and three seeds of 150k fit a session.
  n_timesteps: 150000
  n_envs: 1
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  learning_rate: 3.0e-4   # zoo Hopper-v3
  buffer_size: 300000
  batch_size: 256
  # Tried 0.995, 0.999 and 1: none clearly better, all the same quick push (docs/rl-jump.md).
  gamma: 0.99
  tau: 0.005
  train_freq: 2           # one gradient step per two env steps: 300k steps fit in a session
  gradient_steps: 1
  learning_starts: 5000
  ent_coef: auto
  # 5-step returns (SB3's NStepReplayBuffer; agents.train hands it the configured gamma).
  n_steps: 5
  normalize: {norm_obs: true, norm_reward: false}
  policy_kwargs:
    net_arch: [128, 128]
    optimizer_kwargs: {foreach: true}  # torch's multi-tensor Adam: ~18 % less time a step here
  env_kwargs: {}

# Exploration remedy, no reference used: rollout noise pink along the episode (Eberhard et al.
# 2023, agents.pink_noise), so a relaxed stretch can last the optimum's 34 control steps.
Jump-v0-pink: &jump_sac_pink
  <<: *jump_sac
  base_env: Jump-v0
  # Undiscounted: under 0.99 the quick push is worth more than the optimum (docs/discounting.md).
  gamma: 1.0
  time_feature: true      # with gamma 1 the time limit is part of the state, as the ankle's SAC
  replay_buffer_kwargs: {handle_timeout_termination: false}  # truncations are terminals
  ent_coef: auto_0.01     # from 1 it took ~70k steps to fall to its working ~1e-4 (docs/rl-jump.md)
  pink_noise: true

# Exploration remedy, no reference used: Jump-v0-pink with its actor starting near rest, as
# PPO's Jump-v0-rest-init: from its start PPO's exploration never sank 5 cm (docs/rl-exploration.md).
Jump-v0-pink-rest-init: &jump_sac_rest
  <<: *jump_sac_pink
  action_mean_init: -2.0  # before the tanh: the mean excitation 0.018, 84 % of samples below 0.12

# Exploration remedy, no reference used: the rest start with the warm-up drawn from the actor:
# before learning_starts SB3 samples the box uniformly, half excitation on average, whatever
# the actor's start, and from there no exploration sank 5 cm (docs/rl-exploration.md).
Jump-v0-pink-rest-warmup:
  <<: *jump_sac_rest
  learning_starts: 256    # one batch: the actor (near rest) acts from step 256, not 5000

# Exploration remedy, no reference used: Jump-v0-pink with half the training episodes begun
# part-way into a relaxed sink (agents.wrappers.PassiveStarts), as the rod's SAC needed its
# exploring starts to lower first: the critic then sees pushes from sunk states.
Jump-v0-pink-passive-starts:
  <<: *jump_sac_pink
  vec_env: dummy          # the start wrappers wrap single envs
  # Up to 0.5 s relaxed, PPO's Jump-v0-passive-starts: relaxed, the jumper collapses at 0.89 s.
  passive_starts: {fraction: 0.5, max_time: 0.5}

# Exploration remedy, no reference used: Jump-v0-pink whose rollouts may begin relaxed, kept in
# the replay buffer (agents.passive_lead_in): with passive starts the critic never saw what
# relaxing into a sink is worth, and the actor pushed at once though 30 relaxed steps gained 10 %.
Jump-v0-pink-lead-in:
  <<: *jump_sac_pink
  passive_lead_in: {fraction: 0.5, max_time: 0.5}  # PPO's passive starts' 0.5 s (collapse at 0.89 s)

# Exploration remedy, no reference used: the lead-ins under the saturating map (agents.scoring),
# where rest is a ≤ -0.9, a finite actor mean: the lead-in critic rated one more relaxed step
# 0.007 below its own action where the returns tie (scripts/relaxed_prefix.py --critic).
Jump-v0-pink-lead-in-saturating: &jump_sac_lead_in_saturating
  <<: *jump_sac_pink
  passive_lead_in: {fraction: 0.5, max_time: 0.5}
  action_map: saturating

# Exploration remedy, no reference used: the above with 30 ms control steps, tripling what one
# relaxed decision gains (0.0005-0.0008 m a 10 ms step, under the critic's error); the optimum
# held per 30 ms step keeps 99.3 % (python -m optimal.env_replay --control-dt 0.03).
Jump-v0-pink-lead-in-saturating-30ms: &jump_sac_30ms
  <<: *jump_sac_lead_in_saturating
  env_kwargs: {control_dt: 0.03}

# Exploration remedy, no reference used: the above with the rest option (agents.rest_option):
# there the critic rated resting above the actor's first action and the actor never got there.
Jump-v0-pink-rest-option: &jump_sac_rest_option
  <<: *jump_sac_30ms
  rest_option: true

# The above with the option in the critic's targets too: there the critic valued resting as
# resting once and then pushing, and the rest stopped after 0.21 s (agents.rest_option).
Jump-v0-pink-rest-bootstrap: &jump_sac_rest_bootstrap
  <<: *jump_sac_rest_option
  rest_option: bootstrap

# The above with one-step targets: its critic's value of resting after 0.21 s relaxed was 0.04
# below its own one-step backup there, the 5-step returns carrying older policies' pushes.
Jump-v0-pink-rest-bootstrap-1step: &jump_sac_rest_bootstrap_1step
  <<: *jump_sac_rest_bootstrap
  n_steps: 1

# The issue's other postures, with the best SAC config above. Relaxed, the jumper collapses at
# 0.86 s (preferred) and 0.84 s (deep), past the lead-ins' 0.5 s (tests/test_passive_lead_in.py);
# their optima held per 30 ms keep 98.7 and 99.6 %
# (python -m optimal.env_replay --posture P --control-dt 0.03).
Jump-v0-preferred-pink-rest-bootstrap-1step:
  <<: *jump_sac_rest_bootstrap_1step
  env_kwargs: {control_dt: 0.03, posture: preferred}

Jump-v0-deep-pink-rest-bootstrap-1step:
  <<: *jump_sac_rest_bootstrap_1step
  env_kwargs: {control_dt: 0.03, posture: deep}

# The issue's whole off-policy budget: at 150k the rest stopped where the critic undervalued
# resting in the sunk states it had rarely seen (0.03-0.06 m low, docs/rl-exploration.md).
Jump-v0-pink-rest-option-long:
  <<: *jump_sac_rest_option
  n_timesteps: 300000

# AnkleJump-v0, one config per torque model (envs.ankle: A, B, C), B and C as A.
AnkleJump-v0-A: &ankle_sac
  base_env: AnkleJump-v0
  n_timesteps: 150000     # at one gradient step per two env steps, ~15 min here
  n_envs: 1
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  learning_rate: 3.0e-4   # zoo Hopper-v3
  buffer_size: 150000
  batch_size: 256
  # Undiscounted: the optimum waits ~0.9 s relaxed before it pushes (docs/discounting.md).
  gamma: 1.0
  # The optimum ends near the 2 s limit: the remaining time is part of the state, and a
  # truncation is then a true terminal.
  time_feature: true
  replay_buffer_kwargs: {handle_timeout_termination: false}
  tau: 0.005
  train_freq: 2           # one gradient step per two env steps, as Jump-v0's SAC
  gradient_steps: 1
  learning_starts: 5000
  # From 1 (SB3's auto start) the entropy swamped the ~1e-4 m per-step rewards for 70k steps.
  ent_coef: auto_0.01
  n_steps: 5              # 5-step returns, as Jump-v0's SAC: ~200-step undiscounted episodes
  # Rewards scaled by their returns' spread: raw, the ~1e-4 m a step stayed at 5 % for 70k steps.
  normalize: {norm_obs: true, norm_reward: true}
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {model: A}

AnkleJump-v0-B:
  <<: *ankle_sac
  env_kwargs: {model: B}

AnkleJump-v0-C:
  <<: *ankle_sac
  env_kwargs: {model: C}

# Exploration remedy, no reference used: each torque model's SAC with Jump-v0-pink's pink
# rollout noise (agents.pink_noise): the ankle optimum waits ~0.9 s relaxed before it pushes.
AnkleJump-v0-A-pink:
  <<: *ankle_sac
  pink_noise: true

AnkleJump-v0-B-pink:
  <<: *ankle_sac
  pink_noise: true
  env_kwargs: {model: B}

AnkleJump-v0-C-pink:
  <<: *ankle_sac
  pink_noise: true
  env_kwargs: {model: C}

# Exploration remedy, no reference used: Jump-v0's relaxed lead-ins (agents.passive_lead_in)
# under the saturating map: the ankle optimum waits ~0.9 s relaxed, which every SAC seed skipped.
AnkleJump-v0-A-lead-in-saturating: &ankle_sac_lead_in
  <<: *ankle_sac
  passive_lead_in: {fraction: 0.5, max_time: 1.0}  # the optimum's ~0.9 s wait, and more
  action_map: saturating

AnkleJump-v0-B-lead-in-saturating:
  <<: *ankle_sac_lead_in
  env_kwargs: {model: B}

AnkleJump-v0-C-lead-in-saturating:
  <<: *ankle_sac_lead_in
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the above with the rest option in rollouts and in
# one-step critic targets, Jump-v0's best off-policy config (agents.rest_option).
AnkleJump-v0-A-rest-bootstrap-1step: &ankle_sac_rest_bootstrap
  <<: *ankle_sac_lead_in
  rest_option: bootstrap
  n_steps: 1              # under 5-step returns the critic did not fit its backup of resting

AnkleJump-v0-B-rest-bootstrap-1step:
  <<: *ankle_sac_rest_bootstrap
  env_kwargs: {model: B}

AnkleJump-v0-C-rest-bootstrap-1step:
  <<: *ankle_sac_rest_bootstrap
  env_kwargs: {model: C}
