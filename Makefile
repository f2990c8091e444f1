# The two entry points of the README: `make demo` (the paper's manoeuvre) and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
OUT ?= out/paper
CPP_BUILD := build/cpp

.PHONY: demo test test-python test-cpp install system-deps bench clean

demo: install
	$(VENV)/bin/qsscontrol run paper --out $(OUT)

test: install test-python test-cpp

system-deps:
	bash scripts/system-deps.sh

$(VENV)/.created: | system-deps
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q cmake ninja "scikit-build-core>=0.10" "pybind11>=2.10"
	touch $@

# Always reinstalls, without build isolation: the build requirements live in the venv, so the
# CMake build directory under build/ sees the same paths every time and stays incremental.
install: system-deps $(VENV)/.created
	$(PY) -m pip install -q --no-build-isolation ".[test]"

test-python: install
	$(PY) -m pytest -q tests

test-cpp: system-deps $(VENV)/.created
	PATH="$(abspath $(VENV))/bin:$$PATH" cmake -S . -B $(CPP_BUILD) -G Ninja -DQSSCONTROL_BUILD_PYTHON=OFF -DCMAKE_BUILD_TYPE=Release
	PATH="$(abspath $(VENV))/bin:$$PATH" cmake --build $(CPP_BUILD) -j2
	cd $(CPP_BUILD) && PATH="$(abspath $(VENV))/bin:$$PATH" ctest --output-on-failure

bench: install test-cpp
	$(PY) bench/bench_qss2.py
	$(PY) bench/bench_npsauv.py
	$(PY) bench/bench_paper.py

clean:
	rm -rf build $(VENV) out
