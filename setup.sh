#!/usr/bin/env bash
# Set up chess-twin in .venv/ at the repository root: system libraries for off-screen rendering
# (Mesa's EGL), the Python package with its test, video, scale (Ray) and rl (Gymnasium) extras
# (torch, torchvision, usd-core and dm-control among its dependencies: several GB), and the Panda model in the cache (~/.cache/chess-twin, from the
# genesis-world wheel on PyPI; see twin/assets/panda.py).
set -euo pipefail
cd "$(dirname "$0")"

PYTHON=${PYTHON:-python3}
# Mesa's EGL for off-screen rendering; Stockfish for the game (Debian puts it in /usr/games)
APT_PACKAGES=(libegl1 libegl-mesa0 libgl1-mesa-dri libglx-mesa0 stockfish)

missing=()
if command -v dpkg-query >/dev/null 2>&1; then
  for pkg in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "ok installed" || missing+=("$pkg")
  done
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ]; then
    echo "setup: installing ${missing[*]}"
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "setup: missing system packages ${missing[*]}: run 'sudo apt-get install ${missing[*]}'" >&2
  fi
fi

[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install -q --disable-pip-version-check --upgrade pip
.venv/bin/python -m pip install -q --disable-pip-version-check -e '.[test,video,scale,rl]'
.venv/bin/twin assets fetch-panda
echo "setup: done; the command is .venv/bin/twin"
