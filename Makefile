# The two commands: `make run` (the default scenario in lockstep, recorded) and `make test`.
# Each first runs the idempotent set-up (venv, pinned requirements, colcon build).
SHELL := /bin/bash
SCENARIO ?= default
MODE ?= lockstep
ENV := . tools/env.sh

.PHONY: all setup run test bench clean

all: test

setup:
	@tools/setup.sh

run: setup
	@$(ENV) && python -m unicycle_bringup.run_cli --scenario $(SCENARIO) --mode $(MODE)

test: setup
	@$(ENV) && tools/run-tests.sh

bench: setup
	@$(ENV) && python -m unicycle_bringup.bench --out bench/results

clean:
	rm -rf build install log runs bench/results test-output .pytest_cache
	rm -rf .venv
