# meshlab_vis: `make demo` and `make test` set up everything they need.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
PIP    := $(PY) -m pip
# Debian packages the test suite needs: a virtual X server for the Qt viewer tests
# and the xcb libraries Qt's platform plugin loads; OSMesa for headless batch workers
# where EGL is missing (VTK_DEFAULT_OPENGL_WINDOW=vtkOSOpenGLRenderWindow).
SYS_PKGS := xvfb xauth libgl1 libegl1 libglx-mesa0 libgl1-mesa-dri libxcb-cursor0 \
            libxkbcommon-x11-0 libxcb-icccm4 libxcb-keysyms1 libxcb-shape0 \
            libxcb-render-util0 libxcb-image0 libxcb-xinerama0 libxcb-randr0 libdbus-1-3 \
            libfontconfig1 nodejs libosmesa6
# The Khronos glTF-Validator (npm), which the tests run on every GLB the project writes.
GLTF_VALIDATOR_VERSION := 2.0.0-dev.3.10
NPM_DIR := .npm
PYTEST_ARGS ?=

.PHONY: demo test venv test-venv compiled sysdeps gltf-validator bench clean fuzz

$(VENV)/.stamp-base: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q -e '.[viewer]'
	touch $@

$(VENV)/.stamp-test: $(VENV)/.stamp-base pyproject.toml
	$(PIP) install -q -e '.[test]'
	touch $@

# The compiled (numba) loops, once per install and after their sources change, on both
# cores: later processes load them from numba's on-disk cache.
NUMBA_SRCS := $(shell grep -rl --include=*.py njit meshlab_vis)
$(VENV)/.stamp-compiled: $(VENV)/.stamp-base $(NUMBA_SRCS)
	$(PY) -m meshlab_vis.commands.precompile
	touch $@

venv: $(VENV)/.stamp-base
test-venv: $(VENV)/.stamp-test
compiled: $(VENV)/.stamp-compiled

demo: venv compiled
	$(VENV)/bin/meshlab-vis demo

sysdeps:
	@missing=""; for p in $(SYS_PKGS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = "0" ]; then \
	    echo "installing system packages:$$missing"; \
	    DEBIAN_FRONTEND=noninteractive apt-get update -qq && \
	    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $$missing >/dev/null || exit 1; \
	  else \
	    echo "error: the tests need these system packages:$$missing"; \
	    echo "run as root:  apt-get install -y --no-install-recommends$$missing"; \
	    exit 1; \
	  fi; \
	fi

# Into a project-local folder (git-ignored); npm itself from Debian when node lacks it.
$(NPM_DIR)/node_modules/gltf-validator/package.json: | sysdeps
	@command -v npm >/dev/null || { \
	  if [ "$$(id -u)" = "0" ]; then DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends npm >/dev/null; \
	  else echo "error: the tests need npm: apt-get install -y npm"; exit 1; fi; }
	npm install --prefix $(NPM_DIR) --no-audit --no-fund --silent gltf-validator@$(GLTF_VALIDATOR_VERSION)

gltf-validator: $(NPM_DIR)/node_modules/gltf-validator/package.json

# The suite runs on every core (pytest-xdist; idle workers take tests from busy ones).
test: test-venv compiled sysdeps gltf-validator
	xvfb-run -a -s "-screen 0 1920x1080x24" $(PY) -m pytest -n auto --dist worksteal $(PYTEST_ARGS)

# Coverage-guided fuzzing of every reader (atheris), one after the other: FUZZ_RUNS inputs
# each, a finding being an unexpected exception or warning, a crash, an input over 10 s
# or over 2 GB. Corpora grow in out/fuzz/corpus/READER; findings land in out/fuzz/.
FUZZ_RUNS    ?= 1000000
FUZZ_READERS ?= obj mtl ply stl off gltf glb npz
fuzz: test-venv
	@mkdir -p out/fuzz
	@for r in $(FUZZ_READERS); do \
	  echo "fuzzing $$r: $(FUZZ_RUNS) runs"; \
	  $(PY) tests/fuzz/fuzz_readers.py $$r -runs=$(FUZZ_RUNS) -timeout=10 -rss_limit_mb=2048 \
	    -print_final_stats=1 -artifact_prefix=out/fuzz/$$r- out/fuzz/corpus/$$r > out/fuzz/$$r.log 2>&1; \
	  status=$$?; grep -E "^(Done|==[0-9]+== ERROR)|Test unit written" out/fuzz/$$r.log; \
	  [ $$status -eq 0 ] || { echo "finding: see out/fuzz/$$r.log"; exit 1; }; \
	done

bench: venv compiled
	$(PY) benchmarks/bench_pipeline.py

clean:
	rm -rf $(VENV) out .pytest_cache $(NPM_DIR)
