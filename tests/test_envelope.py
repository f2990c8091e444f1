"""The operating envelope: every scenario of scenarios/envelope/ with the same default settings.

Each case must, by the end of its run, hold depth within 0.5 m and heading within 0.02 rad (the
wrapped error) over the last 100 s, never rise above the surface (z >= 0) and keep
|theta| <= 40 deg and |phi| <= 10 deg. The cases the defaults cannot fly within these limits are
listed in KNOWN_LIMITS with the criteria they miss (measured, and explained in the README); their
tests assert exactly that failure mode, so a change that fixes or worsens them shows.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc

ENVELOPE = Path(__file__).resolve().parent.parent / "scenarios" / "envelope"
CASES = sorted(p.stem for p in ENVELOPE.glob("*.toml"))

DEPTH_BAND = 0.5  # [m]
HEADING_BAND = 0.02  # [rad]
HOLD = 100.0  # [s], the end of the run over which both must hold
MAX_PITCH = np.radians(40.0)
MAX_ROLL = np.radians(10.0)

# Cases the defaults cannot fly within the limits, with the criteria they miss: none since the
# envelope guard. Without it the paper's depth objective, (z - z_r)^2 + 3 q^2, which has no
# pitch term, pitched the vehicle past 40 deg in the 20 m dives at 1.5 and 1.8 m/s (see
# test_without_the_envelope_guard_the_fast_dives_pitch_past_40_deg and the README).
KNOWN_LIMITS: dict[str, set[str]] = {}


@dataclass
class Outcome:
    depth_error: float  # largest |z - z_r| over the last HOLD s [m]
    heading_error: float  # largest wrapped |psi - psi_r| over the last HOLD s [rad]
    shallowest: float  # smallest z [m]
    pitch: float  # largest |theta| [rad]
    roll: float  # largest |phi| [rad]

    def failed(self) -> set[str]:
        checks = {
            "depth": self.depth_error <= DEPTH_BAND,
            "heading": self.heading_error <= HEADING_BAND,
            "surface": self.shallowest >= 0.0,
            "pitch": self.pitch <= MAX_PITCH,
            "roll": self.roll <= MAX_ROLL,
        }
        return {name for name, ok in checks.items() if not ok}


def wrapped(angle: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * angle))


def fly(case: str) -> tuple[qc.Scenario, qc.RunResult, Outcome]:
    s = qc.Scenario.from_toml(ENVELOPE / f"{case}.toml")
    r = qc.run(s)
    # The final references: the recorded ones at the last sample (reference changes move them).
    z_ref = r.references[-1, r.reference_labels.index("depth.z")]
    psi_ref = r.references[-1, r.reference_labels.index("heading.psi")]
    last = r.t >= r.t[-1] - HOLD
    outcome = Outcome(
        depth_error=float(np.abs(r.state("z")[last] - z_ref).max()),
        heading_error=float(np.abs(wrapped(r.state("psi")[last] - psi_ref)).max()),
        shallowest=float(r.state("z").min()),
        pitch=float(np.abs(r.state("theta")).max()),
        roll=float(np.abs(r.state("phi")).max()),
    )
    return s, r, outcome


def test_the_matrix_is_complete() -> None:
    # Start speeds, heading changes, the 6.0 rad start, depth changes, speed steps, combinations.
    expected = {"speed_0.6", "speed_0.9", "speed_1.1", "speed_1.5", "speed_1.8", "heading_-3.0", "heading_-1.5",
                "heading_+0.9", "heading_+3.0", "psi0_6.0", "depth_-8", "depth_+5", "depth_+20", "depth_+40",
                "speed_up", "speed_down"}
    assert expected <= set(CASES)
    assert len(set(CASES) - expected) >= 4  # combinations
    assert set(KNOWN_LIMITS) <= set(CASES)


def test_every_case_uses_the_default_controller_settings() -> None:
    preset = qc.paper_scenario()
    for case in CASES:
        s = qc.Scenario.from_toml(ENVELOPE / f"{case}.toml")
        assert (s.horizon.policy, s.horizon.length, s.horizon.max_length, s.controller.series_terms) == (
            preset.horizon.policy, preset.horizon.length, preset.horizon.max_length, preset.controller.series_terms), case
        assert (s.controller.boundary_layer, s.controller.gradient, s.controller.envelope_guard) == (
            preset.controller.boundary_layer, preset.controller.gradient, preset.controller.envelope_guard) == (0.5, "predicted", True), case
        assert np.array_equal(s.P, preset.P) and np.array_equal(s.rate_limit, preset.rate_limit), case
        assert np.array_equal(s.dq_min, preset.dq_min) and s.quantum.dq_rel == preset.quantum.dq_rel, case
        assert [(o.name, o.states, o.weights, o.actuators) for o in s.objectives] == [
            (o.name, o.states, o.weights, o.actuators) for o in preset.objectives], case


@pytest.mark.parametrize("case", CASES)
def test_envelope_case(case: str) -> None:
    _, _, outcome = fly(case)
    assert outcome.failed() == KNOWN_LIMITS.get(case, set()), outcome


def test_a_start_at_6_rad_turns_the_short_way() -> None:
    # 6.0 rad is -0.283 rad: the turn to 0.9 rad is +1.18 rad, not -5.1 rad the long way.
    s, r, _ = fly("psi0_6.0")
    psi = r.state("psi")
    assert psi[0] == pytest.approx(6.0 - 2 * np.pi, abs=1e-12)
    # Never the long way: psi only grows from the start (to a 0.05 rad overshoot past 0.9).
    assert psi.min() > psi[0] - 0.05 and psi.max() < 0.9 + 0.1


def test_a_turn_of_3_rad_either_way_is_the_shortest_turn() -> None:
    # References are normalised to (-pi, pi]; -3.0 and +3.0 rad are turns of 3.0 rad each way.
    for case, direction in (("heading_-3.0", -1.0), ("heading_+3.0", 1.0)):
        _, r, _ = fly(case)
        psi = r.state("psi")
        assert np.sign(psi[np.abs(psi).argmax()]) == direction
        assert np.abs(psi).max() < 3.0 + 0.1, case


def test_without_the_envelope_guard_the_fast_dives_pitch_past_40_deg() -> None:
    # The finding the guard answers: with the guard off, the 20 m dive pitches to 41.3 deg at
    # 1.5 m/s and to 48.8 deg at 1.8 m/s, where the turn at that pitch rolls it to 12.0 deg.
    failed = {}
    for case in ("speed_1.5", "speed_1.8"):
        s = qc.Scenario.from_toml(ENVELOPE / f"{case}.toml")
        s.controller.envelope_guard = False
        r = qc.run(s)
        failed[case] = (np.abs(r.state("theta")).max() > MAX_PITCH, np.abs(r.state("phi")).max() > MAX_ROLL)
        assert len(r.stats["envelope_violations"]) >= 1, case
    assert failed == {"speed_1.5": (True, False), "speed_1.8": (True, True)}


def test_the_guarded_fast_dive_stays_inside_the_pitch_limit() -> None:
    # With the guard the stern plane turns back whenever the free response guard_lookahead
    # horizons ahead passes 40 deg: the dive at 1.8 m/s stays inside the limit, with a margin
    # that grows with the lookahead (one horizon ahead, the dive rides the limit itself).
    _, r, outcome = fly("speed_1.8")
    assert outcome.pitch <= MAX_PITCH
    assert r.stats["envelope_violations"] == []
    s = qc.Scenario.from_toml(ENVELOPE / "speed_1.8.toml")
    s.controller.guard_lookahead = 1.0
    near = qc.run(s)
    assert np.radians(39.0) < np.abs(near.state("theta")).max() <= MAX_PITCH
    assert outcome.pitch < np.abs(near.state("theta")).max()


@pytest.mark.parametrize(("text", "message"), [("[controller]\nenvelope_guard = 1\n", "expected true or false"),
                                               ("[controller]\nenvelope_guard = \"on\"\n", "expected true or false")])
def test_a_bad_envelope_guard_names_the_key(text: str, message: str) -> None:
    with pytest.raises(qc.ScenarioError) as error:
        qc.Scenario.from_toml_string(text, "guard.toml").validate("guard.toml")
    assert error.value.key == "controller.envelope_guard"
    assert message in str(error.value)


def test_envelope_guard_reads_and_round_trips() -> None:
    s = qc.Scenario.from_toml_string("[controller]\nenvelope_guard = false\n")
    assert s.controller.envelope_guard is False
    assert qc.Scenario.from_toml_string(s.to_toml_string()) == s
