"""The committed SIMremus100.m closed-loop trajectories (tests/data/simremus100_*.csv).

Checks the files against what tests/data/simremus100_README.md states about them: shape, columns,
sampling, the initial state, the propeller ramp, the two references re-derived from the script's
recurrences, the kinematics linking the columns, and the step-response figures. No controller.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
COLUMNS = (
    "t,u,v,w,p,q,r,x,y,z,phi,theta,psi,delta_r,delta_s,n,z_d,theta_d,psi_d,r_d".split(",")
)
FILES = {"euler": "simremus100_euler.csv", "quaternion": "simremus100_quaternion.csv"}
STEP = 0.05  # the script's sampling time h (s)
KEEP_EVERY = 4  # every 4th logged step is in the file
STEPS = 28001  # t = 0:h:1400
ROWS = (STEPS - 1) // KEEP_EVERY + 1
INITIAL_HEADING = math.atan2(200.0, -20.0)  # towards the script's second waypoint
PLANE_LIMIT = math.radians(20.0)


def _load(kind: str) -> dict[str, np.ndarray]:
    path = DATA / FILES[kind]
    with path.open() as f:
        header = f.readline().strip().split(",")
    assert header == COLUMNS, f"{path.name}: header {header}"
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    return {name: data[:, i] for i, name in enumerate(COLUMNS)} | {"_all": data}


@pytest.fixture(scope="module", params=sorted(FILES))
def run(request: pytest.FixtureRequest) -> dict[str, np.ndarray]:
    return _load(request.param)


def _step_index(run: dict[str, np.ndarray]) -> np.ndarray:
    return np.arange(len(run["t"])) * KEEP_EVERY


def test_shape_sampling_and_finite(run: dict[str, np.ndarray]) -> None:
    assert run["_all"].shape == (ROWS, len(COLUMNS))
    assert np.all(np.isfinite(run["_all"]))
    # Octave's range 0:h:1400 gives t(i) = (i-1)*h exactly; numpy's product is the same double.
    np.testing.assert_array_equal(run["t"], _step_index(run) * STEP)
    assert run["t"][-1] == 1400.0


def test_initial_state(run: dict[str, np.ndarray]) -> None:
    first = {name: run[name][0] for name in COLUMNS}
    assert first["u"] == 1.0
    assert first["psi"] == pytest.approx(INITIAL_HEADING, abs=1e-15)
    assert first["psi_d"] == pytest.approx(INITIAL_HEADING, abs=1e-15)
    for name in ("t", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "delta_r", "delta_s"):
        assert first[name] == 0.0, name
    for name in ("z_d", "theta_d", "r_d"):
        assert first[name] == 0.0, name


def test_propeller_ramp_and_its_dither(run: dict[str, np.ndarray]) -> None:
    # n_p starts at 1000 and moves 0.1 rpm towards 1300 before each use; the running sum stops
    # 2.5e-10 short of 1300, so from step 3000 on it alternates 1300.1 (even steps, the only
    # ones in the file) and 1300.0 (odd steps).
    i = _step_index(run)
    ramp = i < 3000
    np.testing.assert_allclose(run["n"][ramp], 1000.0 + 0.1 * (i[ramp] + 1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(run["n"][~ramp], 1300.1, rtol=0, atol=1e-9)


def test_depth_reference_is_the_low_pass_of_the_steps(run: dict[str, np.ndarray]) -> None:
    # makeLowPass returns its state before the update: z_d(i) = s_i, s_{i+1} = a s_i + (1-a) z_ref(i),
    # s_0 = 0, a = exp(-h * 0.05); z_ref = 10 m while t <= 200 s (steps 0..4000), then 30 m.
    a = math.exp(-STEP * 0.05)
    i = _step_index(run).astype(float)
    first_leg = 10.0 * (1.0 - a**i)
    at_switch = 10.0 * (1.0 - a**4001)
    second_leg = 30.0 + (at_switch - 30.0) * a ** (i - 4001)
    expected = np.where(i <= 4001, first_leg, second_leg)
    np.testing.assert_allclose(run["z_d"], expected, rtol=0, atol=1e-9)


def test_heading_reference_is_the_scripts_reference_model(run: dict[str, np.ndarray]) -> None:
    # refModel: third-order filter, three poles at -0.1 rad/s (zeta 1), forward Euler with
    # h = 0.05 s, yaw-rate clamp 5 deg/s, error wrapped to [-pi, pi); psi_ref = 0 while
    # t <= 200 s, then -60 deg. The file logs the values after the update (those of step i+1).
    w, zeta, r_max = 0.1, 1.0, math.radians(5.0)
    psi_d, r_d, a_d = INITIAL_HEADING, 0.0, 0.0
    logged_psi, logged_r = np.empty(STEPS), np.empty(STEPS)
    for i in range(STEPS):
        psi_ref = -math.pi / 3 if i * STEP > 200.0 else 0.0
        error = (psi_d - psi_ref + math.pi) % (2 * math.pi) - math.pi
        jerk = -(w**3) * error - (2 * zeta + 1) * w**2 * r_d - (2 * zeta + 1) * w * a_d
        psi_d, r_d, a_d = psi_d + STEP * r_d, r_d + STEP * a_d, a_d + STEP * jerk
        r_d = math.copysign(r_max, r_d) if abs(r_d) > r_max else r_d
        logged_psi[i], logged_r[i] = psi_d, r_d
    i = _step_index(run)
    np.testing.assert_allclose(run["psi_d"], logged_psi[i], rtol=0, atol=1e-12)
    np.testing.assert_allclose(run["r_d"], logged_r[i], rtol=0, atol=1e-12)


# Largest per-row departure of a position or angle increment from the trapezoid rule on its
# kinematic rate. The RK4 file stays below 3.5e-4 (the trapezoid rule's own error in the first
# seconds' transient); the quaternion run steps positions with the new velocities (semi-implicit
# Euler), 3.7e-3. Swapped or mis-scaled columns give errors of 0.1 and more.
KINEMATIC_TOLERANCE = {"euler": 1e-3, "quaternion": 1e-2}


@pytest.mark.parametrize("kind", sorted(FILES))
def test_positions_and_angles_integrate_their_kinematic_rates(kind: str) -> None:
    run = _load(kind)
    u, v, w, q, r = (run[name] for name in ("u", "v", "w", "q", "r"))
    phi, theta, psi = run["phi"], run["theta"], run["psi"]
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    rates = {  # eta_dot = J(eta) nu with the zyx Euler angles; nu is over ground
        "x": cp * ct * u + (cp * st * sf - sp * cf) * v + (sp * sf + cp * cf * st) * w,
        "y": sp * ct * u + (cf * cp + sf * st * sp) * v + (st * sp * cf - cp * sf) * w,
        "z": -st * u + ct * sf * v + ct * cf * w,
        "theta": cf * q - sf * r,
        "psi": (sf * q + cf * r) / ct,
    }
    dt = np.diff(run["t"])
    for name, rate in rates.items():
        error = np.diff(run[name]) - dt * (rate[1:] + rate[:-1]) / 2
        assert np.abs(error).max() < KINEMATIC_TOLERANCE[kind], (name, np.abs(error).max())


def test_step_responses_as_stated(run: dict[str, np.ndarray]) -> None:
    t, z, psi = run["t"], run["z"], run["psi"]
    before, after = t <= 200.0, t > 200.0
    # Depth: 0 -> 10 m overshoots to 10.42 m (at 102 s), 10 -> 30 m to 30.95 m (at 299 s).
    assert 10.41 < z[before].max() < 10.42
    assert 101.5 < t[before][z[before].argmax()] < 102.5
    assert 30.94 < z[after].max() < 30.95
    assert 298.5 < t[after][z[after].argmax()] < 299.0
    assert abs(z[-1] - 30.0) < 1e-5
    # Heading: 95.7 -> 0 deg and 0 -> -60 deg without overshoot; -60 deg held at the end.
    assert np.all(psi[before] > 0.0)
    assert math.degrees(psi[before][-1]) < 0.002
    assert np.all(psi >= -math.pi / 3 - 1e-9)
    assert abs(psi[-1] + math.pi / 3) < 1e-9
    # Pitch: nose down to about -16.3 deg during the second dive; theta_d below its 30 deg limit.
    assert -0.285 < run["theta"].min() < -0.283
    assert np.abs(run["theta_d"]).max() < math.radians(16.0)


def test_no_actuator_reaches_its_limit(run: dict[str, np.ndarray]) -> None:
    # The planes' 20 deg saturation never acts in this run (both stay below 7 deg), nor the
    # 5 deg/s rate limit of the heading reference (below 2.6 deg/s).
    assert np.abs(run["delta_r"]).max() < math.radians(7.0) < PLANE_LIMIT
    assert np.abs(run["delta_s"]).max() < math.radians(7.0)
    assert np.abs(run["r_d"]).max() < math.radians(2.6)
    assert run["n"].max() < 1525.0


def test_euler_and_quaternion_runs_agree_far_inside_two_percent() -> None:
    euler, quaternion = _load("euler"), _load("quaternion")
    np.testing.assert_array_equal(euler["t"], quaternion["t"])
    assert np.abs(euler["z"] - quaternion["z"]).max() < 0.02  # m; 2 % of the 20 m step is 0.4
    assert np.abs(euler["theta"] - quaternion["theta"]).max() < 0.0011  # rad
    assert np.abs(euler["psi"] - quaternion["psi"]).max() < 0.0006  # rad; 2 % of 60 deg is 0.021
