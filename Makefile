# The two commands: `make run` (the default scenario in lockstep, recorded) and `make test`
# (lint, then every test); `make test-fast` (lint, then the tests that start no process or DDS
# participant), `make lint` (ruff + mypy) and `make sim` (one scenario in process, no DDS)
# beside them.
# Each first runs the idempotent set-up (venv, pinned requirements, colcon build).
SHELL := /bin/bash
SCENARIO ?= default
MODE ?= lockstep
# ROS_DOMAIN_ID of `make run`: DOMAIN=<n>, else $$ROS_DOMAIN_ID, else the runner picks a free one
DOMAIN ?=
ENV := . tools/env.sh

.PHONY: all setup run sim teleop test test-fast lint results results-check bench bench-realtime clean

all: test

setup:
	@tools/setup.sh

# GNU make exits 2 for any failing recipe: the runner's own status (0 pass, 1 fail,
# 2 malformed, 3 stalled/died, 130/143 interrupted) is printed last and in make's
# "Error N" line; tools/run.sh returns it as its exit status.
# VIEWER=1: the live viewer (Foxglove app -> ws://localhost:8765; VIEWER_PORT=<n>)
VIEWER ?=
VIEWER_PORT ?=
run: setup
	@$(ENV) && python -m unicycle_bringup.run_cli --scenario $(SCENARIO) --mode $(MODE) \
	  $(if $(DOMAIN),--domain-id $(DOMAIN)) $(if $(RUNS_DIR),--runs-dir $(RUNS_DIR)) \
	  $(if $(filter-out 0,$(VIEWER)),--viewer) $(if $(VIEWER_PORT),--viewer-port $(VIEWER_PORT))

# one scenario in process, no DDS (same cores, same verdict block as `make run`);
# BAG=<dir> records it into a bag (rosbag2, MCAP)
BAG ?=
sim: setup
	@$(ENV) && python -m unicycle_sim.run --scenario $(SCENARIO) $(if $(BAG),--bag $(BAG))

teleop: setup
	@$(ENV) && python -m unicycle_bringup.teleop_cli --mode $(MODE) \
	  $(if $(filter 0,$(VIEWER)),--no-viewer) $(if $(VIEWER_PORT),--viewer-port $(VIEWER_PORT))

# chromium and ffmpeg (Debian), which the browser and MP4 tests drive, installed where missing
test: setup
	@tools/install-test-tools.sh
	@$(ENV) && tools/run-tests.sh

test-fast: setup
	@tools/install-test-tools.sh
	@$(ENV) && tools/run-tests.sh --fast

lint: setup
	@$(ENV) && tools/run-tests.sh --lint

# every documented number (README.md, docs/**/*.md): regenerate all generated blocks and
# check them fully; results-check is the fast check that `make test` runs as a test
results: setup
	@$(ENV) && python -m unicycle_experiments.results --write

results-check: setup
	@$(ENV) && python -m unicycle_experiments.results --check --fast

bench: setup
	@$(ENV) && python -m unicycle_bench.bench --out bench/results

# the realtime row of make bench alone (REALTIME_S: wall seconds, default 600)
REALTIME_S ?= 600
bench-realtime: setup
	@$(ENV) && python -m unicycle_bench.bench_realtime --out bench/results --realtime-s $(REALTIME_S)

clean:
	rm -rf build install log runs bench/results test-output .pytest_cache
	rm -rf .venv
