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

# Every pip install takes the pinned versions of constraints.txt.
CONSTRAINTS := -c constraints.txt
# The engine is compiled for this machine's CPU (-march=native: its vector instructions and
# FMA): 1.1x faster predictions, 1.3x faster G(kappa, omega) here (bench/bench_speed.py). Such
# a build runs only on CPUs with the same instructions: `make setup NATIVE=OFF` (after `make
# clean`) builds a portable one, as a plain `pip install .` does.
NATIVE ?= ON
NATIVE_BUILD := -Ccmake.define.RAILVIB_NATIVE=$(NATIVE)
EXTRAS := test,plot,progress,data

.PHONY: all setup run test test-python test-cpp test-quick test-floor dev bench clean

all: test

$(EIGEN_HEADER):
	$(SUDO) apt-get update -qq
	$(SUDO) DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libeigen3-dev

# The build tools (the build runs without isolation, in this environment).
$(VENV)/.tools: $(EIGEN_HEADER) constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q $(CONSTRAINTS) --upgrade pip
	$(PIP) install -q $(CONSTRAINTS) scikit-build-core pybind11 numpy cmake ninja
	touch $@

# No build isolation: the build folder (build/python) persists, so rebuilds are incremental.
# The test extra holds everything the tests import, the optional extras included.
$(VENV)/.installed: $(VENV)/.tools $(SOURCES) constraints.txt
	$(PIP) install -q $(CONSTRAINTS) --no-build-isolation $(NATIVE_BUILD) ".[$(EXTRAS)]"
	rm -f $(VENV)/.editable
	touch $@

setup: $(VENV)/.installed

run: setup
	$(VENV)/bin/railvib run

test: test-python test-cpp

test-python: setup
	$(PY) -m pytest -q

# The development loop: an editable install that rebuilds the engine on import when a C++
# source changed (scikit-build-core's editable.rebuild), then `make test-quick` (the suite
# without the slow end-to-end runs; a few seconds to a minute). `make test` reinstalls the
# package normally and runs everything.
# (Its own stamp, .editable: setup's stamp goes, so that the next `make setup` or `make test`
# installs the package normally again.)
dev: $(VENV)/.tools
	$(PIP) install -q $(CONSTRAINTS) --no-build-isolation $(NATIVE_BUILD) -Ceditable.rebuild=true -Ceditable.verbose=false -e ".[$(EXTRAS)]"
	rm -f $(VENV)/.installed
	touch $(VENV)/.editable

test-quick: $(VENV)/.tools
	@[ -f $(VENV)/.installed ] || [ -f $(VENV)/.editable ] || $(MAKE) --no-print-directory dev
	$(PY) -m pytest -q -m "not slow"

test-cpp: $(EIGEN_HEADER) $(VENV)/.tools
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --preset cpp-tests -DRAILVIB_NATIVE=$(NATIVE) > /dev/null
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --build --preset cpp-tests -j 2
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" ctest --preset cpp-tests
	$(MAKE) --no-print-directory test-embed

# The engine as another project sees it: installed (headers, railvib::railvib, package files)
# into a fresh prefix, then examples/cpp configured against that prefix alone, built and run.
# A fresh prefix each time, so a header that was removed from the source cannot linger there.
.PHONY: test-embed
test-embed: $(EIGEN_HEADER) $(VENV)/.tools
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake -S . -B build/install-check -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF > /dev/null
	rm -rf build/install-prefix
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --install build/install-check --prefix "$(CURDIR)/build/install-prefix" > /dev/null
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake -S examples/cpp -B build/example-cpp -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_PREFIX_PATH="$(CURDIR)/build/install-prefix" > /dev/null
	PATH="$(CURDIR)/$(VENV)/bin:$$PATH" cmake --build build/example-cpp -j 2
	build/example-cpp/surface_compliance

# The declared floors, tested: the package built and the quick suite run with numpy at the
# oldest version pyproject.toml accepts (everything else as pinned). Python's floor (3.11) is
# the interpreter CI runs.
NUMPY_FLOOR := $(shell sed -n 's/.*"numpy>=\([0-9.]*\)".*/\1/p' pyproject.toml | head -n 1)
FLOOR_VENV := .venv-floor
test-floor: $(EIGEN_HEADER) constraints.txt
	[ -x $(FLOOR_VENV)/bin/python ] || $(PYTHON) -m venv $(FLOOR_VENV)
	sed 's/^numpy==.*/numpy==$(NUMPY_FLOOR).*/' constraints.txt > $(FLOOR_VENV)/constraints.txt
	$(FLOOR_VENV)/bin/python -m pip install -q -c $(FLOOR_VENV)/constraints.txt --upgrade pip
	$(FLOOR_VENV)/bin/python -m pip install -q -c $(FLOOR_VENV)/constraints.txt scikit-build-core pybind11 numpy cmake ninja
	$(FLOOR_VENV)/bin/python -m pip install -q -c $(FLOOR_VENV)/constraints.txt --no-build-isolation \
	  $(NATIVE_BUILD) -Cbuild-dir=build/python-floor ".[$(EXTRAS)]"
	$(FLOOR_VENV)/bin/python -c "import numpy; print('numpy', numpy.__version__)"
	$(FLOOR_VENV)/bin/python -m pytest -q -m "not slow" -p no:cacheprovider

bench: setup
	for script in bench/bench_*.py; do $(PY) $$script || exit 1; done

clean:
	rm -rf build $(VENV) $(FLOOR_VENV)
