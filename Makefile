# leg_controller: the two commands of the README are `make demo` and `make test`; both
# bootstrap the venv first (tools/bootstrap.sh, a no-op when it is up to date).

SHELL := /bin/bash
.DEFAULT_GOAL := help

REPO := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
VENV ?= $(REPO)/.venv
PY := $(VENV)/bin/python
BUILD := $(REPO)/build

# rclpy.init() fails without HOME or a writable ROS_LOG_DIR; tests and the demo stay on
# this machine unless the caller says otherwise.
export HOME ?= $(BUILD)/home
export ROS_LOG_DIR ?= $(BUILD)/ros_log
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export VENV

PYTEST_ARGS ?=
# pytest-xdist workers of `make test` and `make test-fast` (tools/test_tiers.sh)
TEST_WORKERS ?= 2
export TEST_WORKERS

# The main job: six leg processes walk 20 s (lockstep, default config) with the recorder,
# then the gait plot of the recorded bag. `make demo DEMO_ARGS='--mode realtime'` varies it.
DEMO_BAG ?= $(BUILD)/demo/run_$(shell date +%Y%m%d_%H%M%S)
DEMO_ARGS ?=
DEMO_CMD = $(VENV)/bin/hexapod run --params $(REPO)/config/stick_insect.yaml --duration 20 \
	--out $(DEMO_BAG) $(DEMO_ARGS) && \
	$(VENV)/bin/hexapod plot $(DEMO_BAG) --after 2 -o $(DEMO_BAG)/step_pattern.png && \
	echo "gait plot: $(DEMO_BAG)/step_pattern.png"

.PHONY: help bootstrap test test-fast demo bench lint constraints clean distclean

help:
	@echo 'make demo       run the main job (bootstraps first)'
	@echo 'make test       run the whole test suite, every tier (bootstraps first; CI runs it)'
	@echo 'make test-fast  only the unit and node tiers: pure core and in-process nodes'
	@echo 'make bootstrap  create/update .venv (ROS 2 Jazzy wheels, coordinator_msgs, leg_controller)'
	@echo 'make bench      run every bench/bench_*.py, JSON results in build/bench/'
	@echo 'make lint       flake8 + pep257 + copyright + mypy tests only'
	@echo 'make constraints  re-resolve requirements/constraints.txt in a scratch venv'
	@echo 'make clean      remove build/ (keeps .venv); make distclean also removes .venv'

bootstrap:
	@$(REPO)/tools/bootstrap.sh

# Every tier (pytest markers, pytest.ini) in one run on TEST_WORKERS xdist workers, the
# graph and slow tests first; PYTEST_ARGS replaces that by one plain pytest run.
test: bootstrap
	@mkdir -p $(HOME) $(ROS_LOG_DIR)
	$(REPO)/tools/test_tiers.sh all $(PYTEST_ARGS)

test-fast: bootstrap
	@mkdir -p $(HOME) $(ROS_LOG_DIR)
	$(REPO)/tools/test_tiers.sh fast $(PYTEST_ARGS)

demo: bootstrap
	@mkdir -p $(HOME) $(ROS_LOG_DIR)
	cd $(REPO) && $(DEMO_CMD)

# bench/bench_graph.py is the deprecated wrapper of bench_{pingpong,lockstep,realtime,micro}.py
# (removed after 0.2.0); make bench runs those four, not the wrapper.
BENCH_SKIP := bench/bench_graph.py

bench: bootstrap
	@mkdir -p $(HOME) $(ROS_LOG_DIR) $(BUILD)/bench
	@cd $(REPO) && shopt -s nullglob && files=(bench/bench_*.py) && \
	if [ $${#files[@]} -eq 0 ]; then echo 'bench: no bench/bench_*.py yet'; exit 0; fi && \
	status=0 && for f in "$${files[@]}"; do \
	  if [ "$$f" = $(BENCH_SKIP) ]; then continue; fi; \
	  name=$$(basename $$f .py); out=$(BUILD)/bench/$$name.json; \
	  echo "== $$f -> $$out"; \
	  if $(PY) $$f > $$out.tmp; then mv $$out.tmp $$out; cat $$out; echo; \
	  else echo "bench: $$f failed" >&2; rm -f $$out.tmp; status=1; fi; \
	done; exit $$status

lint: bootstrap
	cd $(REPO) && $(PY) -m pytest test/test_lint.py test/test_mypy.py $(PYTEST_ARGS)

constraints:
	$(REPO)/tools/freeze_constraints.sh

clean:
	rm -rf $(BUILD)

distclean: clean
	rm -rf $(VENV)
