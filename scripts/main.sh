#!/usr/bin/env bash
# Set up (or reuse) .venv and run the main job: the rod jump under its exact optimal policy,
# printing simulated vs exact apex heights and writing a plot and an animation under runs/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup_venv.sh
. .venv/bin/activate
export SDL_VIDEODRIVER=dummy MPLBACKEND=Agg OMP_NUM_THREADS=1
python -m optimal.rod_demo "$@"
