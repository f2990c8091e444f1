"""One `_core.ScenarioRun` used from two threads at once.

`advance` releases the GIL, so without a guard two threads would step the same executor
together: garbage states, hangs, or an Eigen assertion in a Debug build. The second caller
gets a RuntimeError at once and the run it did not touch stays correct.
"""

from __future__ import annotations

import threading

import numpy as np

import qsscontrol as qc
from qsscontrol import _core

MESSAGE = "ScenarioRun is already running in another thread"


def _scenario(t_end: float) -> qc.Scenario:
    s = qc.paper_scenario()
    s.t_end = t_end
    s.profile = False
    return s


def test_second_thread_is_refused_and_the_run_stays_correct() -> None:
    # Long enough (2000 s of manoeuvre, a few tenths of a second of wall time) that the two
    # threads, released together by the barrier, overlap.
    s = _scenario(2000.0)
    reference = qc.run(s)  # runs are bit-identical (test_qss2), so this is what one run gives
    run = _core.ScenarioRun(s.to_core())
    barrier = threading.Barrier(2)
    outcomes: list[object] = [None, None]

    def advance(k: int) -> None:
        barrier.wait()
        try:
            outcomes[k] = run.advance(s.t_end)
        except RuntimeError as error:
            outcomes[k] = error

    threads = [threading.Thread(target=advance, args=(k,)) for k in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
        assert not thread.is_alive()
    errors = [o for o in outcomes if isinstance(o, RuntimeError)]
    assert len(errors) == 1, outcomes
    assert str(errors[0]) == MESSAGE
    assert s.t_end in outcomes
    raw = run.result()
    np.testing.assert_array_equal(raw["x"], reference.x)
    np.testing.assert_array_equal(raw["u"], reference.u)
