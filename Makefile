# Two promises (README): `make run` sets everything up and runs the default case;
# `make test` sets everything up and passes the tests. Both work on a fresh machine.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
EIGEN_HEADER := /usr/include/eigen3/Eigen/Core
SUDO := $(shell [ "$$(id -u)" = "0" ] || echo sudo)
# The installed package is rebuilt whenever a source it is built from changes.
SOURCES := $(shell find cpp bindings python -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.py' -o -name '*.pyi' -o -name 'py.typed' \) 2>/dev/null) CMakeLists.txt pyproject.toml

.PHONY: all setup run test test-python test-cpp bench clean

all: test

$(EIGEN_HEADER):
	$(SUDO) apt-get update -qq
	$(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libeigen3-dev

$(VENV)/.tools: $(EIGEN_HEADER)
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "scikit-build-core>=0.10" "pybind11>=2.12" "numpy>=1.24" "pytest>=7" "scipy>=1.10" "mpmath>=1.3" "cmake>=3.18" ninja
	touch $@

# No build isolation: the build folder (build/python) persists, so rebuilds are incremental.
# With the optional extras (plots, progress bar, pandas/xarray): the tests exercise them.
$(VENV)/.installed: $(VENV)/.tools $(SOURCES)
	$(PIP) install -q --no-build-isolation ".[plot,progress,data]"
	touch $@

setup: $(VENV)/.installed

run: setup
	$(VENV)/bin/railvib run

test: test-python test-cpp

test-python: setup
	$(PY) -m pytest -q

test-cpp: $(EIGEN_HEADER) $(VENV)/.tools
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --preset cpp-tests > /dev/null
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --build --preset cpp-tests -j 2
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" ctest --preset cpp-tests

bench: setup
	$(PIP) install -q "disba>=0.6"
	for script in bench/bench_*.py; do $(PY) $$script || exit 1; done

clean:
	rm -rf build $(VENV)
