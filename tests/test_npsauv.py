"""The NPS AUV II plant from Python: reference values, QSS2 open loop, trim and errors."""

from __future__ import annotations

import numpy as np
import pytest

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
