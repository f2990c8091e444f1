"""A long run from Python stops on Ctrl-C instead of running to its end: a plain simulation, a
scenario, a Python law sampled by the C++ loop (the MPC's path) and a plant written in Python
(its calls hold the GIL)."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

TESTS = str(Path(__file__).resolve().parent)
LONG_RUNS = {
    "simulate": "qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 1e9, dq_rel=1e-4, dq_min=1e-7, sample_times=[1e9])",
    "run": "s = qc.paper_scenario(); s.t_end = 1e7; s.sample_period = 1000.0; qc.run(s)",
    "python_law": ("from qsscontrol.studies.comparison import npsauv_manoeuvre\n"
                   "class L:\n    def step(self, t, x, u): return u\n"
                   "s = npsauv_manoeuvre(t_end=1e7); s.sample_period = 1000.0\n"
                   "qc._core.run_with_python_law(s, L(), 0.01)"),
    "python_plant": (f"import sys; sys.path.insert(0, {TESTS!r}); import test_python_plant_loop as t\n"
                     "qc.register_plant_model('py', lambda v, p: qc.PythonPlant(t.linear_f, 2, 1, "
                     "jacobian=t.linear_jacobian), t.LINEAR)\n"
                     "s = t.odc_scenario('py', [0.0, 0.0], t.POSITION, t_end=1e7); s.sample_period = 1000.0\n"
                     "qc._core.run_scenario(s)"),
}


@pytest.mark.parametrize("call", sorted(LONG_RUNS))
def test_ctrl_c_stops_a_long_run(call: str) -> None:
    code = f"import qsscontrol as qc\nprint('started', flush=True)\n{LONG_RUNS[call]}"
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stdout.readline().strip() == "started"
    time.sleep(1.0)  # well inside the C++ loop by now (every run takes hours)
    started = time.monotonic()
    process.send_signal(signal.SIGINT)
    try:
        _, stderr = process.communicate(timeout=20)
    finally:
        process.kill()
    assert time.monotonic() - started < 20
    assert process.returncode != 0
    assert "KeyboardInterrupt" in stderr
