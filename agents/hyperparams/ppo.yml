# PPO hyperparameters keyed by env id (rl-baselines3-zoo layout: agents/train.py reads these).
# Values start from rl-baselines3-zoo's continuous-control PPO settings (hyperparams/ppo.yml,
# e.g. Pendulum-v1 / BipedalWalker-v3) and were adapted to short, undiscounted episodes; every
# change is commented.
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

RodJump-v0-random-start:
  base_env: RodJump-v0
  n_timesteps: 400000
  n_envs: 4
  policy: MlpPolicy
  n_steps: 512
  batch_size: 128
  # Undiscounted, the task's own objective.  With 0.999 a lowering that takes ~0.2-0.4 s is
  # worth 1-9 % less than its height gain says, about what lowering gains from the lowest
  # starts (scripts/discount_bias.py): 3 seeds pushed at once from below 0.1-0.25 rad, worst
  # starts 90.0 / 87.2 / 95.2 %.  Episodes end at the apex (<= 3 s), so returns stay finite.
  gamma: 1.0
  gae_lambda: 0.95
  n_epochs: 10
  # With ent_coef 0 and log_std_init -1 both seeds settled on "push at once" (77.6 %: the
  # valley between pushing and lying down first is not crossed by small exploration).
  ent_coef: 0.01
  learning_rate: 3.0e-4
  clip_range: 0.2
  normalize: true
  policy_kwargs:
    net_arch: [64, 64]
    log_std_init: 0.0
  # Training only: half the episodes start as if lowering from rest (agents.wrappers).
  # Tried before: gSDE (use_sde, sde_sample_freq -1, log_std_init -1.5): 40-70 % at 250k.
  exploring_starts: {fraction: 0.5, release_angle_max: 1.4, draw: speed}
  # The best model is the one whose worst of 20 validation starts (evenly spaced over the range,
  # both ends included; agents.wrappers.StartAngleCycle) is highest (best_model_metric
  # worst_fraction, agents.callbacks.JumpEvalCallback): the target is "from each start".
  # Before (the same training runs, identical to the digit): the highest mean return over 5
  # random starts, worst starts 97.6 / 95.1 / 92.6 % (seeds 0 / 1 / 2); over the midpoints of 16
  # equal bins, 99.8 / 99.7 / 95.1 %: seed 2's pick pushed at once from 0.1 rad.  Its switch
  # from pushing to lowering moves back and forth between checkpoints (0.1 rad: 95.1 % at 360k,
  # 97.5 % at 300k), and a mean over starts hardly sees one start's 2-5 %.
  # Late in training seed 1 lowers to the horizontal and stays lying there: validation mean
  # below 0 at 360k, 390k and 400k; its 360k and 400k checkpoints get <= 0 % from every start.
  # With gamma 1 lying still is the same self-loop as for SAC without the time feature (sac.yml).
  eval_start_angles: {n: 20, include_ends: true}
  best_model_metric: worst_fraction
  env_kwargs:
    # Uniform start angles, from all of which lowering first is optimal.  Up to 1.55 rad: from
    # above ~1.565 rad the rod takes longer than the 3 s time limit to fall and push.
    start_angle_range: [0.0, 1.55]

Jump-v0:
  n_timesteps: 800000     # the target allows 2M
  n_envs: 4
  policy: MlpPolicy
  n_steps: 256            # episodes are ~50-110 control steps
  batch_size: 256
  # Undiscounted.  With 0.999 (3 seeds, 800k-1.2M steps): 91.5 / 92.3 / 91.6 %, the pretrained
  # one lifting off at 0.43 s without a countermovement; by scripts/discount_bias.py (as of
  # commit 251ad77) that objective rated its policy (0.511) above the optimum's (0.509).
  # With gamma 1 (800k steps): 99.7 / 96.9 / 90.6 %; seeds 0 and 1 sink into a countermovement
  # first (H falls by 11.8 and 7.6 cm; the optimum's by 12.9 cm) and lift off at 0.86 and
  # 0.74 s; seed 2 lifts off at 0.49 s without one.
  # Seed 0 fell to 4.7 cm of jump height at 200k steps and recovered by 500k.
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
