"""The baselines as closed-loop controllers in the QSS2 loop: the paper-like manoeuvre
on both vehicles, and a stern plane stuck at 0 (who can reallocate)."""

from __future__ import annotations

import numpy as np
import pytest

from qsscontrol import _core
from qsscontrol.studies.comparison import run_controller, npsauv_manoeuvre, remus100_manoeuvre

MANOEUVRES = {"npsauv": npsauv_manoeuvre, "remus100": remus100_manoeuvre}


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.parametrize("vehicle", ["npsauv", "remus100"])
@pytest.mark.parametrize("kind", ["pid", "smc"])
def test_paper_manoeuvre_criteria_in_the_qss2_loop(kind: str, vehicle: str) -> None:
    run = run_controller(MANOEUVRES[vehicle](), kind)
    t, z, psi = run.t, run.state("z"), run.state("psi")
    assert np.all(np.isfinite(run.x))
    assert np.abs(z[t >= 150.0] - 30.0).max() <= 0.5
    assert np.abs(_wrap(psi[t >= 90.0] - 0.9)).max() <= 0.02
    assert z.min() > 0.0
    assert run.stats["envelope_violations"] == []


@pytest.fixture(scope="module")
def stuck() -> dict[str, object]:
    scenario = npsauv_manoeuvre()
    fault = _core.InputFault()
    fault.time, fault.input, fault.value = 5.0, "delta_s", 0.0
    scenario.faults = [fault]
    return {kind: run_controller(scenario, kind) for kind in ("odc", "pid", "smc")}


def test_stuck_stern_plane_baselines_cannot_reallocate(stuck: dict) -> None:
    for kind in ("pid", "smc"):
        run = stuck[kind]
        after = run.t >= 5.0
        assert np.all(run.input("delta_s")[after] == 0.0)
        # Nothing else takes the stern plane's work: the bow planes stay where they were.
        for bow in ("delta_b", "delta_bs", "delta_bp"):
            assert np.all(run.input(bow) == 0.0)
        assert np.abs(run.state("z")[run.t >= 150.0] - 30.0).max() > 0.5  # depth is not held


def test_stuck_stern_plane_odc_moves_the_bow_planes(stuck: dict) -> None:
    run = stuck["odc"]
    after = run.t >= 5.0
    assert np.all(run.input("delta_s")[after] == 0.0)
    # The fault leaves the stern plane out of the depth objective's set; its other actuators
    # (the bow planes of the paper's set) carry on, near their limits, and the vehicle goes
    # deeper than under either baseline (still not to 30 m: the bow planes alone are weak).
    assert np.abs(run.input("delta_bs")[run.t >= 10.0]).min() > 0.3
    deepest = {k: float(stuck[k].state("z").max()) for k in stuck}
    assert deepest["odc"] > max(deepest["pid"], deepest["smc"])
