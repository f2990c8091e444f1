"""A long run from Python stops on Ctrl-C instead of running to its end."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import pytest

LONG_RUNS = {
    "simulate": "qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 1e9, dq_rel=1e-4, dq_min=1e-7, sample_times=[1e9])",
    "run": "s = qc.paper_scenario(); s.t_end = 1e7; s.sample_period = 1000.0; qc.run(s)",
}


@pytest.mark.parametrize("call", sorted(LONG_RUNS))
def test_ctrl_c_stops_a_long_run(call: str) -> None:
    code = f"import qsscontrol as qc; print('started', flush=True); {LONG_RUNS[call]}"
    process = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stdout.readline().strip() == "started"
    time.sleep(1.0)  # well inside the C++ loop by now (either run takes hours)
    started = time.monotonic()
    process.send_signal(signal.SIGINT)
    try:
        _, stderr = process.communicate(timeout=20)
    finally:
        process.kill()
    assert time.monotonic() - started < 20
    assert process.returncode != 0
    assert "KeyboardInterrupt" in stderr
