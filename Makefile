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

.PHONY: demo test test-python test-cpp test-sanitize install system-deps bench profile sdist wheel clean

demo: install
	$(VENV)/bin/qsscontrol run paper --out $(OUT)

test: install test-python test-cpp

system-deps:
	bash scripts/system-deps.sh

$(VENV)/.created: | system-deps
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	touch $@

# The build requirements live in the venv (pyproject.toml's [build-system] list plus CMake and
# Ninja), so that the package builds without pip's isolated environment.
$(VENV)/.build-deps: $(VENV)/.created Makefile
	$(PY) -m pip install -q cmake ninja "scikit-build-core>=1.0" "pybind11>=2.10" build
	touch $@

# Reinstalls only when a package source changed. Without build isolation the CMake build
# directory (build/<wheel tag>) sees the same paths every time, so the reinstall recompiles
# only the changed files and relinks.
$(VENV)/.installed: $(VENV)/.build-deps $(VENV)/.werror-$(WERROR) $(PACKAGE_SOURCES)
	$(PY) -m pip install -q --no-build-isolation \
		--config-settings=cmake.define.QSSCONTROL_WERROR=$(WERROR) ".[test]"
	touch $@

# Remembers the WERROR setting of the last install, so that changing it reinstalls.
$(VENV)/.werror-$(WERROR): $(VENV)/.created
	rm -f $(VENV)/.werror-*
	touch $@

install: system-deps $(VENV)/.installed

test-python: install
	$(PY) -m pytest -q tests

test-cpp: system-deps $(VENV)/.build-deps
	$(VENV_PATH) cmake -S . -B $(CPP_BUILD) -G Ninja -DQSSCONTROL_BUILD_PYTHON=OFF \
		-DCMAKE_BUILD_TYPE=Release -DQSSCONTROL_WERROR=$(WERROR)
	$(VENV_PATH) cmake --build $(CPP_BUILD) -j2
	cd $(CPP_BUILD) && $(VENV_PATH) ctest --output-on-failure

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
	rm -rf build $(VENV) out dist
