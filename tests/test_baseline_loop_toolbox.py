"""The toolbox's own closed loop in our QSS2 loop: REMUS 100 under the PID in SIMremus100.m's
settings (PidAutopilotConfig.simremus100(), as registry gains), sampled at 0.05 s by the
controller driver, commands held by the actuators' zero-order hold, the plant integrated by QSS2
instead of the script's RK4 at 0.05 s.

tests/data/simremus100_euler.csv (the script run in Octave, see its README) is the reference:
depth, pitch and heading within 2 % of the step sizes at every sample. The control
law and its inputs are the same as in tests/test_baseline_pid.py (which reproduces the file to
rounding under RK4), so what differs here is the integrator alone: QSS2's error at the quantum.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from qsscontrol import _core

DATA = Path(__file__).resolve().parent / "data"
COLUMNS = "t,u,v,w,p,q,r,x,y,z,phi,theta,psi,delta_r,delta_s,n,z_d,theta_d,psi_d,r_d".split(",")
# The script's switch is at the first sample with t > 200 s (200.05 s): a change between the
# samples at 200 and 200.05 s is used first at 200.05 s.
SWITCH = 200.025


def _item(kind: object, **values: object) -> object:
    item = kind()  # type: ignore[operator]
    for key, value in values.items():
        setattr(item, key, value)
    return item


def toolbox_scenario(dq_rel: float) -> object:
    s = _core.paper_scenario()
    x0 = np.zeros(12)
    x0[0] = 1.0
    x0[11] = math.atan2(200.0, -20.0)
    empty = np.zeros(0)
    s.plant.model, s.plant.variant = "remus100", ""
    s.plant.parameters = {"current_speed": 0.5, "current_direction": math.radians(30.0), "current_vertical": 0.1}
    s.x0, s.u0 = x0, np.array([0.0, 0.0, 1000.0])
    # The script's only limits are the planes' 20 deg and n's 1525 rpm (the descriptor's
    # saturation); no rate limits: rates far above what the law asks. n ramps 0.1 rpm per
    # 0.05 s step by the law itself, 2 rpm/s.
    s.rate_limit, s.lower, s.upper = np.array([100.0, 100.0, 2.0]), empty, empty
    s.u_f, s.P = np.array([0.0, 0.0, 1300.0]), np.zeros((0, 0))
    s.dq_rel, s.dq_min = dq_rel, empty
    s.objectives = [
        _item(_core.ObjectiveSpec, name="heading", states=["psi"], weights=[1.0], references=[0.0], actuators=["delta_r"]),
        _item(_core.ObjectiveSpec, name="depth", states=["z"], weights=[1.0], references=[10.0], actuators=["delta_s"]),
    ]
    s.reference_changes = [
        _item(_core.ReferenceChange, time=SWITCH, objective="heading", state="psi", value=math.radians(-60.0)),
        _item(_core.ReferenceChange, time=SWITCH, objective="depth", state="z", value=30.0),
    ]
    s.faults, s.reallocations, s.guidance.waypoints = [], [], []
    s.t_end, s.sample_period, s.on_violation, s.profile = 1400.0, 0.2, "ignore", False
    return s


def max_errors(dq_rel: float) -> dict[str, float]:
    data = np.loadtxt(DATA / "simremus100_euler.csv", delimiter=",", skiprows=1)
    ref = {name: data[:, i] for i, name in enumerate(COLUMNS)}
    raw = _core.run_with_controller(toolbox_scenario(dq_rel), "pid", _core.simremus100_pid_gains())
    t, x = np.asarray(raw["t"]), np.asarray(raw["x"])
    assert t.shape == ref["t"].shape and np.allclose(t, ref["t"], rtol=0, atol=1e-9)
    wrap = lambda a: (a + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    return {
        "z": float(np.abs(x[:, 8] - ref["z"]).max()),
        "theta": float(np.abs(x[:, 10] - ref["theta"]).max()),
        "psi": float(np.abs(wrap(x[:, 11] - ref["psi"])).max()),
        "updates": int(raw["control_calculations"]),
    }


@pytest.fixture(scope="module")
def errors() -> dict[str, float]:
    return max_errors(1e-4)


def test_qss2_loop_reproduces_the_toolbox_within_two_percent(errors: dict[str, float]) -> None:
    data = np.loadtxt(DATA / "simremus100_euler.csv", delimiter=",", skiprows=1)
    theta_span = np.abs(data[:, COLUMNS.index("theta")]).max()
    # Step sizes: depth 10 m then 20 m (10 m sets the band), heading 95.7 deg then 60 deg
    # (60 deg), pitch 2 % of its largest excursion in the file.
    assert errors["z"] <= 0.02 * 10.0
    assert errors["psi"] <= 0.02 * math.radians(60.0)
    assert errors["theta"] <= 0.02 * theta_span
    # 28001 samples of 0.05 s from 0 to 1400 s: the law ran at every one, and only there.
    assert errors["updates"] == 28001
