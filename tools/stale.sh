#!/usr/bin/env bash
# Prints the first file under src/ (symlinks followed: src/unicycle_bringup/config ->
# ../../config) newer than the build stamp given, nothing when the build is fresh.
# Used by tools/setup.sh: a config/*.yaml edit must rebuild, since `ros2 launch` reads the
# installed copy.   Usage: tools/stale.sh <stamp file>   (run in the workspace top)
set -euo pipefail
find -L src -newer "$1" -print -quit
