#!/usr/bin/env bash
# Benchmark (not a test): our QSS2 engine against qss-solver's (CIFASIS) on the same machine,
# Lotka-Volterra der(x1) = 0.1 x1 - 0.1 x1 x2, der(x2) = 0.1 x1 x2 - 0.1 x2, x(0) = (0.5, 0.5),
# 30,000 s, dQrel 1e-5, dQmin 1e-6.
#
#   QSS_SOLVER_SRC=/path/to/qss-solver bash bench/bench_qss_solver.sh   [ROUNDS=5] [PYTHON=...]
#
# QSS_SOLVER_SRC is an exported qss-solver source tree (the folder holding src/engine); nothing
# is downloaded. Needs gcc, gfortran, cmake, make and the dev packages of gsl, libconfig, scotch,
# metis, lapack and suitesparse (KLU) (Debian: libgsl-dev libconfig-dev gfortran libscotch-dev
# libmetis-dev liblapack-dev libsuitesparse-dev). Everything is built in a temporary folder:
#  - the engine with its own Makefile, MODE=Release (its -O2), with its bundled CVODE/IDA 2.9;
#  - the model from its compiler's checked-in output for this system
#    (src/mmoc/tests/system/gt_data/lotka_volterra), edited by sed because that output is for
#    QSS3 and its time derivatives are all zero: 3 coefficients per state (QSS2), the
#    symbolic first time derivative of each right-hand side (what the compiler emits with
#    symdiff), the third-order lines removed. One copy keeps sampled output at t = 30,000 only
#    (for the final state); the timed copy has no outputs, so no per-step logging, like our
#    run with one sample time.
# Rounds alternate ours, theirs (fresh processes) since this VM's speed swings from minute to
# minute. Figures: qss-solver's own "Simulation time" (thread CPU time of its event loop) and
# "Simulation transitions"; ours the thread CPU time around simulate() and the core's wall clock,
# per requantisation. Prints medians, the ratio ours / theirs and both final states against
# scipy's DOP853 at rtol 1e-12.
set -euo pipefail

fail() { echo "bench_qss_solver.sh: $*" >&2; exit 1; }

[ -n "${QSS_SOLVER_SRC:-}" ] || fail "set QSS_SOLVER_SRC to an exported qss-solver source tree (the folder holding src/engine)"
SRC=$(cd "$QSS_SOLVER_SRC" 2> /dev/null && pwd) || fail "QSS_SOLVER_SRC=$QSS_SOLVER_SRC is not a folder"
GT="$SRC/src/mmoc/tests/system/gt_data/lotka_volterra"
[ -f "$SRC/src/engine/Makefile" ] || fail "$SRC/src/engine/Makefile not found: not a qss-solver source tree"
[ -f "$GT/lotka_volterra.c" ] && [ -f "$GT/lotka_volterra.h" ] || fail "$GT/lotka_volterra.{c,h} not found"
for tool in gcc gfortran cmake make; do
  command -v "$tool" > /dev/null || fail "$tool not found (see the header for the packages needed)"
done
REPO=$(cd "$(dirname "$0")/.." && pwd)
PYTHON=${PYTHON:-$REPO/.venv/bin/python}
[ -x "$PYTHON" ] || fail "$PYTHON not found: run 'make install' first or set PYTHON"
ROUNDS=${ROUNDS:-5}

WORK=$(mktemp -d /tmp/qss-solver-bench.XXXXXX)
echo "building qss-solver's engine in $WORK (log: $WORK/build.log)"
cp -r "$SRC/src/engine" "$WORK/engine"
ENGINE="$WORK/engine"
# CVODE/IDA 2.9 declare a CMake minimum older than today's CMake accepts.
(cd "$ENGINE" && CMAKE_POLICY_VERSION_MINIMUM=3.5 make MODE=Release cvode ida qss time-step) \
  > "$WORK/build.log" 2>&1 || fail "engine build failed, see $WORK/build.log"

# The QSS2 model: sed on the compiler's QSS3 output (see the header).
D1='(1.000000e-01*_x(1,1)-1.000000e-01*(_x(1,1)*_x(2,0)+_x(1,0)*_x(2,1)))/2'
D2='(1.000000e-01*(_x(1,1)*_x(2,0)+_x(1,0)*_x(2,1))-1.000000e-01*_x(2,1))/2'
mkdir -p "$WORK/end" "$WORK/timed"
sed -e 's/((d1-1))\*4 + coeff/((d1-1))*3 + coeff/' "$GT/lotka_volterra.h" > "$WORK/end/lotka_volterra.h"
sed -e 's/settings->method = 6;/settings->method = 3;/' \
    -e "s#_der_x(1,1) = (0)/2;#_der_x(1,1) = $D1;#" -e "s#_der_x(2,1) = (0)/2;#_der_x(2,1) = $D2;#" \
    -e '/_der_x([12],2) = (0)\/6;/d' \
    -e "s#_eval_dep_x(1,2) = (0)/2;#_eval_dep_x(1,2) = $D1;#" -e "s#_eval_dep_x(2,2) = (0)/2;#_eval_dep_x(2,2) = $D2;#" \
    -e '/_eval_dep_x([12],3) = (0)\/6;/d' \
    -e 's#"lotka_volterra",2,0,2,NULL,0,0,CI_Step,#"lotka_volterra",2,0,2,(double[]){3.0e4},1,0,CI_Sampled,#' \
    "$GT/lotka_volterra.c" > "$WORK/end/lotka_volterra.c"
# The timed copy: no outputs, and none of the output tables the model would otherwise fill.
sed -e 's#"lotka_volterra",2,0,2,(double\[\]){3.0e4},1,0,CI_Sampled,#"lotka_volterra",0,0,2,NULL,0,0,CI_Step,#' \
    -e '/SD_output modelOutput = simulator->output;/,/simulator->model = QSS_Model/{/simulator->model = QSS_Model/!d}' \
    "$WORK/end/lotka_volterra.c" > "$WORK/timed/lotka_volterra.c"
cp "$WORK/end/lotka_volterra.h" "$WORK/timed/"
# A format change in the checked-in output would make the edits miss: check each landed.
[ "$(grep -c '_x(1,1)\*_x(2,0)' "$WORK/end/lotka_volterra.c")" = 6 ] \
  && ! grep -q '(0)/6' "$WORK/end/lotka_volterra.c" && grep -q 'CI_Sampled' "$WORK/end/lotka_volterra.c" \
  && grep -q '"lotka_volterra",0,0,2' "$WORK/timed/lotka_volterra.c" \
  && grep -q '\*3 + coeff' "$WORK/end/lotka_volterra.h" \
  || fail "the edits of $GT/lotka_volterra.c did not apply (format changed?)"
for dir in end timed; do
  cat > "$WORK/$dir/lotka_volterra.ini" <<'EOF'
minstep=1.00000e-14;
zchyst=1.00000e-12;
derdelta=1.00000e-08;
symdiff=1;
lps=0;
nodesize=10000;
jacobian=1;
it=0.00000e+00;
ft=3.00000e+04;
sol="QSS2";
dqmin=(1.00000e-06);
dqrel=(1.00000e-05);
bdf=0;
BDFPartitionDepth=1;
BDFMaxStep=0.00000e+00;
EOF
  # The link line of the makefile its compiler writes for a model (generator/files.cpp).
  (cd "$WORK/$dir" && gcc -I"$ENGINE" -I"$ENGINE/usr/include" lotka_volterra.c -Wall -Wno-unused-variable \
     -msse2 -mfpmath=sse -O2 -L"$ENGINE/usr/lib" -L"$ENGINE/3rd-party/partitioners/patoh/Linux-x86_64" \
     -lqss -ltimestep -o lotka_volterra -lm -lgsl -lconfig -lgfortran -lpthread -lmetis -lscotch -lscotcherr \
     -lpatoh -lrt -lsundials_cvode -lsundials_ida -lsundials_nvecserial -llapack -lklu -lgslcblas) \
    >> "$WORK/build.log" 2>&1 || fail "model build failed, see $WORK/build.log"
done

theirs() {  # one run of the timed copy: "<transitions> <ms>" from its log
  (cd "$WORK/timed" && ./lotka_volterra 2> /dev/null && awk '/^Simulation transitions:/ {n = $3}
     /^Simulation time:/ {ms = $3} END {print n, ms}' lotka_volterra.log)
}
OURS='
import json, time
import qsscontrol as qc
# The first simulate() pays one-off lazy imports (about 80 ms): a 1 s run takes them first.
qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 1.0, dq_rel=1e-5, dq_min=1e-6, sample_times=[1.0])
start = time.thread_time()
r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 30000.0, dq_rel=1e-5, dq_min=1e-6, sample_times=[30000.0])
cpu = time.thread_time() - start
print(r.requantizations, cpu * 1e3, r.wall_time * 1e3, *(repr(float(v)) for v in r.x[-1]))
'
ROWS="$WORK/rows.txt"
: > "$ROWS"
for round in $(seq "$ROUNDS"); do
  echo "ours $(OPENBLAS_NUM_THREADS=1 "$PYTHON" -c "$OURS")" >> "$ROWS"
  echo "theirs $(theirs)" >> "$ROWS"
  echo "round $round of $ROUNDS done"
done
(cd "$WORK/end" && ./lotka_volterra 2> /dev/null) || fail "the run with output failed"

OPENBLAS_NUM_THREADS=1 "$PYTHON" - "$ROWS" "$WORK/end" <<'EOF'
import statistics, sys
import numpy as np
from scipy.integrate import solve_ivp

ours, theirs = [], []
for line in open(sys.argv[1]):
    name, *f = line.split()
    (ours if name == "ours" else theirs).append(f)
n_ours, n_theirs = int(ours[0][0]), int(theirs[0][0])
o_cpu = [float(r[1]) * 1e6 / int(r[0]) for r in ours]   # ns per transition
o_wall = [float(r[2]) * 1e6 / int(r[0]) for r in ours]
t_cpu = [float(r[1]) * 1e6 / int(r[0]) for r in theirs]
med = statistics.median
print(f"Lotka-Volterra, 30000 s, dQrel 1e-5, dQmin 1e-6; {len(ours)} alternating rounds, medians (min-max)")
print(f"  ours      : {n_ours} transitions, {med(o_cpu):6.1f} ns CPU ({min(o_cpu):.1f}-{max(o_cpu):.1f}), "
      f"{med(o_wall):6.1f} ns core wall clock per transition")
print(f"  qss-solver: {n_theirs} transitions, {med(t_cpu):6.1f} ns CPU ({min(t_cpu):.1f}-{max(t_cpu):.1f}) "
      f"per transition (its 'Simulation time')")
ratios = [a / b for a, b in zip(o_cpu, t_cpu)]
print(f"  ours / qss-solver, CPU per transition: {med(o_cpu) / med(t_cpu):.2f} (ratio of medians), "
      f"per round {min(ratios):.2f}-{max(ratios):.2f}")
final_theirs = np.array([float(open(f"{sys.argv[2]}/x[{i}].dat").read().split()[-1]) for i in (1, 2)])
final_ours = np.array([float(v) for v in ours[0][3:5]])
ref = solve_ivp(lambda t, x: [0.1 * x[0] - 0.1 * x[0] * x[1], 0.1 * x[0] * x[1] - 0.1 * x[1]],
                [0.0, 30000.0], [0.5, 0.5], method="DOP853", rtol=1e-12, atol=1e-14).y[:, -1]
print(f"  x(30000): ours {final_ours}, qss-solver {final_theirs}, DOP853 rtol 1e-12 {ref}")
print(f"  ours - qss-solver {final_ours - final_theirs}; error ours {final_ours - ref}, "
      f"qss-solver {final_theirs - ref}")
EOF
echo "build and logs kept in $WORK"
