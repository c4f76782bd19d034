# Two commands on a fresh machine: `make demo` and `make test`. Both create .venv and install first.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
EXTRAS := dev,nao,docs,web
export MUJOCO_GL ?= egl
# Python keeps the bytecode it compiles for the demo and the suite: on a machine that sets PYTHONDONTWRITEBYTECODE
# every process compiles every module it imports again (`cpgdraw --help` 3.3 s against 1.2 s), and the suite
# starts dozens (test workers, CLI subprocesses, served robots, Dask workers); the install itself compiles nothing
KEEP_BYTECODE := PYTHONDONTWRITEBYTECODE=

.PHONY: setup demo test docs lint bench assets clean

setup: $(STAMP)

# what the machine lacks from Debian: Mesa's EGL (MuJoCo renders offscreen on the CPU) and a headless Chromium
# (the page's browser tests; Playwright drives the distribution's, never a download of its own)
SYSTEM_PACKAGES = $(if $(shell ldconfig -p 2>/dev/null | grep libEGL_mesa),,libegl1 libegl-mesa0 libgl1-mesa-dri) \
	$(if $(wildcard /usr/bin/chromium-headless-shell /usr/bin/chromium),,chromium-headless-shell)

$(STAMP): pyproject.toml
	@# apt installs while the Python packages do; each is waited for before the stamp. uv (from PyPI) installs
	@# them in 13 s where pip takes 54 s (from its cache alone first: 2 s against 4 s asking the index); pip is
	@# the fallback when uv cannot be had. The venv is made without
	@# pip (ensurepip is 6 s of a fresh clone's set-up): the interpreter's own pip fetches uv beside it
	@if [ -n "$(strip $(SYSTEM_PACKAGES))" ]; then \
		( (apt-get update -qq && apt-get install -y -qq $(SYSTEM_PACKAGES) >/dev/null) || \
		  echo "warning: could not install $(strip $(SYSTEM_PACKAGES)): rendering or the browser tests will fail" ) & \
	fi; \
	$(PY) -m venv --without-pip $(VENV) && \
	{ (PIP_ROOT_USER_ACTION=ignore $(PY) -m pip install -q --target $(VENV)/uv uv && \
	   ($(VENV)/uv/bin/uv pip install -q --offline --python $(BIN)/python -e ".[$(EXTRAS)]" 2>/dev/null || \
	    $(VENV)/uv/bin/uv pip install -q --python $(BIN)/python -e ".[$(EXTRAS)]")) || \
	  ($(BIN)/python -m ensurepip >/dev/null && $(BIN)/python -m pip install -q -e ".[$(EXTRAS)]"); }; \
	status=$$?; wait; exit $$status
	@touch $(STAMP)

demo: setup
	$(KEEP_BYTECODE) $(BIN)/cpgdraw demo --out runs/demo

test: setup
	$(BIN)/ruff check .
	@# the pages and the API reference from the docstrings (a broken link or reference fails the build), built
	@# beside the suite; the suite on both cores, an idle worker taking tests from the busy one (a file's module
	@# fixtures, such as a served NAO, may then start once per worker: 2 min 18 s against loadfile's 2 min 37 s)
	@$(KEEP_BYTECODE) NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet & docs=$$!; \
	$(KEEP_BYTECODE) $(BIN)/python -m pytest -n auto --dist worksteal; tests=$$?; \
	wait $$docs || { echo "mkdocs build --strict failed"; exit 1; }; exit $$tests

docs: setup
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

bench: setup
	$(BIN)/python benchmarks/bench_env.py

assets: setup
	@# the only way the shipped data changes: each file's recorded command, rerun (hours on 2 cores)
	$(BIN)/python benchmarks/regenerate_assets.py

clean:
	rm -rf $(VENV) runs .pytest_cache site
