"""The NPS AUV II plant from Python: reference values, QSS2 open loop, trim and errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import qsscontrol as qc

TOOLBOX_TO_PAPER = [0, 1, 2, 4, 3, 5]  # toolbox inputs r, s, b, bp, bs, n -> paper r, s, b, bs, bp, n


def test_reference_rows_vectorised(reference_dir) -> None:
    data = np.loadtxt(reference_dir / "npsauv_xdot.csv", delimiter=",", skiprows=1)
    x, u_toolbox, xdot = data[:, :12], data[:, 12:18], data[:, 18:30]
    u = u_toolbox[:, TOOLBOX_TO_PAPER]
    got = qc.NpsAuv().derivatives(x, u)
    assert got.shape == (216, 12)
    assert np.all(np.abs(got - xdot) <= 1e-12 * np.maximum(1.0, np.abs(xdot)))


def _openloop(reference_dir):
    data = np.loadtxt(reference_dir / "npsauv_openloop.csv", delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1:13], data[0, 13:19][TOOLBOX_TO_PAPER]


def test_open_loop_converges_with_the_quantum(reference_dir) -> None:
    t, x_ref, u = _openloop(reference_dir)
    plant = qc.NpsAuv()
    quanta = [1e-3, 3e-4, 1e-4, 3e-5, 1e-5]
    scale = np.array([1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1]) * 1e-3
    errors, counts, rates = [], [], []
    for dq in quanta:
        r = qc.simulate(plant, x_ref[0], t[-1], dq_rel=dq, dq_min=dq * scale, u0=u, sample_times=t)
        errors.append(np.abs(r.x - x_ref).max(axis=0))
        counts.append(r.requantizations)
        rates.append(r.requantizations / t[-1])
    errors = np.array(errors)
    worst = errors.max(axis=1)
    slope = np.polyfit(np.log(quanta), np.log(worst), 1)[0]
    assert slope == pytest.approx(1.0, abs=0.2), worst
    count_slope = np.polyfit(np.log(quanta), np.log(counts), 1)[0]
    assert count_slope == pytest.approx(-0.5, rel=0.1), counts
    at_1e4 = quanta.index(1e-4)
    assert errors[at_1e4][8] < 1e-3  # z at dq_rel = 1e-4
    assert errors[at_1e4][11] < 1e-4  # psi


def test_trim_holds_straight_level_flight_for_300_s() -> None:
    x0 = np.zeros(12)
    x0[0], x0[8] = 1.1, 10.0
    u0 = np.array([0, 0, 0, 0, 0, qc.NpsAuv.trim_rpm(1.1)])
    plant = qc.NpsAuv()
    np.testing.assert_array_equal(plant.derivatives(x0, u0)[:6], np.zeros(6))
    r = qc.simulate(plant, x0, 300.0, dq_rel=1e-4, dq_min=1e-6, u0=u0, sample_times=np.linspace(0, 300, 31))
    np.testing.assert_allclose(r.x[:, 0], 1.1, atol=1e-9)
    np.testing.assert_allclose(r.x[:, 1:6], 0.0, atol=1e-9)
    np.testing.assert_allclose(r.x[:, 6], 1.1 * r.t, atol=1e-6)
    np.testing.assert_allclose(r.x[:, 8:], np.tile([10.0, 0, 0, 0], (len(r.t), 1)), atol=1e-9)


def test_perturbed_trim_returns_to_straight_level_flight() -> None:
    # The trim test above starts at an exact equilibrium; this one shows it is attracting:
    # with the planes at zero and n at trim, the vehicle is passively stable.
    x0 = np.zeros(12)
    x0[0], x0[8] = 1.1, 10.0
    x0[[1, 2]] = 0.05  # v, w
    x0[[3, 4, 5]] = 0.02  # p, q, r
    x0[[9, 10]] = 0.05  # phi, theta
    u0 = np.array([0, 0, 0, 0, 0, qc.NpsAuv.trim_rpm(1.1)])
    plant, dq_min = qc.NpsAuv(), qc.NpsAuv.default_dq_min(1e-4)
    r = qc.simulate(plant, x0, 300.0, dq_rel=1e-4, dq_min=dq_min, u0=u0, sample_times=np.linspace(0.0, 300.0, 1201))
    disturbed = [1, 2, 3, 4, 5, 9, 10]  # v, w, p, q, r, phi, theta
    assert np.abs(r.x[r.t <= 10][:, disturbed]).max() > 0.01  # the start is far from trim
    late = r.t >= 250.0
    # Against a tight integration of the same model: the exact motion has decayed to below 1e-7
    # by 250 s, and QSS2 stays within Kofman's global error bound |V| |Re(L)^-1 L| |V^-1| dQ of
    # the linearisation at trim (tests/test_qss2.py, test 1), which is what holds this close
    # to trim (the perturbation is 1e-7, its square negligible). The u, v, w, p, q, r, phi,
    # theta block does not depend on x, y, z or psi, so the bound is taken on that block
    # (its eigenvalues have Re < 0). Measured: 0.07-0.23 of the bound.
    exact = solve_ivp(lambda _t, x: plant.derivatives(x, u0), [0.0, 300.0], x0, method="DOP853", rtol=1e-10,
                      atol=1e-14, t_eval=r.t[late]).y.T
    dynamic = [0, 1, 2, 3, 4, 5, 9, 10]
    trim = np.r_[1.1, np.zeros(7), 10.0, 0.0, 0.0, 0.0]
    quanta = np.maximum(dq_min, 1e-4 * np.abs(trim))  # dQ_i = max(dQmin_i, dQrel |x_i|) near trim
    A, _ = plant.jacobian(trim, u0)
    assert not A[np.ix_(dynamic, [6, 7, 8, 11])].any()
    eigenvalues, V = np.linalg.eig(A[np.ix_(dynamic, dynamic)])
    assert np.all(eigenvalues.real < 0)
    amplification = np.abs(np.diag(eigenvalues / eigenvalues.real))
    bound = (np.abs(V) @ amplification @ np.abs(np.linalg.inv(V)) @ quanta[dynamic]).real
    bound_of = dict(zip(dynamic, bound))
    error = np.abs(r.x[late][:, disturbed] - exact[:, disturbed]).max(axis=0)
    np.testing.assert_array_less(error, [bound_of[i] for i in disturbed])
    assert np.abs(exact[:, disturbed]).max() < 1e-7
    np.testing.assert_allclose(r.x[late, 0], 1.1, atol=1e-4)  # back to the trim speed


def _crossflow_singular_state() -> np.ndarray:
    """v, w not both zero, but the local cross-flow vl = v + x_k r, wl = w - x_k q zero at node 7."""
    length = 5.3
    x_k = -length / 2 + 7 * (length / 10)  # 1.06 m, computed as the model computes its nodes
    q, r = 0.05, 0.1
    x = np.zeros(12)
    x[0], x[8] = 1.1, 10.0
    x[4], x[5] = q, r
    x[1], x[2] = -x_k * r, x_k * q  # v, w
    return x


@pytest.mark.parametrize("variant", ["toolbox", "corrected_crossflow"])
def test_crossflow_zero_at_a_strip_raises_model_domain_error(variant: str) -> None:
    x = _crossflow_singular_state()
    u = np.array([0, 0, 0, 0, 0, qc.NpsAuv.trim_rpm(1.1)])
    plant = qc.NpsAuv(variant)
    with pytest.raises(qc.ModelDomainError, match=r"cross-flow speed Ucf\(x_k\) = 0 at the strip x_k = 1\.06"):
        plant.derivatives(x, u)
    with pytest.raises(qc.ModelDomainError, match="cross-flow"):
        plant.jacobian(x, u)
    # Off the strip by a hair, the model is defined again (the singular set has measure zero).
    x[1] += 1e-9
    assert np.all(np.isfinite(plant.derivatives(x, u)))


def _central_differences(f, z: np.ndarray) -> np.ndarray:
    columns = []
    for k in range(len(z)):
        h = 1e-6 * max(1.0, abs(z[k]))
        up, down = z.copy(), z.copy()
        up[k] += h
        down[k] -= h
        columns.append((f(up) - f(down)) / (2 * h))
    return np.column_stack(columns)


def test_jacobian_agrees_with_central_differences(reference_dir) -> None:
    data = np.loadtxt(reference_dir / "npsauv_xdot.csv", delimiter=",", skiprows=1)
    plant = qc.NpsAuv()
    # 20 of the random rows: every plane strictly inside +-20 deg, so no clip kink in the way.
    for row in data[0:200:10]:
        x, u = row[:12], row[12:18][TOOLBOX_TO_PAPER]
        A, B = plant.jacobian(x, u)
        A_fd = _central_differences(lambda xx: plant.derivatives(xx, u), x)
        B_fd = _central_differences(lambda uu: plant.derivatives(x, uu), u)
        # Central differences with h = 1e-6 are good to ~1e-10 here (measured 3e-10 at worst).
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(B[:, :5], B_fd[:, :5], rtol=1e-6, atol=1e-8)
        # Per rpm the entries are ~1e-5: compare the n column on its own scale.
        np.testing.assert_allclose(B[:, 5], B_fd[:, 5], rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize(
    ("x_change", "u_change", "message"),
    [
        ({0: 0.0}, {}, "u = 0"),
        ({10: np.pi / 2}, {}, "theta"),
        ({0: 0.1}, {5: -1500.0}, "complex"),
    ],
)
def test_singularities_raise_model_domain_error(x_change, u_change, message) -> None:
    x = np.zeros(12)
    x[0] = 1.1
    u = np.zeros(6)
    u[5] = 800.0
    for k, v in x_change.items():
        x[k] = v
    for k, v in u_change.items():
        u[k] = v
    with pytest.raises(qc.ModelDomainError, match=message):
        qc.NpsAuv().derivatives(x, u)


def test_simulation_reaching_a_singularity_names_time_and_state() -> None:
    # Propeller stopped and reversed hard from a slow start: the thrust factor turns complex.
    x0 = np.zeros(12)
    x0[0] = 0.3
    u0 = np.array([0, 0, 0, 0, 0, -1500.0])
    with pytest.raises(qc.ModelDomainError, match=r"at t = .* s: .*state: u="):
        qc.simulate(qc.NpsAuv(), x0, 100.0, dq_rel=1e-3, dq_min=1e-5, u0=u0)


def test_bad_sizes_and_values() -> None:
    plant = qc.NpsAuv()
    with pytest.raises(ValueError, match="expected 12"):
        plant.derivatives(np.zeros(11), np.zeros(6))
    with pytest.raises(ValueError, match="not finite"):
        plant.derivatives(np.full(12, np.nan), np.zeros(6))
    with pytest.raises(ValueError, match="variant"):
        qc.NpsAuv("bogus")


def test_names_units_and_limits() -> None:
    plant = qc.NpsAuv()
    assert plant.state_names == ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
    assert plant.input_names == ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"]
    assert plant.input_units[5] == "rpm"
    np.testing.assert_allclose(plant.input_upper, [np.radians(20)] * 5 + [1500])
    np.testing.assert_allclose(plant.input_lower, [-np.radians(20)] * 5 + [0])
