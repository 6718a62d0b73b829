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
            libfontconfig1 libosmesa6
PYTEST_ARGS ?=

.PHONY: demo test venv test-venv compiled sysdeps bench clean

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

# The suite runs on every core (pytest-xdist; idle workers take tests from busy ones).
test: test-venv compiled sysdeps
	xvfb-run -a -s "-screen 0 1920x1080x24" $(PY) -m pytest -n auto --dist worksteal $(PYTEST_ARGS)

bench: venv compiled
	$(PY) benchmarks/bench_pipeline.py

clean:
	rm -rf $(VENV) out .pytest_cache
