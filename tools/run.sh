#!/usr/bin/env bash
# `make run` with the runner's exit status as its own (make turns every failure into 2):
#   tools/run.sh [--scenario NAME] [--mode lockstep|realtime] [--domain-id N] ...
# 0 pass, 1 fail, 2 malformed scenario/params, 3 graph stalled or a node died,
# 130 / 143 interrupted by SIGINT / SIGTERM (README, "Exit status").
set -euo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
tools/setup.sh
# shellcheck disable=SC1091
. tools/env.sh
exec python -m unicycle_bringup.run_cli "$@"
