# Ontogeny: `make demo` (the main job) and `make test` (every test). Run `make help` for the rest.
#
# Everything Python lives in .venv (made by `make setup` from the machine's python3, pinned
# versions from pyproject.toml). C builds against the MuJoCo the mujoco wheel ships; its
# paths are read from the venv, never hard-coded.

PYTHON  ?= python3
VENV    := .venv
PY      := $(VENV)/bin/python
BUILD   := build
CC      ?= cc
CFLAGS  ?= -O2 -g
WARN    := -std=c99 -Wall -Wextra -Werror -pedantic
STAMP   := $(VENV)/.ontogeny-installed

# Read lazily (=), after setup has made the venv.
MJ_CFLAGS = $(shell $(PY) -m ontogeny.core.mujoco_build --cflags)
MJ_LIBS   = $(shell $(PY) -m ontogeny.core.mujoco_build --libs)
MODEL     := hierarchies/models/humanoid27.xml

.PHONY: help setup system-packages lib demo test test-c test-py test-docs docs bench-rollout bench-controller harness bench-harness clean

help:
	@echo "make demo   set up, then run the main job and say what it did"
	@echo "make test   every test: the C tests, pytest, then the docs site built --strict"
	@echo "make docs   the documentation site (MkDocs) into site/; open site/index.html"
	@echo "make lib    hierarchies/libontogeny.so, the C runtime the trainer calls (make setup builds it too)"
	@echo "make setup  .venv with pinned dependencies (idempotent; other targets call it)"
	@echo "make bench-rollout   C episodes vs plain mj_step vs a Python loop"
	@echo "make bench-controller   generated C vs the interpreter vs neat-python, control steps/s"
	@echo "make harness RUN=run-folder-or-controller.json [ARGS='--realtime --duration 5']   the C harness"
	@echo "make bench-harness [RUN=...]   harness steps/s with the controller in the loop vs plain mj_step"
	@echo "make clean  remove build/ and the runtime library (keeps .venv)"

setup: $(STAMP) system-packages

# Debian packages for the harness's viewer (GLFW, Xvfb for its test), headless rendering
# (EGL or OSMesa through Mesa), the report's network drawing (Graphviz) and the harness's second
# engine (Bullet: libbullet-dev, double precision included), installed only where this can be done (root, apt-get) and only
# what is missing; it never fails setup: the headless harness builds and runs without them.
SYS_PKGS := libglfw3-dev xvfb xauth libgl1-mesa-dri libglx-mesa0 libegl1 libegl-mesa0 libosmesa6 graphviz libbullet-dev pkg-config
system-packages:
	@if command -v apt-get >/dev/null 2>&1 && command -v dpkg >/dev/null 2>&1 && [ "$$(id -u)" = 0 ]; then \
	  missing=""; for p in $(SYS_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	  if [ -n "$$missing" ]; then \
	    echo "setup: installing$$missing (harness viewer, headless rendering, Bullet)"; \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing >/dev/null 2>&1 || \
	    { apt-get update -q >/dev/null 2>&1 && \
	      DEBIAN_FRONTEND=noninteractive apt-get install -y -q $$missing >/dev/null 2>&1; } || \
	    echo "setup: could not install$$missing; the viewer or rendering tests will say what is missing"; \
	  fi; \
	fi

# pip install -e builds the C runtime in place (setup.py), so setup alone leaves the trainer working.
$(STAMP): pyproject.toml setup.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check --upgrade "pip>=23"
	$(PY) -m pip install --quiet --disable-pip-version-check -e ".[dev,ray]"
	@touch $@
	@echo "setup: .venv ready ($$($(PY) -c 'import mujoco,casadi,neat;print("mujoco",mujoco.__version__,"casadi",casadi.__version__)'))"

# The C runtime, as the shared library the Python binding loads (no compile at import time),
# beside the package's sources, where `pip install -e .` (make setup) also builds it. One recipe
# with its flags (-ffp-contract=off: C and Python agree to the last bit) for make, setup and
# pip: hierarchies/core/mujoco_build.py's build_runtime. Rebuilt when a runtime_c source changes.
RT_SRC  := $(wildcard runtime_c/*.c)
RT_HDR  := $(wildcard runtime_c/*.h)
RT_LIB  := hierarchies/libontogeny.so

$(RT_LIB): $(RT_SRC) $(RT_HDR) hierarchies/core/mujoco_build.py | $(STAMP)
	CC="$(CC)" CFLAGS="$(CFLAGS)" $(PY) -m ontogeny.core.mujoco_build --runtime runtime_c $@

lib: $(RT_LIB)

$(BUILD)/tests/test_model_c: tests/c/test_model_c.c $(STAMP)
	@mkdir -p $(dir $@)
	$(CC) $(WARN) $(CFLAGS) $(MJ_CFLAGS) $< -o $@ $(MJ_LIBS) -lm

test-c: $(BUILD)/tests/test_model_c
	$(BUILD)/tests/test_model_c $(MODEL)

test-py: setup lib
	$(PY) -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder

# The documentation site: docs/ (mkdocs.yml; the spec and generated-C reference pages are made at
# build time by docs/hooks/ from the code). --strict: a broken link or a missing page fails.
# NO_MKDOCS_2_WARNING: mkdocs-material's end-of-life banner, printed on every build, says nothing about ours.
MKDOCS := NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs
docs: setup
	$(MKDOCS) build --strict --site-dir site

test-docs: setup
	$(MKDOCS) build --strict --site-dir $(BUILD)/site

test: test-c test-py test-docs

demo: setup lib
	$(VENV)/bin/ontogeny demo

bench-rollout: setup lib
	$(VENV)/bin/ontogeny bench rollout

# The generated controller (ontogeny codegen) against runtime_c's interpreter and neat-python;
# compiles its own C in a temporary folder, needs no build/ library.
bench-controller: setup
	$(VENV)/bin/ontogeny bench controller

# The harness (sim_harness/): generates RUN's controller C, builds it against MuJoCo with
# runtime_c's adapter and objectives into build/harness/, and runs it; ARGS go to the harness.
RUN ?= hierarchies/trained/standing/controller.json
harness: setup
	$(VENV)/bin/ontogeny harness $(RUN) $(ARGS)

# The harness as fast as possible against plain mj_step on the same torques (target >= 0.95);
# without the shipped standing controller, on tests/c/gen_trained_controller.json.
bench-harness: setup
	$(VENV)/bin/ontogeny bench harness $(if $(wildcard $(RUN)),--controller $(RUN))

clean:
	rm -rf $(BUILD) $(RT_LIB) site
