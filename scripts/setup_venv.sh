#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment in .venv and install what it needs.
#   scripts/setup_venv.sh            -> package + test tools
#   scripts/setup_venv.sh rl         -> also the RL stack (CPU torch first, then SB3) and video
# A stamp in .venv records what was installed; when pyproject.toml and the extras are the same
# the install is skipped (it took 15 s on every main-job run).
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PY" -m venv .venv
fi
. .venv/bin/activate
EXTRAS="render,optimal,ray,test"
if [ "${1:-}" = "rl" ]; then
  EXTRAS="$EXTRAS,rl,video"
fi
STAMP=.venv/.jumpenv-installed
WANT="$(sha256sum pyproject.toml | cut -d' ' -f1) $EXTRAS"
if [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$WANT" ] && python -c "import envs" 2>/dev/null; then
  exit 0
fi
python -m pip install --quiet --upgrade pip
if [ "${1:-}" = "rl" ]; then
  # A plain `pip install torch` pulls a multi-GB CUDA build. Install the CPU build explicitly
  # first (served locally on the project machines); pyproject keeps torch>=2.3 so it is kept.
  python -c "import torch" 2>/dev/null || python -m pip install --quiet "torch==2.13.0"
fi
python -m pip install --quiet -e ".[$EXTRAS]"
echo "$WANT" > "$STAMP"
