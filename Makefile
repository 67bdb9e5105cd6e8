# wheel_rail_adhesion: one venv in .venv/, created and filled on demand.
#
#   make demo    create .venv/ if needed, install runtime deps + packages, run the demo
#   make test    create .venv/ if needed, install dev deps + packages, ruff, then pytest
#   make bench   run every benchmarks/bench_*.py with the venv python (fails on any miss)
#   make bench-check  the quick, drift-proof subset of the benchmarks (CI runs it)
#   make lint    ruff check (and show what ruff format would change)
#   make clean   remove build and test artefacts and out/ (make distclean also .venv/)
#
# The packages: wheel_rail_adhesion (pip, editable) and its interface package
# wheel_rail_adhesion_msgs (built with CMake into .venv). Installs are guarded by stamp files
# in .venv/ that depend on the requirements files and the packages' files, so a second run
# installs nothing when nothing changed.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
RUFF := $(VENV)/bin/ruff

RUNTIME_STAMP := $(VENV)/.stamp-runtime
DEV_STAMP := $(VENV)/.stamp-dev
MSGS_STAMP := $(VENV)/.stamp-msgs
PACKAGE_FILES := setup.py setup.cfg package.xml

# The interface package, built with CMake from the ros-jazzy-* wheels of requirements.txt and
# installed into the venv itself, where `import wheel_rail_adhesion_msgs` and rclpy find it
# with no environment set-up (the generated libraries land in .venv/lib, which the wheels'
# bootstrapper puts on LD_LIBRARY_PATH). Rebuilt when its files or requirements.txt change
# (not for a change of the Python package's metadata: the runtime stamp is order-only).
MSGS := interfaces/wheel_rail_adhesion_msgs
MSGS_FILES := $(MSGS)/CMakeLists.txt $(MSGS)/package.xml $(wildcard $(MSGS)/msg/*.msg)
MSGS_BUILD := $(VENV)/build/wheel_rail_adhesion_msgs

# What `make demo` runs: the estimator replayed over a bundled recording.
DEMO_ARGS ?= replay bags/rig_dry_to_wet_160kmh --out out/demo
PYTEST_ARGS ?=
LINT_PATHS := wheel_rail_adhesion test setup.py launch $(wildcard benchmarks)

# pip prints "WARNING: Location '...' is ignored: ..." for every configured index that does
# not hold a package, and a line per dependency already installed; drop those lines but keep
# pip's exit status (pipefail; grep's status 1 only means every line was dropped).
PIP_FILTER := { grep -v -E "^(WARNING: Location '.*' is ignored|Requirement already satisfied: )" \
  || [ $$? -eq 1 ]; }
PIP_INSTALL := $(PIP) install --progress-bar off

# Keep ROS 2 traffic of tests and demos on this machine, on one RMW, in a domain of its
# own (override ROS_DOMAIN_ID to pick one). rclpy from the venv needs no other setup.
export RMW_IMPLEMENTATION ?= rmw_fastrtps_cpp
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
ifndef ROS_DOMAIN_ID
ROS_DOMAIN_ID := $(shell echo $$(( RANDOM % 100 + 1 )))
endif
export ROS_DOMAIN_ID

.PHONY: help venv install install-dev demo test bench bench-check lint clean distclean

help:
	@sed -n '3,9s/^# //p' Makefile

$(PY):
	$(PYTHON) -m venv $(VENV)

$(RUNTIME_STAMP): requirements.txt $(PACKAGE_FILES) | $(PY)
	$(PIP_INSTALL) -r requirements.txt 2>&1 | $(PIP_FILTER)
	$(PIP_INSTALL) -e . 2>&1 | $(PIP_FILTER)
	touch $@

$(DEV_STAMP): requirements-dev.txt $(RUNTIME_STAMP)
	$(PIP_INSTALL) -r requirements-dev.txt 2>&1 | $(PIP_FILTER)
	touch $@

# CMake finds ament and the message packages through AMENT_PREFIX_PATH and CMAKE_PREFIX_PATH
# (the venv: the wheels install their share/ there) and must run the venv's Python (the
# rosidl generators are modules of the venv). The CMakeLists itself carries the one fix the
# wheels need there (their Python include directories). Output goes to build.log beside the
# build; its tail is shown when a step fails.
$(MSGS_STAMP): $(MSGS_FILES) requirements.txt | $(RUNTIME_STAMP)
	@echo "building $(MSGS) into $(VENV) (log: $(MSGS_BUILD)/build.log)"
	@mkdir -p $(MSGS_BUILD)
	@export AMENT_PREFIX_PATH="$(abspath $(VENV))" CMAKE_PREFIX_PATH="$(abspath $(VENV))" \
	  PATH="$(abspath $(VENV))/bin:$$PATH"; \
	{ cmake -S $(MSGS) -B $(MSGS_BUILD) -DCMAKE_INSTALL_PREFIX="$(abspath $(VENV))" \
	    -DPython3_EXECUTABLE="$(abspath $(PY))" -DBUILD_TESTING=OFF \
	  && cmake --build $(MSGS_BUILD) -j 2 && cmake --install $(MSGS_BUILD); } \
	  > $(MSGS_BUILD)/build.log 2>&1 \
	  || { tail -n 30 $(MSGS_BUILD)/build.log >&2; exit 1; }
	touch $@

venv: $(PY)
install: $(RUNTIME_STAMP) $(MSGS_STAMP)
install-dev: $(DEV_STAMP) $(MSGS_STAMP)

demo: $(RUNTIME_STAMP) $(MSGS_STAMP)
	$(VENV)/bin/wheel-rail-adhesion $(DEMO_ARGS)
	$(VENV)/bin/wheel-rail-adhesion curves --case review-200 --out out/demo/case_study

test: $(DEV_STAMP) $(MSGS_STAMP)
	$(RUFF) check $(LINT_PATHS)
	$(RUFF) format --check $(LINT_PATHS)
	$(PY) -m mypy
	$(PY) -m pytest -q -m "not loop_acceptance" $(PYTEST_ARGS) || { rc=$$?; \
	  if [ $$rc -eq 5 ]; then echo "make test: pytest collected no tests" >&2; fi; \
	  exit $$rc; }

# make acceptance-loop: issue 13's acceptance (analyze on long simulated recordings with
# several effects, a late channel, a surface change; --auto-effects), minutes per case, so
# not part of make test; exits non-zero while a target is missed.
.PHONY: acceptance-loop
acceptance-loop: $(DEV_STAMP)
	$(PY) -m pytest -q -m loop_acceptance test/analysis

bench: $(DEV_STAMP)
	@shopt -s nullglob; benches=(benchmarks/bench_*.py); \
	if [ $${#benches[@]} -eq 0 ]; then echo "make bench: no benchmarks/bench_*.py" >&2; exit 1; fi; \
	failed=(); \
	for bench in "$${benches[@]}"; do \
	  echo "== $$bench"; \
	  $(PY) "$$bench" || failed+=("$$bench"); \
	done; \
	if [ $${#failed[@]} -ne 0 ]; then echo "make bench: failed: $${failed[*]}" >&2; exit 1; fi; \
	echo "make bench: $${#benches[@]} benchmark(s) passed"

# What CI runs after the tests: side-by-side ratios and delivery, which the VM's drift and
# a busy machine cannot flip (the absolute targets are make bench's).
BENCH_CHECKS := "bench_messages.py --rounds 15" "bench_estimator.py --check" \
  "bench_node.py --parts node --seconds 6 --check"
bench-check: $(DEV_STAMP)
	@passed=0; failed=0; \
	for check in $(BENCH_CHECKS); do \
	  echo "== benchmarks/$$check"; \
	  if $(PY) benchmarks/$$check; then passed=$$((passed + 1)); else failed=$$((failed + 1)); fi; \
	done; \
	echo "bench-check: $$passed passed, $$failed failed"; \
	[ $$failed -eq 0 ]

lint: $(DEV_STAMP)
	$(RUFF) check $(LINT_PATHS)
	$(RUFF) format --diff $(LINT_PATHS) || echo "make lint: ruff format would reformat the files above"

clean:
	rm -rf build install log out .pytest_cache .ruff_cache *.egg-info
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)

# make evaluate: the scenario matrix of simulated rig tests through the default estimator
# (issues 12 and 18; ~110 runs, tens of minutes on 2 cores) into out/evaluate: matrix.csv,
# matrix.md, summary.md, matrix.png; simulations cached in out/evaluate/simulations.
# Narrow it with EVALUATE_ARGS, e.g. EVALUATE_ARGS="--part tune --subset small".
EVALUATE_ARGS ?= --part all --subset full --workers 2
.PHONY: evaluate
evaluate: $(RUNTIME_STAMP)
	$(VENV)/bin/wheel-rail-adhesion evaluate --out out/evaluate $(EVALUATE_ARGS) --no-progress

# make evaluate-twins: the same with each run's information floor (--twins: the error no
# estimator can avoid on the run or a surface its readings cannot tell from it; runs
# without effects, ~4 min on 2 cores with the simulations cached) into out/evaluate-twins.
.PHONY: evaluate-twins
evaluate-twins: $(RUNTIME_STAMP)
	$(VENV)/bin/wheel-rail-adhesion evaluate --out out/evaluate-twins \
	  --cache out/evaluate/simulations $(EVALUATE_ARGS) --twins --no-progress

# make wsp-demo: issue 16's closed-loop wheel-slide-protection demo (3 scenarios x 3
# controllers, a few minutes) into out/wsp_demo: controllers.json and controllers.png, the
# table and the acceptance check printed; exit status 1 when the acceptance is missed.
.PHONY: wsp-demo
wsp-demo: $(RUNTIME_STAMP) $(MSGS_STAMP)
	$(VENV)/bin/wheel-rail-adhesion wsp-demo --out out/wsp_demo
