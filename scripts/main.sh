#!/usr/bin/env bash
# Set up (or reuse) .venv and run the main job end to end:
#   1. the rod jump under its exact optimal policy (simulated vs exact apex, plot, animation);
#   2. the shipped Jump-v0 bang-bang optimum replayed (height, lift-off, GRF), and the
#      AnkleJump-v0 optima (models A, B, C) replayed beside Zajac et al.'s three-phase answer;
#   3. every pretrained agent evaluated against its optimum, with comparison reports;
#   4. a short PPO training run on RodJump-v0 logged to TensorBoard (tensorboard --logdir runs).
# Outputs go to runs/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh rl
. .venv/bin/activate
export SDL_VIDEODRIVER=dummy MPLBACKEND=Agg OMP_NUM_THREADS=1
python -m optimal.rod_demo --out runs/rod
python - <<'PY'
from optimal.env_replay import replay
from optimal.reference import load_reference
for posture in ("squat", "preferred", "deep"):
    try:
        ref = load_reference("Jump-v0", posture)
    except ValueError as exc:
        print(exc)
        continue
    out = replay(ref, control_dt=0.01)
    print(f"Jump-v0 {posture}: bang-bang optimum {ref.jump_height * 100:.2f} cm (core replay "
          f"{out['core_jump_height'] * 100:.2f} cm, env at 10 ms {out['env_jump_height'] * 100:.2f}"
          f" cm), lift-off {ref.lift_off_time:.3f} s, peak GRF {ref.peak_vertical_grf_bw:.2f} BW (10 ms mean)")
PY
python -m optimal.ankle --replay
# The studies of the optimum on an embedded local Ray: the shipped records are reused (only
# points without a record are solved); the timing map is re-simulated from scratch here.
python -m optimal.study timing --out runs/main_job_studies --no-progress
python -m optimal.study sensitivity --report
python -m optimal.study depth --report
python -m optimal.study posture --report
python -m optimal.drops --figure runs/main_job_studies/landing-drops.png
for d in agents/pretrained/*-*/; do
  [ -d "$d" ] || continue
  case "$d" in
    *random-start*) episodes=(--start-angles 32) ;;  # one episode from each of 32 start angles
    *) episodes=(--episodes 5) ;;
  esac
  python -m agents.evaluate "$d" "${episodes[@]}" --report runs/reports/agents
done
python -m agents.train --env RodJump-v0 --algo ppo --seed 0 --timesteps 20000 --eval-freq 5000 \
  --no-progress
echo "TensorBoard: tensorboard --logdir runs"
