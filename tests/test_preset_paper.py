"""The paper preset against the paper's own numbers, typed from its section 4 (not from the code).

Source: /work/shared/paper/objective-directed-control-auv.txt, section 4 (eq. 22 and the
paragraph after it: input order, +-20 deg, 0..1500 rpm), section 4.1 (objectives, actuator
sets, rate limits, P) and section 4.2 (the manoeuvre: dive 20 m, turn 0.9 rad, 1.1 -> 1.5 m/s).
The start at trim and u_f = the trim rpm of u_r are this preset's reading of the paper's
"straight level flight" and "feed-forward term" (u = pi n / 2500 in steady straight flight).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc

PAPER_TOML = Path(__file__).resolve().parent.parent / "scenarios" / "paper.toml"

# Eq. (22): u = [delta_r, delta_s, delta_b, delta_bs, delta_bp, n].
PAPER_INPUTS = ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"]
# Section 4.1: u_dot_max = -u_dot_min = [0.2 0.4 0.2 0.4 0.4 1.2] (rad/s, rpm/s).
PAPER_RATE_LIMITS = [0.2, 0.4, 0.2, 0.4, 0.4, 1.2]
# Section 4.1: P = diag([0.2 0.1 0.2 0.1 0.1 0.001]).
PAPER_P = [0.2, 0.1, 0.2, 0.1, 0.1, 0.001]
# Section 4: "All control planes saturates at +-20 deg and the propeller can run at between
# 0 and 1500 RPM".
PLANE_LIMIT = np.deg2rad(20.0)
SHAFT_LIMITS = (0.0, 1500.0)
# Section 4.1: v1 = 10 (u - u_r)^2 on {n}; v2 = 2 (psi_r - psi)^2 on {delta_r, delta_b};
# v3 = (z - z_r)^2 + 3 q^2 on {delta_s, delta_bs, delta_bp}. Section 4.2: dive 20 m, turn
# 0.9 rad, surge 1.1 -> 1.5 m/s.
U_START, U_REF, DIVE, PSI_REF = 1.1, 1.5, 20.0, 0.9


def _preset_and_file() -> list[tuple[str, qc.Scenario]]:
    return [("paper_scenario()", qc.paper_scenario()), ("scenarios/paper.toml", qc.Scenario.from_toml(PAPER_TOML))]


@pytest.mark.parametrize(("source", "s"), _preset_and_file(), ids=["preset", "toml"])
def test_inputs_limits_rates_and_P_are_the_papers(source: str, s: qc.Scenario) -> None:
    assert list(qc.NpsAuv().input_names) == PAPER_INPUTS, source
    np.testing.assert_array_equal(s.rate_limit, PAPER_RATE_LIMITS)
    np.testing.assert_array_equal(s.P, np.diag(PAPER_P))
    np.testing.assert_allclose(s.lower, [-PLANE_LIMIT] * 5 + [SHAFT_LIMITS[0]], rtol=1e-15, atol=0)
    np.testing.assert_allclose(s.upper, [PLANE_LIMIT] * 5 + [SHAFT_LIMITS[1]], rtol=1e-15, atol=0)


@pytest.mark.parametrize(("source", "s"), _preset_and_file(), ids=["preset", "toml"])
def test_objectives_weights_and_actuator_sets_are_the_papers(source: str, s: qc.Scenario) -> None:
    speed, heading, depth = (s.objective(name) for name in ("speed", "heading", "depth"))
    assert len(s.objectives) == 3, source
    assert (speed.states, speed.weights, speed.actuators) == (["u"], [10.0], ["n"])
    assert (heading.states, heading.weights, heading.actuators) == (["psi"], [2.0], ["delta_r", "delta_b"])
    assert (depth.states, depth.weights) == (["z", "q"], [1.0, 3.0])
    assert depth.actuators == ["delta_s", "delta_bs", "delta_bp"]
    # Eq. (19): the sets are disjoint and, in the paper's case, cover every input.
    owned = speed.actuators + heading.actuators + depth.actuators
    assert sorted(owned) == sorted(PAPER_INPUTS)


@pytest.mark.parametrize(("source", "s"), _preset_and_file(), ids=["preset", "toml"])
def test_the_manoeuvre_and_its_start_are_the_papers(source: str, s: qc.Scenario) -> None:
    names = list(qc.NpsAuv().state_names)
    x0 = dict(zip(names, s.x0))
    # Straight level flight at 1.1 m/s: every other velocity, rate and angle zero.
    assert x0["u"] == U_START, source
    assert all(x0[k] == 0.0 for k in ["v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y"])
    assert s.objective("speed").reference("u") == U_REF
    assert s.objective("heading").reference("psi") == PSI_REF
    assert s.objective("depth").reference("z") == x0["z"] + DIVE
    assert s.objective("depth").reference("q") == 0.0
    assert s.t_end == 300.0  # the paper's figures 5-7 span 300 s
    # Planes at zero; n at the trim rpm of 1.1 m/s, u_f at that of 1.5 m/s.
    np.testing.assert_array_equal(s.u0[:5], 0.0)
    assert s.u0[5] == pytest.approx(2500 * U_START / np.pi, rel=1e-15)
    np.testing.assert_array_equal(s.u_f[:5], 0.0)
    assert s.u_f[5] == pytest.approx(2500 * U_REF / np.pi, rel=1e-15)
    # "approximated using the first n terms, where n is the number of states" (section 3.1):
    # 0 stands for n.
    assert s.controller.series_terms == 0
    assert not s.reference_changes and not s.faults and not s.reallocations and not s.guidance.waypoints
