# The two entry points of the README: `make demo` (the paper's manoeuvre) and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
OUT ?= out/paper
CPP_BUILD := build/cpp
ASAN_BUILD := build/asan
# Warnings in the project's own sources are errors here (so CI, which runs `make test`, fails on
# a new one); `make test WERROR=OFF` relaxes it. A plain `pip install` of the package is lenient
# (the CMake option QSSCONTROL_WERROR defaults to OFF).
WERROR ?= ON
SANITIZE_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
VENV_PATH := PATH="$(abspath $(VENV))/bin:$$PATH"

# What the installed package is built from: a change to any of these reinstalls it (the folders
# are listed too, so that a deleted or renamed file also reinstalls).
PACKAGE_SOURCES := CMakeLists.txt pyproject.toml README.md LICENSE \
	$(shell find cpp bindings python scenarios -name __pycache__ -prune -o -not -name '*.pyc' -print 2>/dev/null)

.PHONY: demo docs mutations test test-python test-cpp test-sanitize test-latest lock install system-deps bench profile sdist wheel clean

demo: install
	@echo "==> running the paper's manoeuvre (out: $(OUT))"
	$(VENV)/bin/qsscontrol run paper --out $(OUT)

test: install test-python test-cpp

system-deps:
	@echo "==> Debian packages (scripts/system-deps.sh)"
	@bash scripts/system-deps.sh

# The environment comes from the committed lock (requirements/requirements-*.txt, written by `make lock`):
# requirements-build.txt holds the build tools, requirements-test.txt everything the venv has (build tools, the package's
# dependencies, its test and docs extras), each at one exact version, so that a venv made on any day
# is the same. LOCK=off takes the newest release of everything instead (`make test-latest`).
LOCK ?= on
# The package's CMake build folder; each venv has its own, since its cache records the venv's tools.
PACKAGE_BUILD_DIR ?= build/{wheel_tag}
PIP_INSTALL := $(PY) scripts/pip_progress.py $(VENV)/install.log --
ifeq ($(LOCK),on)
BUILD_REQUIREMENTS := -r requirements/requirements-build.txt
DEPENDENCY_REQUIREMENTS := -r requirements/requirements-test.txt
PACKAGE_INSTALL := --no-deps
else
BUILD_REQUIREMENTS := --upgrade -r requirements/requirements-build.in
DEPENDENCY_REQUIREMENTS := --upgrade --upgrade-strategy eager -r requirements/requirements-build.in
PACKAGE_INSTALL := --upgrade --upgrade-strategy eager
endif

$(VENV)/.created: | system-deps
	@echo "==> creating the virtual environment $(VENV)"
	$(PYTHON) -m venv $(VENV)
	touch $@

# The build requirements live in the venv (pyproject.toml's [build-system] list plus CMake and
# Ninja), so that the package builds without pip's isolated environment.
$(VENV)/.build-deps: $(VENV)/.created requirements/requirements-build.txt Makefile
	@echo "==> installing the build tools ($(if $(filter on,$(LOCK)),requirements/requirements-build.txt,newest releases))"
	$(PIP_INSTALL) $(BUILD_REQUIREMENTS)
	touch $@

$(VENV)/.dependencies: $(VENV)/.build-deps requirements/requirements-test.txt
	@echo "==> installing the dependencies ($(if $(filter on,$(LOCK)),requirements/requirements-test.txt,newest releases))"
	$(PIP_INSTALL) $(DEPENDENCY_REQUIREMENTS)
	touch $@

# Reinstalls only when a package source changed. Without build isolation the CMake build
# directory (build/<wheel tag>) sees the same paths every time, so the reinstall recompiles
# only the changed files and relinks. With the lock, the dependencies are all in place already
# (--no-deps); a dependency that pyproject.toml asks for and the lock lacks fails
# tests/test_environment.py.
$(VENV)/.installed: $(VENV)/.dependencies $(VENV)/.werror-$(WERROR) $(PACKAGE_SOURCES)
	@echo "==> building and installing qsscontrol (the first build compiles the C++ core: a few minutes)"
	$(PIP_INSTALL) $(PACKAGE_INSTALL) --no-build-isolation --config-settings=build-dir=$(PACKAGE_BUILD_DIR) \
		--config-settings=cmake.define.QSSCONTROL_WERROR=$(WERROR) ".[test,docs]"
	touch $@

# Remembers the WERROR setting of the last install, so that changing it reinstalls.
$(VENV)/.werror-$(WERROR): $(VENV)/.created
	rm -f $(VENV)/.werror-*
	touch $@

# Writes the lock anew from requirements/requirements-build.in and pyproject.toml (the newest releases that
# fit), with pip-tools in a venv of its own. Then `make test` in a fresh clone checks it.
LOCK_VENV := build/lock-venv
PIP_COMPILE := $(LOCK_VENV)/bin/pip-compile -q --upgrade --allow-unsafe --strip-extras \
	--no-emit-find-links --no-emit-index-url --no-emit-trusted-host
lock:
	@echo "==> pip-tools in $(LOCK_VENV)"
	rm -rf $(LOCK_VENV)
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install -q pip-tools
	@echo "==> requirements/requirements-build.txt"
	$(PIP_COMPILE) -o requirements/requirements-build.txt requirements/requirements-build.in
	@echo "==> requirements/requirements-test.txt"
	$(PIP_COMPILE) --extra test --extra docs -o requirements/requirements-test.txt requirements/requirements-build.in pyproject.toml

# The whole test command in a venv of its own that takes the newest release of everything (no
# lock): for the day the lock is refreshed. Not part of `make test`.
test-latest:
	$(MAKE) test VENV=.venv-latest LOCK=off CPP_BUILD=build/cpp-latest PACKAGE_BUILD_DIR="build/latest/{wheel_tag}"

install: system-deps $(VENV)/.installed

test-python: install
	@echo "==> pytest"
	$(PY) -m pytest -q tests

test-cpp: system-deps $(VENV)/.build-deps
	@echo "==> C++ build and ctest ($(CPP_BUILD))"
	$(VENV_PATH) cmake -S . -B $(CPP_BUILD) -G Ninja -DQSSCONTROL_BUILD_PYTHON=OFF \
		-DCMAKE_BUILD_TYPE=Release -DQSSCONTROL_WERROR=$(WERROR)
	$(VENV_PATH) cmake --build $(CPP_BUILD) -j2
	cd $(CPP_BUILD) && $(VENV_PATH) ctest --output-on-failure

# The documentation site (mkdocs.yml) in build/site; any warning (a broken link, a page left out
# of the navigation, a docstring that does not parse) is an error.
docs: install
	@echo "==> the documentation site (build/site)"
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict

# The C++ tests (GoogleTest executable and qsscontrol_paper --check) under AddressSanitizer and
# UndefinedBehaviorSanitizer, in their own build folder: -O1 -g1 (line numbers in the reports),
# assertions on (Eigen's bounds checks included); any report stops the run with an error.
test-sanitize: system-deps $(VENV)/.build-deps
	$(VENV_PATH) cmake -S . -B $(ASAN_BUILD) -G Ninja -DQSSCONTROL_BUILD_PYTHON=OFF \
		-DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
		-DCMAKE_CXX_FLAGS="$(SANITIZE_FLAGS)" \
		-DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DQSSCONTROL_WERROR=$(WERROR)
	$(VENV_PATH) cmake --build $(ASAN_BUILD) -j2 --target qsscontrol_tests qsscontrol_paper
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
		UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 $(VENV_PATH) ctest --output-on-failure

bench: install test-cpp
	$(PY) bench/bench_qss2.py
	$(PY) bench/bench_npsauv.py
	$(PY) bench/bench_paper.py
	@# Against qss-solver on this machine, when a qss-solver source tree is given (see the script).
	@if [ -n "$$QSS_SOLVER_SRC" ]; then PYTHON=$(abspath $(PY)) bash bench/bench_qss_solver.sh; \
	else echo "(QSS_SOLVER_SRC not set: the comparison with qss-solver, bench/bench_qss_solver.sh, skipped)"; fi

# Each mutation of scripts/mutations.py applied to a scratch clone of HEAD, the suite run against
# it; the table says which test catches each (about 20 minutes on 2 cores; not part of `make test`).
mutations: install
	$(PY) scripts/mutations.py

# Where the time goes in the paper's manoeuvre: perf (self time per function), else callgrind.
profile: test-cpp
	bash bench/profile.sh $(CPP_BUILD)/qsscontrol_paper

# An sdist of the committed files only (git archive of HEAD), and a wheel built from it, in dist/.
sdist: $(VENV)/.build-deps
	rm -rf build/sdist-src && mkdir -p build/sdist-src dist
	git archive --format=tar HEAD | tar -x -C build/sdist-src
	cd build/sdist-src && $(abspath $(PY)) -m build --sdist --no-isolation --outdir $(abspath dist)

wheel: $(VENV)/.build-deps
	$(PY) -m pip wheel -q --no-build-isolation --no-deps . -w dist/

clean:
	rm -rf build $(VENV) .venv-latest out dist
