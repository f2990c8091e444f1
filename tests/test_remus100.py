"""The REMUS 100 plant from Python: the MSS toolbox's values, exact Jacobian, QSS2 open loop, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc

DATA = Path(__file__).resolve().parent / "data"
STATE_SCALES = np.array([1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1])
# Relative to max(|xdot_ref|, FLOOR): the floor only keeps a zero reference from demanding an
# exact zero; the smallest |xdot_ref| in the file is 1.7e-5, far above it.
FLOOR = 1e-9


def _xdot_rows() -> tuple[np.ndarray, ...]:
    data = np.loadtxt(DATA / "remus100_xdot.csv", delimiter=",", skiprows=1)
    assert data.shape == (216, 31)
    return data[:, :12], data[:, 12:15], data[:, 15:18], data[:, 18:30]


def _assert_matches_toolbox(got: np.ndarray, ref: np.ndarray) -> None:
    relative = np.abs(got - ref) / np.maximum(np.abs(ref), FLOOR)
    assert relative.max() <= 1e-12, (relative.max(), np.unravel_index(relative.argmax(), relative.shape))


def test_all_rows_equal_the_toolbox_with_and_without_current() -> None:
    x, u, current, ref = _xdot_rows()
    no_current = np.all(current == 0.0, axis=1)
    # Every fourth row is the toolbox's two-argument call (no current).
    np.testing.assert_array_equal(np.nonzero(no_current)[0], np.arange(3, 216, 4))
    got = np.array([qc.Remus100(*c).derivatives(xi, ui) for xi, ui, c in zip(x, u, current)])
    _assert_matches_toolbox(got, ref)


def test_no_current_rows_vectorised() -> None:
    x, u, current, ref = _xdot_rows()
    rows = np.all(current == 0.0, axis=1)
    got = qc.Remus100().derivatives(x[rows], u[rows])
    assert got.shape == (54, 12)
    _assert_matches_toolbox(got, ref[rows])


def test_clipped_inputs_give_the_values_at_the_limits() -> None:
    # The file has rows beyond 20 deg and 1525 rpm; the toolbox clips them (sat.m).
    x, u, current, _ = _xdot_rows()
    limit = np.array([qc.Remus100.PLANE_LIMIT, qc.Remus100.PLANE_LIMIT, qc.Remus100.SHAFT_SPEED_LIMIT])
    assert qc.Remus100.PLANE_LIMIT == np.deg2rad(20.0)
    beyond = np.any(np.abs(u) > limit, axis=1)
    assert beyond.sum() > 50
    for xi, ui, c in zip(x[beyond], u[beyond], current[beyond]):
        plant = qc.Remus100(*c)
        np.testing.assert_array_equal(plant.derivatives(xi, ui), plant.derivatives(xi, np.clip(ui, -limit, limit)))


def _central_differences(f, z: np.ndarray, steps: np.ndarray) -> np.ndarray:
    columns = []
    for k in range(len(z)):
        up, down = z.copy(), z.copy()
        up[k] += steps[k]
        down[k] -= steps[k]
        columns.append((f(up) - f(down)) / (2 * steps[k]))
    return np.column_stack(columns)


def _rows_inside_the_limits() -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Rows whose inputs are clear of the clip kinks and of n = 0 (the propeller's branch)."""
    x, u, current, _ = _xdot_rows()
    inside = (np.abs(u[:, :2]).max(axis=1) < np.deg2rad(19.0)) & (u[:, 2] > 20.0) & (u[:, 2] < 1500.0)
    return [(x[i], u[i], current[i]) for i in np.nonzero(inside)[0]]


def test_jacobian_agrees_with_central_differences() -> None:
    rows = _rows_inside_the_limits()
    assert len(rows) >= 40
    for x, u, current in rows[:40]:
        plant = qc.Remus100(*current)
        A, B = plant.jacobian(x, u)
        A_fd = _central_differences(lambda xx: plant.derivatives(xx, u), x, 1e-6 * np.maximum(1.0, np.abs(x)))
        B_fd = _central_differences(lambda uu: plant.derivatives(x, uu), u, np.array([1e-6, 1e-6, 1e-3]))
        # Central differences are good to ~1e-9 here; the cross-flow drag coefficient is only
        # piecewise linear in the Reynolds number, so a step may straddle a table point.
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-7)
        np.testing.assert_allclose(B[:, :2], B_fd[:, :2], rtol=1e-6, atol=1e-7)
        # Per rpm the entries are ~1e-3: compare the n column on its own scale.
        np.testing.assert_allclose(B[:, 2], B_fd[:, 2], rtol=1e-6, atol=1e-10)


@pytest.mark.parametrize("current", [(0.0, 0.0, 0.0), (0.0, 0.0, 0.05), (0.7, -2.0, 0.03)])
def test_declared_pattern_is_the_true_dependence(current: tuple[float, float, float]) -> None:
    plant = qc.Remus100(*current)
    declared = plant.dependency_pattern(np.zeros(12), np.zeros(3))
    assert declared.shape == (12, 15)
    seen = np.zeros((12, 15), dtype=bool)
    for x, u, _ in _rows_inside_the_limits():
        A, B = plant.jacobian(x, u)
        J = np.hstack([A, B])
        # Superset: the exact Jacobian is exactly zero outside the declared pattern ...
        assert np.all(J[~declared] == 0.0)
        seen |= J != 0.0
    # ... and tight: every declared entry is nonzero at some point.
    np.testing.assert_array_equal(seen, declared)
    # psi enters the dynamics through the horizontal current only.
    if current[0] != 0.0:
        assert declared[:6, 11].all()
    else:
        assert not declared[:6, 11].any()


def test_open_loop_converges_with_the_quantum() -> None:
    data = np.loadtxt(DATA / "remus100_openloop.csv", delimiter=",", skiprows=1)
    assert data.shape == (121, 13)
    t, x_ref = data[:, 0], data[:, 1:13]
    u = np.deg2rad([5.0, 3.0, 0.0]) + np.array([0.0, 0.0, 1300.0])
    plant = qc.Remus100(current_speed=0.5, current_direction=np.deg2rad(30.0))
    quanta = [1e-3, 1e-4, 1e-5]
    worst = []
    for dq in quanta:
        r = qc.simulate(plant, x_ref[0], t[-1], dq_rel=dq, dq_min=1e-3 * dq * STATE_SCALES, u0=u, sample_times=t)
        np.testing.assert_array_equal(r.t, t)
        worst.append(np.abs(r.x - x_ref).max())
    slope = np.polyfit(np.log(quanta), np.log(worst), 1)[0]
    # Measured: 4.0e-2, 5.0e-3, 5.0e-4 (the north position x, 39 m at the end), slope 0.95.
    assert slope == pytest.approx(1.0, abs=0.15), worst
    assert worst[-1] < 1e-3


def test_singularities_raise_model_domain_error() -> None:
    plant = qc.Remus100()
    x = np.zeros(12)
    x[0], x[8] = 1.5, 10.0
    u = np.array([0.0, 0.0, 1000.0])
    pitch = x.copy()
    pitch[10] = np.pi / 2
    with pytest.raises(qc.ModelDomainError, match=r"theta = \+-pi/2"):
        plant.derivatives(pitch, u)
    with pytest.raises(qc.ModelDomainError, match=r"theta = \+-pi/2"):
        plant.jacobian(pitch, u)
    # u + v^2 < 0: the toolbox's sqrt(u^1 + v^2) is complex.
    backwards = x.copy()
    backwards[0], backwards[1] = -0.5, 0.5
    with pytest.raises(qc.ModelDomainError, match=r"u \+ v\^2 = -0.25 < 0 .* complex"):
        plant.derivatives(backwards, u)
    # u + v^2 = 0 exactly: defined, but not differentiable.
    edge = x.copy()
    edge[0], edge[1] = -0.25, 0.5
    assert np.all(np.isfinite(plant.derivatives(edge, u)))
    with pytest.raises(qc.ModelDomainError, match=r"u \+ v\^2 = 0 .*no derivative"):
        plant.jacobian(edge, u)
    # u_r = w_r = 0 with a sway speed: the angle of attack atan2(0, 0) has no derivative.
    sideways = np.zeros(12)
    sideways[1] = 0.2
    assert np.all(np.isfinite(plant.derivatives(sideways, u)))
    with pytest.raises(qc.ModelDomainError, match="u_r = w_r = 0"):
        plant.jacobian(sideways, u)


def test_simulation_reaching_the_complex_damping_names_time_and_state() -> None:
    # Full reverse thrust from a slow start: u turns negative and u + v^2 < 0.
    x0 = np.zeros(12)
    x0[0], x0[8] = 0.3, 10.0
    with pytest.raises(qc.ModelDomainError, match=r"at t = .* s: .*complex.*state: u="):
        qc.simulate(qc.Remus100(), x0, 60.0, dq_rel=1e-3, dq_min=1e-6, u0=np.array([0.0, 0.0, -1525.0]))


def test_bad_arguments() -> None:
    plant = qc.Remus100()
    with pytest.raises(ValueError, match="expected 12"):
        plant.derivatives(np.zeros(11), np.zeros(3))
    with pytest.raises(ValueError, match="expected 3"):
        plant.derivatives(np.zeros(12), np.zeros(6))
    with pytest.raises(ValueError, match="not finite"):
        plant.derivatives(np.full(12, np.nan), np.zeros(3))
    with pytest.raises(ValueError, match="current_speed = -0.5 m/s is negative"):
        qc.Remus100(current_speed=-0.5)
    with pytest.raises(ValueError, match="current_direction = nan is not finite"):
        qc.Remus100(0.5, float("nan"))


def test_names_units_limits_and_current() -> None:
    plant = qc.Remus100(current_speed=0.5, current_direction=0.3, current_vertical=-0.02)
    assert plant.name == "Remus100"
    assert (plant.n_states, plant.n_inputs) == (12, 3)
    assert plant.state_names == ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
    assert plant.input_names == ["delta_r", "delta_s", "n"]
    assert plant.input_units == ["rad", "rad", "rpm"]
    assert (plant.current_speed, plant.current_direction, plant.current_vertical) == (0.5, 0.3, -0.02)
    np.testing.assert_array_equal(plant.saturation_upper, [np.deg2rad(20.0), np.deg2rad(20.0), 1525.0])
    np.testing.assert_array_equal(plant.saturation_lower, -plant.saturation_upper)
    assert plant.has_jacobian
    assert repr(plant) == "Remus100(current_speed=0.5, current_direction=0.3, current_vertical=-0.02)"
    assert eval(repr(plant), {"Remus100": qc.Remus100}).current_direction == 0.3
    M = qc.Remus100.mass_matrix
    np.testing.assert_array_equal(M, M.T)


def test_forces_and_mass_matrix_give_the_toolbox_accelerations() -> None:
    # Without current Dnu_c = 0, so nudot = M \ forces row by row.
    x, u, current, ref = _xdot_rows()
    plant = qc.Remus100()
    for i in np.nonzero(np.all(current == 0.0, axis=1))[0]:
        nudot = np.linalg.solve(qc.Remus100.mass_matrix, plant.generalized_forces(x[i], u[i]))
        np.testing.assert_allclose(nudot, ref[i, :6], rtol=1e-12, atol=1e-14)
