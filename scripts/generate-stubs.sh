#!/usr/bin/env bash
# Regenerates python/qsscontrol/_core.pyi from the installed module (after `make install`).
# pybind11-stubgen goes into a scratch folder on PYTHONPATH, not into the venv, which holds
# exactly the lock (tests/test_environment.py).
set -euo pipefail
cd "$(dirname "$0")/.."
tools=$(mktemp -d)
out=$(mktemp -d)
trap 'rm -rf "$tools" "$out"' EXIT
.venv/bin/python -m pip install -q --target "$tools" pybind11-stubgen==3.0.0
(cd "$out" && PYTHONPATH="$tools" "$OLDPWD/.venv/bin/python" -m pybind11_stubgen qsscontrol._core -o "$out" >/dev/null)
cp "$out/qsscontrol/_core.pyi" python/qsscontrol/_core.pyi
