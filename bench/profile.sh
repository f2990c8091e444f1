#!/usr/bin/env bash
# Where the time of the paper's manoeuvre goes: `make profile` (or bench/profile.sh [PROGRAM]).
# perf when it is installed and allowed (self time per function, the top 25), else callgrind
# (instruction counts per function, about 50x slower). PROGRAM defaults to the C++ build's
# qsscontrol_paper; the run is the paper's 300 s manoeuvre, 50 times in one process (3 under callgrind).
set -euo pipefail
program=${1:-build/cpp/qsscontrol_paper}
out=${PROFILE_OUT:-build/profile}
mkdir -p "$out"
if [ ! -x "$program" ]; then echo "no $program: run make test-cpp first" >&2; exit 2; fi
if command -v perf >/dev/null && perf record -o /dev/null -q -- true 2>/dev/null; then
  perf record -q -o "$out/perf.data" -- "$program" --runs 50 >/dev/null
  perf report -i "$out/perf.data" --no-children --stdio --sort symbol --percent-limit 0.5 2>/dev/null |
    grep -E '^ +[0-9]' | head -25
  echo "(perf data in $out/perf.data: perf report -i $out/perf.data)"
elif command -v valgrind >/dev/null; then
  valgrind --tool=callgrind --callgrind-out-file="$out/callgrind.out" -q "$program" --runs 3 >/dev/null
  callgrind_annotate "$out/callgrind.out" 2>/dev/null | head -40
  echo "(callgrind data in $out/callgrind.out: callgrind_annotate $out/callgrind.out)"
else
  echo "neither perf nor valgrind is installed (apt-get install linux-perf or valgrind)" >&2
  exit 2
fi
