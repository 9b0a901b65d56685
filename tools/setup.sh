#!/usr/bin/env bash
# Idempotent set-up: virtual environment with pinned requirements, then colcon build.
# Quick when nothing changed (stamp files).  Usage: tools/setup.sh
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
PY=${PYTHON:-python3}
venv=.venv

if [ ! -x "$venv/bin/python" ] || [ requirements.txt -nt "$venv/.requirements.stamp" ]; then
  echo "[setup] creating virtual environment and installing requirements.txt"
  [ -x "$venv/bin/python" ] || "$PY" -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
  touch "$venv/.requirements.stamp"
fi

# shellcheck disable=SC1091
. tools/env.sh --no-install

stamp=install/.build.stamp
# -L: follow src/unicycle_bringup/config -> ../../config, so a config/*.yaml edit rebuilds
# (the installed share/unicycle_bringup/config that `ros2 launch` reads is a copy)
if [ ! -f "$stamp" ] || [ -n "$(tools/stale.sh "$stamp")" ] \
   || [ "$venv/.requirements.stamp" -nt "$stamp" ]; then
  echo "[setup] colcon build"
  colcon --log-base log build --base-paths src \
    --event-handlers console_direct- console_cohesion- summary- status- \
    --cmake-args -DPython3_EXECUTABLE="$VIRTUAL_ENV/bin/python" -DBUILD_TESTING=OFF \
    > log/colcon-build.log 2>&1 || { tail -n 60 log/colcon-build.log; echo "[setup] colcon build failed (log/colcon-build.log)"; exit 1; }
  touch "$stamp"
fi
