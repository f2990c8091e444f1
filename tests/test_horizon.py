"""Gamma exact for every allowed horizon, the adaptive horizon rule, and angle handling.

References: scipy.linalg.expm of the augmented matrix [[A, B], [0, 0]] (Gamma(tau) is its
top-right block at tau), and bisection on it for the sign changes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.results.analysis import trim_point
from qsscontrol.scenario.validation import HORIZON_LONGEST_CAP

Z, Q, PSI, PHI, THETA = 8, 4, 11, 9, 10
STERN, RUDDER, BOW_TB, BOW_S, BOW_P, N = 1, 0, 2, 3, 4, 5
PLANT = _core.NpsAuv()


def scipy_gamma(A: np.ndarray, B: np.ndarray, tau: float) -> np.ndarray:
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * tau, B * tau
    return expm(M)[:n, n:]


def visited_points() -> list[tuple[np.ndarray, np.ndarray]]:
    """Trim from 0.5 to 1.8 m/s, and states of the paper's run (diving, turning, levelling)."""
    points = [trim_point(u) for u in (0.5, 0.9, 1.1, 1.5, 1.8)]
    s = qc.paper_scenario()
    s.t_end = 120.0
    r = qc.run(s)
    for t in (5.0, 20.0, 45.0, 80.0, 120.0):
        k = int(np.searchsorted(r.t, t))
        points.append((r.x[k], r.u[k]))
    return points


POINTS = visited_points()


@pytest.mark.parametrize("point", range(len(POINTS)))
def test_gamma_is_exact_from_a_millisecond_to_the_largest_cap(point: int) -> None:
    x, u = POINTS[point]
    A, B = PLANT.jacobian(x, u)
    for tau in np.geomspace(1e-3, HORIZON_LONGEST_CAP, 25):
        reference = scipy_gamma(A, B, float(tau))
        ours = _core.gamma_exact(A, B, float(tau))
        assert np.linalg.norm(ours - reference) <= 1e-10 * np.linalg.norm(reference), tau


def test_objective_rows_of_gamma_are_exact() -> None:
    x, u = POINTS[6]
    A, B = PLANT.jacobian(x, u)
    E = np.zeros((3, 12))
    E[0, 0], E[1, PSI], E[2, Z], E[2, Q] = 20.0, -3.1, 12.0, 0.4
    for tau in (1e-3, 0.05, 1.8, 7.3, 60.0, 600.0):
        reference = E @ scipy_gamma(A, B, tau)
        ours = _core.gamma_exact(A, B, tau, E)
        for row in range(3):
            assert np.linalg.norm(ours[row] - reference[row]) <= 1e-10 * np.linalg.norm(reference[row]), (tau, row)


def test_the_series_the_controller_used_to_take_is_far_off_at_long_horizons() -> None:
    # The figures at trim (1.1 m/s): Gamma[z, delta_s] = 14.97 at 20 s, 29.5 at 30 s;
    # the 12-term series gives 95.0 and 14,054.
    A, B = PLANT.jacobian(*trim_point(1.1))
    for tau, exact in ((20.0, 14.97), (30.0, 29.5)):
        assert scipy_gamma(A, B, tau)[Z, STERN] == pytest.approx(exact, rel=2e-3)
        assert _core.gamma_exact(A, B, tau)[Z, STERN] == pytest.approx(scipy_gamma(A, B, tau)[Z, STERN], rel=1e-10)
        assert abs(_core.gamma(A, B, tau, 12)[Z, STERN]) > 3 * exact


def sign_change(A: np.ndarray, B: np.ndarray, state: int, inp: int, lo: float = 0.05, hi: float = 10.0) -> float:
    """The horizon where scipy's Gamma[state, inp] turns to its sign at `hi` (one crossing)."""
    sign_hi = np.sign(scipy_gamma(A, B, hi)[state, inp])
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        if np.sign(scipy_gamma(A, B, mid)[state, inp]) == sign_hi:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)


DEPTH = ([Z, Q], [STERN, BOW_S, BOW_P])


@pytest.mark.parametrize("speed, crossing", [(0.5, 3.68), (0.9, 1.96), (1.1, 1.60), (1.5, 1.17)])
def test_the_stern_plane_takes_the_diving_sign_later_as_the_vehicle_slows(speed: float, crossing: float) -> None:
    A, B = PLANT.jacobian(*trim_point(speed))
    tau_c = sign_change(A, B, Z, STERN)
    assert tau_c == pytest.approx(crossing, abs=0.01)  # the measured crossings
    # The adaptive depth horizon: T = 1.8 s, or 1.125 tau_c once that is longer, rounded up to
    # the ladder step 1.8 / 32 s (never shorter than the sign change, never much longer).
    tau = _core.adaptive_horizons(A, B, [DEPTH[0]], [DEPTH[1]], 1.8, 60.0)[0]
    step = 1.8 / 32
    expected = max(1.8, 1.125 * tau_c)
    # The settled multiple is at most one step past tau_c, and the product is rounded up a step.
    assert expected - 1e-9 <= tau <= max(1.8, 1.125 * (tau_c + step) + step) + 1e-9, (tau, expected)
    # The bow planes' effect on depth has its long-run sign from T on: they alone keep T.
    assert _core.adaptive_horizons(A, B, [DEPTH[0]], [[BOW_S, BOW_P]], 1.8, 60.0)[0] == pytest.approx(1.8)


def test_the_margin_is_where_the_response_recovers_its_wrong_way_excursion() -> None:
    # Gamma[z, delta_s] first moves z the wrong way (the plane's direct heave force) by U; it
    # has recovered a movement of U the right way at 1.13 tau_c at every trim speed: the rule's
    # factor 1.125. At 1.1 m/s that is 1.81 s, the fixed horizon the paper's run was tuned to.
    taus = np.arange(0.01, 6.0, 0.01)
    for speed in (0.5, 0.9, 1.1, 1.5, 1.8):
        A, B = PLANT.jacobian(*trim_point(speed))
        g = np.array([scipy_gamma(A, B, t)[Z, STERN] for t in taus])
        undershoot = -g.min()
        recovered = taus[np.argmax(g >= undershoot)]
        tau_c = sign_change(A, B, Z, STERN)
        assert 1.11 < recovered / tau_c < 1.15, speed
        if speed == 1.1:
            assert recovered == pytest.approx(1.8, abs=0.02)


def test_rates_whose_response_dies_away_do_not_set_the_horizon() -> None:
    # q's response to a held stern plane decays to zero: no long-run sign, no say in tau.
    A, B = PLANT.jacobian(*trim_point(0.9))
    assert abs(scipy_gamma(A, B, 57.6)[Q, STERN]) < 0.05 * np.abs([scipy_gamma(A, B, t)[Q, STERN] for t in (1, 2, 4)]).max()
    assert _core.adaptive_horizons(A, B, [[Q]], [[STERN]], 1.8, 60.0)[0] == pytest.approx(1.8)


def test_the_horizon_never_passes_the_cap() -> None:
    A, B = PLANT.jacobian(*trim_point(0.5))
    # Cap 3 s: the grid is 1.8 s only (1.8 * 2 > 3); the sign settles later, so tau is the cap of the grid.
    assert _core.adaptive_horizons(A, B, [DEPTH[0]], [DEPTH[1]], 1.8, 3.0)[0] == pytest.approx(1.8)
    assert _core.adaptive_horizons(A, B, [DEPTH[0]], [DEPTH[1]], 1.0, 4.0)[0] <= 4.0


def test_the_paper_run_records_its_horizons_per_objective() -> None:
    d = _core.paper_scenario()
    assert d.horizon.policy == "adaptive"
    r = _core.run_scenario(d)
    per_objective = r["objective_horizons"][1:]  # 0 before the first calculation
    assert per_objective.shape[1] == 3
    assert np.array_equal(r["horizon"][1:], per_objective.max(axis=1))
    assert per_objective.min() == pytest.approx(1.8) and per_objective.max() <= 57.6
    # Speed and heading keep T; depth takes longer horizons while the dive slows the vehicle.
    assert np.all(per_objective[:, :2] == 1.8)
    assert per_objective[:, 2].max() > 1.8


def test_an_adaptive_grid_too_wide_is_refused_by_name() -> None:
    s = qc.paper_scenario()
    s.horizon.length = 1e-12
    with pytest.raises(qc.ScenarioError, match="horizon.length: the adaptive horizon's grid"):
        s.validate()
    d = s.to_core()
    with pytest.raises(_core.ScenarioValueError, match=r"^scenario: horizon\.length: the adaptive horizon's grid "
                       "doubles from length to max_length at most 40 times"):
        _core.ScenarioRun(d)


def test_adaptive_needs_the_exact_gamma() -> None:
    s = qc.paper_scenario()
    s.controller.series_terms = 12
    with pytest.raises(qc.ScenarioError, match="controller.series_terms"):
        s.validate()
    s.horizon.policy = "at_least"
    s.validate()


def test_the_old_horizon_policies_remain() -> None:
    s = qc.paper_scenario()
    s.t_end = 30.0
    for policy in ("literal", "fixed", "at_least"):
        s.horizon.policy = policy
        r = qc.run(s)
        tau = r.horizon[r.horizon > 0]
        if policy == "fixed":
            assert np.all(tau == 1.8)
        if policy == "at_least":
            assert tau.min() == 1.8
        if policy == "literal":
            assert np.median(tau) < 0.5


# ---------------------------------------------------------------------------------- angles


def test_angles_and_references_outside_one_turn_are_accepted_and_normalised() -> None:
    s = qc.paper_scenario()
    s.t_end = 5.0
    s.x0[PSI] = 6.0 + 2 * math.pi
    s.x0[PHI] = -4.0
    s.objective("heading").references = [0.9 - 4 * math.pi]
    s.validate()
    r = qc.run(s)
    assert r.state("psi")[0] == pytest.approx(6.0 - 2 * math.pi, abs=1e-12)
    assert r.state("phi")[0] == pytest.approx(-4.0 + 2 * math.pi, abs=1e-12)
    assert r.references[0, r.reference_labels.index("heading.psi")] == pytest.approx(0.9, abs=1e-12)


def test_the_heading_error_is_wrapped_in_value_and_slope() -> None:
    # psi = 3.0, psi_r = -3.0: the error is 2 pi - 6 = 0.283 rad (turn on, not back by 6 rad);
    # the objective value 2 e^2 recorded by the run is that of the wrapped error.
    s = qc.paper_scenario()
    s.t_end = 0.5
    s.x0[PSI] = 3.0
    s.objective("heading").references = [-3.0]
    r = qc.run(s)
    k = [o.name for o in s.objectives].index("heading")  # objective_values has one column per objective
    e = 3.0 - (-3.0) - 2 * math.pi
    assert r.objective_values[0, k] == pytest.approx(2.0 * e * e, rel=1e-12)
    # With a wrapped error of -0.283 rad (psi must grow, through pi), the rudder turns starboard:
    # the same way as from psi = 0 to psi_r = +0.283 rad.
    s2 = qc.paper_scenario()
    s2.t_end = 0.5
    s2.objective("heading").references = [-e]
    r2 = qc.run(s2)
    assert np.sign(r.u_dot[1, RUDDER]) == np.sign(r2.u_dot[1, RUDDER]) != 0


def test_angle_quanta_do_not_grow_with_the_number_of_turns() -> None:
    # psi enters f only through cos and sin: 0.1 rad and 0.1 + 20 pi are the same vehicle, and
    # with the relative quantum taken from the wrapped angle also the same QSS2 run.
    x0, u0 = trim_point(1.1)
    x0 = x0.copy()
    x0[5] = 0.02  # turning
    runs = []
    for psi0 in (0.1, 0.1 + 20 * math.pi):
        x0[PSI] = psi0
        runs.append(qc.simulate(PLANT, x0, 50.0, dq_rel=1e-3, dq_min=3e-4, u0=u0))
    assert np.array_equal(runs[0].events_per_state, runs[1].events_per_state)


def test_psi_is_unwrapped_and_its_reference_is_shown_on_the_same_branch() -> None:
    # From 3.0 rad to -3.0 rad is a turn of +0.283 rad through pi: psi goes on to 3.283 rad
    # (results show the integrated yaw), and the recorded reference is -3.0 + 2 pi on its branch.
    s = qc.paper_scenario()
    s.t_end = 150.0
    s.x0[PSI] = 3.0
    s.objective("heading").references = [-3.0]
    r = qc.run(s)
    psi = r.state("psi")
    reference = r.references[:, r.reference_labels.index("heading.psi")]
    assert psi.min() > 3.0 - 0.05 and psi[-1] == pytest.approx(-3.0 + 2 * math.pi, abs=0.02)
    assert np.allclose(reference[psi > math.pi], -3.0 + 2 * math.pi, atol=1e-12)
    assert np.abs(psi - reference).max() < math.pi
