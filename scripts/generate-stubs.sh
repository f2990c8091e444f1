#!/usr/bin/env bash
# Regenerates python/qsscontrol/_core.pyi from the installed module (after `make install`).
set -euo pipefail
cd "$(dirname "$0")/.."
.venv/bin/python -m pip install -q pybind11-stubgen
out=$(mktemp -d)
(cd "$out" && "$OLDPWD/.venv/bin/pybind11-stubgen" qsscontrol._core -o "$out" >/dev/null)
cp "$out/qsscontrol/_core.pyi" python/qsscontrol/_core.pyi
rm -rf "$out"
