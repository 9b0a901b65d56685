#!/usr/bin/env bash
# The whole test suite (unit tests of every package, then the graph tests over real DDS).
# Run through `make test` (which sets up and sources the workspace first).
set -uo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
mkdir -p test-output
python -m pytest --import-mode=importlib -p no:cacheprovider -q \
  -o junit_family=xunit2 --junitxml=test-output/junit.xml \
  src/*/test test "$@"
rc=$?
if [ "$rc" -eq 5 ]; then
  echo "run-tests: pytest collected no tests -- treating as a failure" >&2
  exit 1
fi
exit "$rc"
