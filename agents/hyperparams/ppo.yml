# PPO hyperparameters keyed by env id (rl-baselines3-zoo layout: agents/train.py reads these).
# Values start from rl-baselines3-zoo's continuous-control PPO settings (hyperparams/ppo.yml,
# e.g. Pendulum-v1 / BipedalWalker-v3), adapted to short, undiscounted episodes; changes are
# commented. The runs behind the comments: docs/rl-jump.md, docs/rl-rod.md, docs/discounting.md, docs/rl-exploration.md.
RodJump-v0:
  n_timesteps: 200000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512            # 4 x 512 = 2048 samples per update (zoo default)
  batch_size: 128
  gamma: 0.999            # the return is the height gain: almost undiscounted
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true         # VecNormalize observations and rewards (zoo: normalize: true)
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -1.0    # start with moderate exploration in [0, 1] actions
  env_kwargs: {}

RodJump-v0-random-start: &rod_random_ppo
  base_env: RodJump-v0
  n_timesteps: 400000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  # Undiscounted: with 0.999 the seeds pushed at once from the lowest starts (docs/rl-rod.md).
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  # With 0 (and log_std_init -1) both seeds stayed on pushing at once (docs/rl-rod.md).
  ent_coef: 0.01
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: 0.0
  # Training only: half the episodes start as if lowering from rest (agents.wrappers).
  exploring_starts: {fraction: 0.5, release_angle_max: 1.4, draw: speed}
  # Best model = highest worst of 20 validation starts: the target is "from each start".
  eval_start_angles: {n: 20, include_ends: true}
  best_model_metric: worst_fraction
  env_kwargs:
    # Lowering first is optimal from all; above ~1.565 rad it takes longer than the 3 s limit.
    start_angle_range: [0.0, 1.55]

# The issue's whole PPO budget, and validation starts 0.04 rad apart, not 0.08: every seed's
# worst start was 0.05 rad, where it pushed at once, between the old grid's first two starts.
RodJump-v0-random-start-long:
  <<: *rod_random_ppo
  n_timesteps: 2000000
  eval_start_angles: {n: 40, include_ends: true}

Jump-v0: &jump_ppo
  n_timesteps: 800000     # the target allows 2M
  n_envs: 4
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  n_steps: 256            # episodes are ~50-110 control steps
  batch_size: 256
  # Undiscounted: 0.999 rates a quick push above the countermovement (docs/discounting.md).
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  env_kwargs: {}

# Jump-v0's settings from the other two start postures of Domire & Challis (2007), each
# scored against its own shipped optimum (optimal/reference/Jump-v0-<posture>.json).
Jump-v0-preferred:
  <<: *jump_ppo
  base_env: Jump-v0
  env_kwargs: {posture: preferred}

Jump-v0-deep:
  <<: *jump_ppo
  base_env: Jump-v0
  env_kwargs: {posture: deep}

# Jump-v0's settings at the issue's whole PPO budget: do the shallow sinks deepen with steps?
Jump-v0-long:
  <<: *jump_ppo
  base_env: Jump-v0
  n_timesteps: 2000000

# Exploration remedy, no reference used: Jump-v0's settings, half the training episodes begin
# part-way into a relaxed sink from the squat (agents.wrappers.PassiveStarts; docs/rl-exploration.md).
Jump-v0-passive-starts:
  base_env: Jump-v0
  n_timesteps: 800000     # as Jump-v0, to compare at the same budget
  n_envs: 4
  vec_env: dummy          # the start wrappers wrap single envs
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  # Up to 0.5 s relaxed: relaxed from the squat the jumper collapses at 0.89 s.
  passive_starts: {fraction: 0.5, max_time: 0.5}
  env_kwargs: {}

# Exploration remedy, no reference used: Jump-v0's settings, exploring wider from the start
# (std 1, not 0.61) and kept wide by an entropy bonus, as the random-start rod's PPO needed.
Jump-v0-entropy:
  <<: *jump_ppo
  base_env: Jump-v0
  ent_coef: 0.01          # the random-start rod's: with 0 its seeds stayed on pushing at once
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: 0.0

# Exploration remedy, no reference used: Jump-v0-entropy with its entropy bonus annealed to 0,
# so that the wide exploration that finds the countermovement can narrow to time it.
Jump-v0-entropy-anneal:
  <<: *jump_ppo
  base_env: Jump-v0
  n_timesteps: 2000000    # the issue's PPO budget, as Jump-v0-entropy's resumed runs
  ent_coef: 0.01          # Jump-v0-entropy's, falling linearly to 0 at 1.5M steps
  # Its seed 0 ended with exploration stds of 0.7-2.5 (the action range is 2): no fine timing.
  ent_coef_anneal_timesteps: 1500000
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: 0.0

# Exploration remedy, no reference used: Jump-v0-entropy's bonus held while its seeds find the
# countermovement, then annealed to 0 so that the found movement can narrow to its timing.
Jump-v0-entropy-hold: &jump_entropy_hold
  <<: *jump_ppo
  base_env: Jump-v0
  n_timesteps: 2000000    # the issue's PPO budget, as Jump-v0-entropy-anneal
  ent_coef: 0.01          # Jump-v0-entropy's
  ent_coef_hold_timesteps: 1300000  # Jump-v0-entropy's seeds found the countermovement by 1.3M
  ent_coef_anneal_timesteps: 1900000  # 0 for the last 100k steps, to narrow at no bonus
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: 0.0

# Exploration remedy, no reference used: Jump-v0-entropy-hold with GAE's trace spanning the
# episode, so that the critic's error does not bias the worth of relaxing longer (Schulman 2016).
Jump-v0-entropy-hold-lambda: &jump_lambda
  <<: *jump_entropy_hold
  gae_lambda: 0.99        # 1/(1-0.99) = 100 steps, the episode; 0.95's 20 steps < the 34-step relax

# The other two start postures (Domire & Challis 2007) with Jump-v0's best remedy so far.
Jump-v0-preferred-lambda:
  <<: *jump_lambda
  env_kwargs: {posture: preferred}

Jump-v0-deep-lambda:
  <<: *jump_lambda
  env_kwargs: {posture: deep}

# Exploration remedy, no reference used: Jump-v0-entropy-hold-lambda with a Beta policy on the
# action box (Chou et al. 2017), so the entropy bonus holds the spread of the actions taken
# (agents.beta_policy): its quick-push seed clipped 82 % of its Gaussian samples.
Jump-v0-beta:
  <<: *jump_lambda
  policy: BetaMlpPolicy
  policy_kwargs:
    net_arch: [128, 128]

# Exploration remedy, no reference used: Jump-v0-entropy-hold-lambda with pink rollout noise
# (Hollenstein et al. 2024; agents.pink_noise): every quick-push seed so far lacked a relaxed
# phase held ~30 steps, which white noise all but never draws (docs/rl-exploration.md).
Jump-v0-pink:
  <<: *jump_lambda
  pink_noise: true

# Exploration remedy, no reference used: Jump-v0-entropy-hold-lambda with its policy starting
# near rest (at -2 with std 1, 84 % of samples are excitation 0), not at half excitation, from
# which no stochastic episode sinks 5 cm (scripts/exploration_reach.py, docs/rl-exploration.md).
Jump-v0-rest-init: &jump_rest
  <<: *jump_lambda
  action_mean_init: -2.0

# The other two start postures with the rest start: their optima sink 24.0 and 18.4 cm.
Jump-v0-preferred-rest-init:
  <<: *jump_rest
  env_kwargs: {posture: preferred}

Jump-v0-deep-rest-init:
  <<: *jump_rest
  env_kwargs: {posture: deep}

# Exploration remedy, no reference used: the rest start with 30 ms control steps, as SAC's: its
# worst seed switched four extensors on 0.02-0.1 s early, up to ten 10 ms decisions to undo.
Jump-v0-rest-init-30ms:
  <<: *jump_rest
  env_kwargs: {control_dt: 0.03}  # the optimum held per 30 ms step keeps 99.3 %

# Larger batches, no reference used: the rest start with 8 envs, 2048 samples an update (zoo's
# default): its one shallow seed of six settled by 650k steps on a gradient from 1024.
Jump-v0-rest-init-8envs:
  <<: *jump_rest
  n_envs: 8

# Exploration remedy, no reference used: the rest start with pink rollout noise. Its worst seed
# switched four extensors on 0.02-0.1 s early; delaying a switch by k steps takes k off-samples
# in a row, all but never drawn white (docs/rl-exploration.md).
Jump-v0-rest-pink:
  <<: *jump_rest
  pink_noise: true

# Exploration remedy, no reference used: Jump-v0's settings with generalised state-dependent
# exploration (gSDE; Raffin et al. 2022), noise a function of the state held over a rollout.
Jump-v0-gsde:
  base_env: Jump-v0
  n_timesteps: 800000     # as Jump-v0, to compare at the same budget
  n_envs: 4
  vec_env: native
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  use_sde: true
  # One exploration function per rollout (256 steps, 3-5 episodes): a whole sink is coherent.
  sde_sample_freq: -1
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -2.0    # zoo's gSDE value (PPO, PyBullet envs)
  env_kwargs: {}

# RL with demonstrations (uses the optimum): Jump-v0's settings, half the training episodes
# start part-way along the shipped optimum, annealed to the true start (agents.wrappers).
Jump-v0-reference-starts:
  base_env: Jump-v0
  n_timesteps: 800000     # as Jump-v0, to compare at the same budget
  n_envs: 4
  vec_env: dummy          # the start wrappers wrap single envs
  policy: MlpPolicy
  n_steps: 256
  batch_size: 256
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  # Annealed over the first 60 %: the last 320k steps start at the true start only.
  reference_starts: {fraction: 0.5, anneal_timesteps: 480000}
  env_kwargs: {}

# AnkleJump-v0, one config per torque model (envs.ankle: A, B, C), B and C as A.
AnkleJump-v0-A: &ankle_ppo
  base_env: AnkleJump-v0
  n_timesteps: 600000     # ~200-step episodes; ~20 min here (the issue allows 30)
  n_envs: 4
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  n_steps: 512            # 4 x 512 = 2048 samples per update (zoo default)
  batch_size: 256
  # Undiscounted: the optimum waits ~0.9 s relaxed before it pushes (docs/discounting.md).
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  # The optimum ends near the 2 s limit: the remaining time is part of the state.
  time_feature: true
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -0.5
  env_kwargs: {model: A}

AnkleJump-v0-B:
  <<: *ankle_ppo
  env_kwargs: {model: B}

AnkleJump-v0-C:
  <<: *ankle_ppo
  env_kwargs: {model: C}

# Exploration remedy, no reference used: half the training episodes begin part-way into a
# relaxed fall from the lean (agents.wrappers.PassiveStarts; docs/rl-exploration.md).
AnkleJump-v0-A-passive-starts: &ankle_passive
  <<: *ankle_ppo
  n_timesteps: 300000     # the quick-push seeds had plateaued by 300k (docs/ankle-jump.md)
  vec_env: dummy          # the start wrappers wrap single envs
  # Up to 1 s relaxed: relaxed from the lean the jumper falls off its toes at 1.42-1.54 s.
  passive_starts: {fraction: 0.5, max_time: 1.0}
  env_kwargs: {model: A}

AnkleJump-v0-B-passive-starts:
  <<: *ankle_passive
  env_kwargs: {model: B}

AnkleJump-v0-C-passive-starts:
  <<: *ankle_passive
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the shipped config exploring wider from the start
# (std 1, not 0.61) and kept wide by an entropy bonus, as Jump-v0-entropy.
AnkleJump-v0-A-entropy: &ankle_entropy
  <<: *ankle_ppo
  # Jump-v0-entropy's, with which every Jump-v0 seed found the countermovement by 2M steps.
  ent_coef: 0.01
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: 0.0
  env_kwargs: {model: A}

AnkleJump-v0-B-entropy:
  <<: *ankle_entropy
  env_kwargs: {model: B}

AnkleJump-v0-C-entropy:
  <<: *ankle_entropy
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the entropy remedy with a Beta policy on the action
# box (Chou et al. 2017; agents.beta_policy), as Jump-v0-beta: its samples clipped 74-96 %.
AnkleJump-v0-A-beta: &ankle_beta
  <<: *ankle_entropy
  policy: BetaMlpPolicy
  policy_kwargs:
    net_arch: [64, 64]
  env_kwargs: {model: A}

AnkleJump-v0-B-beta:
  <<: *ankle_beta
  env_kwargs: {model: B}

AnkleJump-v0-C-beta:
  <<: *ankle_beta
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the entropy remedy with pink rollout noise, as
# Jump-v0-pink: the optimum's relaxed fall lasts ~0.9 s, 90 control steps.
AnkleJump-v0-A-pink: &ankle_pink
  <<: *ankle_entropy
  pink_noise: true
  env_kwargs: {model: A}

AnkleJump-v0-B-pink:
  <<: *ankle_pink
  env_kwargs: {model: B}

AnkleJump-v0-C-pink:
  <<: *ankle_pink
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the entropy remedy with its policy starting near rest,
# as Jump-v0-rest-init: the optimum starts relaxed for ~0.9 s (docs/ankle-jump.md).
AnkleJump-v0-A-rest-init: &ankle_rest
  <<: *ankle_entropy
  action_mean_init: -2.0
  env_kwargs: {model: A}

AnkleJump-v0-B-rest-init:
  <<: *ankle_rest
  env_kwargs: {model: B}

AnkleJump-v0-C-rest-init:
  <<: *ankle_rest
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the rest start with the mean at the box's lower edge
# (excitation 0, half the samples above it), not beyond: from -2, A's and C's seed 0 never rose
# into the box (docs/rl-exploration.md).
AnkleJump-v0-A-edge-init: &ankle_edge
  <<: *ankle_entropy
  action_mean_init: -1.0
  env_kwargs: {model: A}

AnkleJump-v0-B-edge-init:
  <<: *ankle_edge
  env_kwargs: {model: B}

AnkleJump-v0-C-edge-init:
  <<: *ankle_edge
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the edge start with pink rollout noise. From rest, no
# seed rose onto the toes and dropped back before its push (the optimum's ~0.3 s on-off-on);
# white noise all but never holds an excitation that long (docs/rl-exploration.md).
AnkleJump-v0-A-edge-pink: &ankle_edge_pink
  <<: *ankle_edge
  pink_noise: true
  env_kwargs: {model: A}

AnkleJump-v0-B-edge-pink:
  <<: *ankle_edge_pink
  env_kwargs: {model: B}

AnkleJump-v0-C-edge-pink:
  <<: *ankle_edge_pink
  env_kwargs: {model: C}

# Exploration remedy, no reference used: the edge start with pink noise and GAE's trace spanning
# the episode, as Jump-v0's lambda: 0.95's 20 steps < the optimum's rise, drop and rebound (A: 0.4 s).
AnkleJump-v0-A-edge-pink-lambda: &ankle_edge_pink_lambda
  <<: *ankle_edge_pink
  gae_lambda: 0.995       # 1/(1-0.995) = 200 steps, the 2 s episode
  n_timesteps: 2000000    # the issue's PPO budget: B's seeds still rose at 600k
  env_kwargs: {model: A}

AnkleJump-v0-B-edge-pink-lambda:
  <<: *ankle_edge_pink_lambda
  env_kwargs: {model: B}

AnkleJump-v0-C-edge-pink-lambda:
  <<: *ankle_edge_pink_lambda
  env_kwargs: {model: C}

# Larger batches, no reference used: the above with 8 envs, 4096 samples an update, as Jump-v0's
# 8 envs settled its shallow seed; B's lambda seed 2 collapsed after its best model at 830k.
AnkleJump-v0-A-edge-pink-lambda-8envs: &ankle_edge_pink_lambda_8envs
  <<: *ankle_edge_pink_lambda
  n_envs: 8
  env_kwargs: {model: A}

AnkleJump-v0-B-edge-pink-lambda-8envs:
  <<: *ankle_edge_pink_lambda_8envs
  env_kwargs: {model: B}

# Exploration remedy, no reference used: the shipped config with a tanh-squashed gSDE policy.
# The entropy remedy's means ran past the action box, clipping 74-96 % of its samples
# (scripts/action_saturation.py); squashed, a sample can never be clipped.
AnkleJump-v0-A-squashed: &ankle_squashed
  <<: *ankle_ppo
  use_sde: true
  sde_sample_freq: 4      # zoo's gSDE PPO value (PyBullet envs): noise redrawn every 4 steps
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: -2.0    # zoo's gSDE value, as Jump-v0-gsde
    squash_output: true
  env_kwargs: {model: A}

AnkleJump-v0-B-squashed:
  <<: *ankle_squashed
  env_kwargs: {model: B}

AnkleJump-v0-C-squashed:
  <<: *ankle_squashed
  env_kwargs: {model: C}

# RL with demonstrations (uses the optimum): the shipped config, half the training episodes
# start part-way along the model's shipped optimum, annealed to the true start (agents.wrappers).
AnkleJump-v0-A-reference-starts: &ankle_reference
  <<: *ankle_ppo
  vec_env: dummy          # the start wrappers wrap single envs
  # Annealed over the first 60 %, as Jump-v0-reference-starts: the last 240k start at the start.
  reference_starts: {fraction: 0.5, anneal_timesteps: 360000}
  env_kwargs: {model: A}

AnkleJump-v0-B-reference-starts:
  <<: *ankle_reference
  env_kwargs: {model: B}

AnkleJump-v0-C-reference-starts:
  <<: *ankle_reference
  env_kwargs: {model: C}

# The whole jump with landing: Jump-v0's settings, longer episodes (up to 300 steps).
JumpLand-v0:
  n_timesteps: 1000000    # ~40 min here beside the landing searches (the issue sets no budget)
  n_envs: 4
  vec_env: native        # the native vector env: bit for bit DummyVecEnv, faster
  policy: MlpPolicy
  n_steps: 512            # 4 x 512 = 2048 samples per update: several whole episodes
  batch_size: 256
  gamma: 1.0              # undiscounted, as Jump-v0: the return is the height kept
  gae_lambda: 0.95
  n_epochs: 10
  ent_coef: 0.0
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [128, 128]
    log_std_init: -0.5
  env_kwargs: {}
