"""compare_metrics against signals whose figures are known in closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from qsscontrol.studies import comparison_metrics as cm

TAU, STEP = 2.0, 3.0


def _first_order(dt: float = 1e-3, t_end: float = 60.0) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(0.0, t_end + dt / 2, dt)
    return t, STEP * (1.0 - np.exp(-t / TAU))


def test_first_order_step_iae_and_settling_time() -> None:
    t, y = _first_order()
    m = cm.tracking_metrics(t, y, STEP, band_fraction=0.02)
    # IAE = int_0^T step e^{-t/tau} dt = tau step (1 - e^{-T/tau}); trapezoid error ~ dt^2/12.
    assert m.iae == pytest.approx(TAU * STEP * (1.0 - math.exp(-60.0 / TAU)), rel=1e-6)
    # |y - r| = step e^{-t/tau} <= 0.02 step from t = tau ln(1/0.02), to one sample.
    assert m.settling_time is not None
    assert abs(m.settling_time - TAU * math.log(1 / 0.02)) <= 1e-3
    assert m.overshoot == 0.0 and m.overshoot_percent == 0.0
    assert m.final_error == pytest.approx(-STEP * math.exp(-30.0), abs=1e-15)


def test_second_order_overshoot() -> None:
    zeta, wn = 0.3, 1.0
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0.0, 60.0, 1e-4)
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    m = cm.tracking_metrics(t, y, 1.0)
    assert m.overshoot_percent == pytest.approx(100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2)), rel=1e-6)


def test_never_settles_and_zero_step_needs_a_band() -> None:
    t = np.linspace(0, 10, 101)
    assert cm.tracking_metrics(t, np.sin(t) + 5, 0.0, band=0.1).settling_time is None
    with pytest.raises(ValueError, match="zero step needs an explicit band"):
        cm.tracking_metrics(t, np.zeros_like(t), 0.0)


def test_travel_reversals_of_a_sine() -> None:
    f, t_end = 0.5, 10.0
    t = np.linspace(0.0, t_end, 100001)
    u = 0.2 * np.sin(2 * math.pi * f * t)
    # Travel of a sine of amplitude a over whole periods: 4 a per period.
    assert cm.travel(u) == pytest.approx(4 * 0.2 * f * t_end, rel=1e-8)
    # Extrema at t = (2k + 1) / (4 f): 10 inside (0, 10).
    assert cm.rate_reversals(u) == 2 * f * t_end


def test_reversals_ignore_holds_and_deadband() -> None:
    # up, hold, up, a 1e-12 wobble down and up, down, down.
    u = np.array([0.0, 1.0, 1.0, 2.0, 2.0 - 1e-12, 2.0, 1.0, 0.0])
    assert cm.rate_reversals(u) == 3  # the wobble counts as two reversals
    assert cm.rate_reversals(u, deadband=1e-9) == 1  # a hold is no reversal; the wobble is ignored


def test_time_at_limits_is_sample_and_hold() -> None:
    t = np.arange(0.0, 10.01, 0.5)
    u = np.where((t >= 2.0) & (t < 5.0), 1.0, 0.0)
    u = np.where(t >= 8.0, -1.0, u)
    # At the upper limit on [2, 5) (6 samples of 0.5 s), at the lower from 8 s to the end (2 s).
    assert cm.time_at_limits(t, u, -1.0, 1.0) == pytest.approx(5.0)
    m = cm.actuator_metrics(t, u, -1.0, 1.0)
    assert m.fraction_at_limits == pytest.approx(0.5)
    assert m.travel == pytest.approx(3.0) and m.rate_reversals == 1  # 0 -> 1 -> 0 -> -1 and m.max_abs == 1.0
    with pytest.raises(ValueError, match="must exceed lower"):
        cm.time_at_limits(t, u, 1.0, 1.0)


def test_energy_proxy_of_a_ramp() -> None:
    # n = a t: int_0^T (a t / n0)^3 dt = a^3 T^4 / (4 n0^3); trapezoid error ~ dt^2.
    a, t_end, n0 = 100.0, 12.0, 1000.0
    t = np.linspace(0.0, t_end, 120001)
    assert cm.energy_proxy(t, a * t, n0) == pytest.approx(a**3 * t_end**4 / (4 * n0**3), rel=1e-8)
    assert cm.energy_proxy(t, np.full_like(t, -n0), n0) == pytest.approx(t_end)
    with pytest.raises(ValueError, match="reference_speed must be > 0"):
        cm.energy_proxy(t, t, 0.0)


def test_update_metrics_from_count_or_times() -> None:
    m = cm.update_metrics(6000, 300.0)
    assert m.update_rate_hz == 20.0 and m.mean_interval_s == pytest.approx(0.05)
    assert cm.update_metrics(np.arange(0.0, 300.0, 0.05), 300.0).updates == 6000
    assert cm.update_metrics(0, 1.0).mean_interval_s is None
    with pytest.raises(ValueError, match="duration must be > 0"):
        cm.update_metrics(1, 0.0)


def test_bad_times() -> None:
    with pytest.raises(ValueError, match="non-decreasing"):
        cm.tracking_metrics([0.0, 2.0, 1.0], [0, 1, 2], 1.0)


def test_run_metrics_agree_with_the_analysis_of_a_run() -> None:
    # On a RunResult the table's figures are the package's existing definitions (analysis.py).
    import qsscontrol as qc
    from qsscontrol.results import analysis

    s = qc.paper_scenario()
    s.t_end = 30.0
    result = qc.run(s)
    m = cm.run_metrics(result)
    for label, iae in analysis.iae_per_term(result).items():
        assert m["terms"][label]["iae"] == iae
    usage = analysis.actuator_usage(result)
    for name, u in usage.items():
        assert m["inputs"][name]["travel"] == pytest.approx(u.travel, rel=1e-15)
        assert m["inputs"][name]["time_at_limits"] == pytest.approx(u.time_at_limit, rel=1e-15, abs=1e-15)
    n = result.input("n")
    assert m["energy_proxy"] == pytest.approx(cm.energy_proxy(result.t, n), rel=1e-15)
    assert m["updates"]["updates"] == result.stats["control_calculations"]
    assert m["updates"]["update_rate_hz"] == pytest.approx(result.stats["control_calculations"] / 30.0)
