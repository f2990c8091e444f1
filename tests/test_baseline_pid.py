"""The compiled PID autopilot (cpp/controllers/pid_autopilot.cpp) in SIMremus100.m's closed loop.

The loop is the script's (method 1, Euler angles): at t_k = k h, h = 0.05 s, the law reads x_k and
returns [delta_r, delta_s, n]; one RK4 step of remus100.m with that input held and the script's
constant current gives x_{k+1}. z_ref = 10 m and psi_ref = 0 while t <= 200 s, then 30 m and
-60 deg. The toolbox's own trajectory (tests/data/simremus100_euler.csv, every 4th step, see its
README) must be reproduced within 2 % of the step sizes at every sample.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from qsscontrol import _core

DATA = Path(__file__).resolve().parent / "data"
COLUMNS = "t,u,v,w,p,q,r,x,y,z,phi,theta,psi,delta_r,delta_s,n,z_d,theta_d,psi_d,r_d".split(",")
H = 0.05
STEPS = 28001
KEEP_EVERY = 4
CURRENT = (0.5, math.radians(30.0), 0.1)  # Vc, betaVc, wc of the script


def _toolbox() -> dict[str, np.ndarray]:
    data = np.loadtxt(DATA / "simremus100_euler.csv", delimiter=",", skiprows=1)
    return {name: data[:, i] for i, name in enumerate(COLUMNS)}


def _rk4(plant: _core.Remus100, x: np.ndarray, u: np.ndarray, h: float) -> np.ndarray:
    # rk4.m's order of operations.
    k1 = plant.derivatives(x, u)
    k2 = plant.derivatives(x + 0.5 * h * k1, u)
    k3 = plant.derivatives(x + 0.5 * h * k2, u)
    k4 = plant.derivatives(x + h * k3, u)
    return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)


def _closed_loop() -> dict[str, np.ndarray]:
    plant = _core.Remus100(*CURRENT)
    law = _core.PidAutopilot(_core.PidAutopilotConfig.simremus100())
    x = np.zeros(12)
    x[0] = 1.0
    x[11] = math.atan2(200.0, -20.0)
    law.reset(x)
    keep = range(0, STEPS, KEEP_EVERY)
    log = {name: np.empty(len(keep)) for name in ("z", "theta", "psi", "delta_r", "delta_s", "n", "z_d", "theta_d", "psi_d")}
    row = 0
    for k in range(STEPS):
        t = k * H
        if t > 200.0:
            law.set_references(30.0, math.radians(-60.0))
        else:
            law.set_references(10.0, 0.0)
        u = law.step(t, x)
        if k % KEEP_EVERY == 0:
            for name, value in (("z", x[8]), ("theta", x[10]), ("psi", x[11]), ("delta_r", u[0]), ("delta_s", u[1]),
                                ("n", u[2]), ("z_d", law.depth_command), ("theta_d", law.pitch_command),
                                ("psi_d", law.heading_reference)):
                log[name][row] = value
            row += 1
        x = _rk4(plant, x, u, H)
    return log


@pytest.fixture(scope="module")
def runs() -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    return _toolbox(), _closed_loop()


def test_reproduces_the_toolbox_within_two_percent_of_the_steps(runs: tuple[dict[str, np.ndarray], dict[str, np.ndarray]]) -> None:
    toolbox, ours = runs
    # Step sizes: depth 10 m then 20 m (the smaller, 10 m, sets the band), heading 95.7 deg then
    # 60 deg (60 deg), pitch: 2 % of its excursion in the file (16.25 deg).
    bands = {"z": 0.02 * 10.0, "psi": 0.02 * math.radians(60.0), "theta": 0.02 * np.abs(toolbox["theta"]).max()}
    for name, band in bands.items():
        error = np.abs(ours[name] - toolbox[name]).max()
        assert error < band, (name, error, band)


def test_reproduces_the_toolbox_to_rounding(runs: tuple[dict[str, np.ndarray], dict[str, np.ndarray]]) -> None:
    # The structure is the script's, operation for operation; what remains is the plant's and the
    # law's rounding (1e-12 relative per evaluation) carried through 1400 s of a stable loop.
    toolbox, ours = runs
    # Measured: 7e-15 m in depth, 3e-16 rad in pitch and heading, 3e-15 rad on the planes; the
    # bounds leave room for another compiler's rounding, far below any structural difference
    # (one step of delay in z_d alone moves the depth by 1e-3 m).
    for name, tolerance in (("z", 1e-11), ("theta", 1e-12), ("psi", 1e-12), ("delta_r", 1e-12), ("delta_s", 1e-12),
                            ("n", 1e-9), ("z_d", 1e-12), ("theta_d", 1e-12), ("psi_d", 1e-12)):
        error = np.abs(ours[name] - toolbox[name]).max()
        assert error < tolerance, (name, error)


def test_toolbox_config_values() -> None:
    c = _core.PidAutopilotConfig.simremus100()
    m55 = _core.Remus100.mass_matrix[4, 4]
    # SIMremus100.m: Kp = M55 w^2, Kd = M55 2 zeta w, Ki = Kp w / 10 with w = 0.8, zeta = 0.8.
    assert c.pitch_kp == pytest.approx(m55 * 0.8**2, rel=1e-15)
    assert c.pitch_kd == pytest.approx(m55 * 2 * 0.8 * 0.8, rel=1e-15)
    assert c.pitch_ki == pytest.approx(m55 * 0.8**2 * 0.8 / 10, rel=1e-15)
    assert c.anti_windup is False and c.speed.toolbox_dither is True
    assert _core.PidAutopilotConfig().anti_windup is True


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [("period", 0.0, "period must be > 0"), ("pitch_kp", -1.0, "pitch_kp must be >= 0"),
     ("stern_sign", 0.5, "stern_sign must be 1 or -1"), ("rudder_limit", float("nan"), "rudder_limit must be finite")],
)
def test_bad_config_names_the_field(field: str, value: float, message: str) -> None:
    c = _core.PidAutopilotConfig()
    setattr(c, field, value)
    with pytest.raises(ValueError, match=message):
        _core.PidAutopilot(c)


def test_bad_index_names_the_field() -> None:
    c = _core.PidAutopilotConfig()
    c.indices.pitch = 12
    with pytest.raises(ValueError, match=r"indices\.pitch = 12 is not a state index"):
        _core.PidAutopilot(c)
    c = _core.PidAutopilotConfig()
    c.indices.propeller = 0
    with pytest.raises(ValueError, match="same input"):
        _core.PidAutopilot(c)
