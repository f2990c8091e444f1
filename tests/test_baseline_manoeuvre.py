"""The tuned PID and sliding-mode baselines fly the paper-like manoeuvre on both vehicles.

Straight and level at 1.5 m/s and 10 m, then (t = 0) depth reference 30 m and heading 0.9 rad,
300 s; the compiled laws sampled at 20 Hz, each command rate-limited to the paper scenario's
actuator rates (rudder 0.2 rad/s, stern plane 0.4 rad/s, n 1.2 rpm/s) and held over one RK4 step
(scripts/tuning/baseline_common.py); the MPC plans every 0.2 s (scripts/tuning/mpc_design.py)
and its command is held over four loop steps. The acceptance criteria: depth within 0.5 m from 150 s, heading
within 0.02 rad from 90 s, no surface breach.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts" / "tuning"))
import baseline_common as common  # noqa: E402
import pid_design  # noqa: E402
import smc_design  # noqa: E402

from qsscontrol import _core  # noqa: E402

MANOEUVRE = common.Manoeuvre(speed=1.5, depth0=10.0, depth_step=20.0, heading=0.9, t_end=300.0, period=0.05)


def _law(kind: str, vehicle: str) -> common.Law:
    if kind == "mpc":
        pytest.importorskip("osqp")
        import mpc_design

        return mpc_design.autopilot(vehicle)
    if kind == "pid":
        return _core.PidAutopilot(pid_design.config(pid_design.design(vehicle)))
    return _core.SmcAutopilot(smc_design.config(smc_design.design(vehicle)))


@pytest.mark.parametrize("vehicle", ["npsauv", "remus100"])
@pytest.mark.parametrize("kind", ["pid", "smc", "mpc"])
def test_paper_manoeuvre_criteria(kind: str, vehicle: str) -> None:
    v = common.vehicle(vehicle)
    run = common.simulate(v, _law(kind, vehicle), MANOEUVRE)
    t, z, psi = run.t, run.x[:, 8], run.x[:, 11]
    assert np.all(np.isfinite(run.x))
    late_depth = t >= 150.0
    assert np.abs(z[late_depth] - 30.0).max() <= 0.5
    late_heading = t >= 90.0
    assert np.abs(common.wrap(psi[late_heading] - 0.9)).max() <= 0.02
    assert z.min() > 0.0  # never at or above the surface
    planes = run.u[:, [v.rudder, v.stern]]
    assert np.abs(planes).max() <= v.plane_limit + 1e-15
