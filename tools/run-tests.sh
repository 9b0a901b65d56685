#!/usr/bin/env bash
# The test suite: the lint (ruff, mypy; ruff.toml, mypy.ini; the package import rules of
# tools/import_graph.py --check), then pytest over the unit tests of every package and the
# cross-package tests in test/.  Run through `make test` /
# `make test-fast` / `make lint` (which set up and source the workspace first).
#   tools/run-tests.sh [PYTEST_ARGS...]   lint, then every test (graph tests over real DDS too)
#   tools/run-tests.sh --fast [ARGS...]   lint, then the tests not marked `graph` (no processes)
#   tools/run-tests.sh --lint             the lint only
# UNICYCLE_TEST_DOMAIN_OFFSET shifts the graph tests' ROS_DOMAIN_ID (test/graph_helpers.py).
set -uo pipefail
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"

lint() {
  echo "run-tests: ruff check" >&2
  ruff check --quiet --output-format concise . || return 1
  echo "run-tests: mypy" >&2
  mypy || return 1
  echo "run-tests: import rules" >&2
  python tools/import_graph.py --check || return 1
}

marker=()
case "${1:-}" in
  --lint) lint; exit $? ;;
  --fast) shift; marker=(-m "not graph") ;;
esac

lint || { echo "run-tests: lint failed (ruff/mypy above) -- not running the tests" >&2; exit 1; }

mkdir -p test-output
python -m pytest --import-mode=importlib -p no:cacheprovider -q \
  -o junit_family=xunit2 --junitxml=test-output/junit.xml \
  "${marker[@]}" src/*/test test "$@"
rc=$?
if [ "$rc" -eq 5 ]; then
  echo "run-tests: pytest collected no tests -- treating as a failure" >&2
  exit 1
fi
exit "$rc"
