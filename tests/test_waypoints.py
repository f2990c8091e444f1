"""Waypoint guidance: the box pattern of scenarios/box.toml, visited in order."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.results import analysis

BOX = Path(__file__).resolve().parent.parent / "scenarios" / "box.toml"


@pytest.fixture(scope="module")
def box() -> qc.RunResult:
    return qc.run(qc.Scenario.from_toml(BOX))


def test_box_is_four_waypoints_at_20_to_30_m(box: qc.RunResult) -> None:
    s = box.scenario
    assert len(s.guidance.waypoints) == 4
    assert all(20.0 <= w.z <= 30.0 for w in s.guidance.waypoints)
    corners = {(w.x, w.y) for w in s.guidance.waypoints}
    assert len(corners) == 4


def test_box_visits_every_waypoint_within_its_acceptance_radius_in_order(box: qc.RunResult) -> None:
    s = box.scenario
    times, distances = box.waypoint_reached_times, box.waypoint_reached_distances
    assert len(times) == len(s.guidance.waypoints) == len(distances)
    assert all(a < b for a, b in zip(times, times[1:]))  # one after the other
    assert all(d <= s.guidance.acceptance_radius for d in distances)
    # The active waypoint only ever steps forward, through each index, to "all reached".
    index = box.waypoint_index
    assert index[0] == 0 and index[-1] == len(s.guidance.waypoints)
    assert np.all(np.diff(index) >= 0)
    assert set(np.unique(index)) == set(range(len(s.guidance.waypoints) + 1))
    # Checked again from the sampled trajectory: at each reached time the vehicle is there.
    position = box.x[:, [6, 7, 8]]
    for k, (w, time) in enumerate(zip(s.guidance.waypoints, times)):
        sample = int(np.argmin(np.abs(box.t - time)))
        assert box.t[sample] == pytest.approx(time, abs=1e-9)
        distance = np.linalg.norm(position[sample] - [w.x, w.y, w.z])
        assert distance == pytest.approx(distances[k], abs=1e-6)
        # Switching happens on the first guidance update inside the radius, not later.
        assert index[sample - 1] == k and index[sample] == k + 1


def test_guidance_sets_the_references_leg_by_leg(box: qc.RunResult) -> None:
    s = box.scenario
    z_ref = box.reference("depth.z")
    for k, w in enumerate(s.guidance.waypoints):
        on_leg = box.waypoint_index == k
        assert np.all(z_ref[on_leg] == w.z)
        assert np.all(box.reference("speed.u")[on_leg] == w.speed)


def _distance_to_legs(plan: np.ndarray, corners: np.ndarray) -> np.ndarray:
    """Horizontal distance of each point to the nearest leg (segment) of the polyline."""
    best = np.full(len(plan), np.inf)
    for a, b in zip(corners[:-1], corners[1:]):
        d = b - a
        s = np.clip((plan - a) @ d / (d @ d), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(plan - (a + s[:, None] * d), axis=1))
    return best


def test_box_path_stays_within_5_m_of_its_legs_after_the_first_corner(box: qc.RunResult) -> None:
    s = box.scenario
    corners = np.array([[0.0, 0.0]] + [[w.x, w.y] for w in s.guidance.waypoints])
    assert np.array_equal(box.x[0, [6, 7]], corners[0])  # the first leg starts where the vehicle does
    times = box.waypoint_reached_times
    after = (box.t >= times[0]) & (box.t <= times[-1])
    distance = _distance_to_legs(box.x[after][:, [6, 7]], corners)
    assert distance.max() < 5.0
    # The turns start in time: the vehicle neither swings out past a corner nor cuts it by 5 m.
    for k, w in enumerate(s.guidance.waypoints[:-1]):
        turn = (box.t >= times[k]) & (box.t <= times[k + 1])
        corner_distance = np.hypot(box.state("x")[turn] - w.x, box.state("y")[turn] - w.y).min()
        assert corner_distance < 5.0 / np.sin(np.pi / 4)  # the bisector's point 5 m from both legs
    # The summary's per-leg figures say the same.
    legs = analysis.cross_track_report(box)
    assert [leg["leg"] for leg in legs] == [0, 1, 2, 3]
    assert max(leg["max_m"] for leg in legs[1:]) < 5.0
    assert all(0 < leg["rms_m"] <= leg["max_m"] for leg in legs)


def test_cross_track_report_by_hand(box: qc.RunResult) -> None:
    """Samples placed by hand around the box: known distances, legs assigned past each bisector."""
    points = [  # (x, y, active waypoint)
        (0.0, 0.0, 0), (50.0, 2.0, 0), (100.0, -1.0, 0),
        (140.0, 1.0, 1),   # already heading for waypoint 1, still nearer leg 0 (1 m) than leg 1 (10 m)
        (154.0, 50.0, 1), (147.0, 100.0, 1),
        (100.0, 152.0, 2),
        (1.0, 50.0, 3),
        (10.0, 0.0, 4),    # all reached: not counted
    ]
    r = dataclasses.replace(
        box,
        t=np.arange(len(points), dtype=float),
        x=np.array([[0, 0, 0, 0, 0, 0, px, py, 20.0, 0, 0, 0] for px, py, _ in points], dtype=float),
        waypoint_index=np.array([k for _, _, k in points], dtype=np.int32),
    )
    legs = analysis.cross_track_report(r)
    assert [leg["samples"] for leg in legs] == [4, 2, 1, 1]
    assert [leg["max_m"] for leg in legs] == pytest.approx([2.0, 4.0, 2.0, 1.0], abs=1e-12)
    assert [leg["rms_m"] for leg in legs] == pytest.approx([np.sqrt(6 / 4), np.sqrt(25 / 2), 2.0, 1.0], abs=1e-12)
    assert [leg["from_s"] for leg in legs] == [0.0, 4.0, 6.0, 7.0]


def test_guidance_keys_are_checked() -> None:
    text = BOX.read_text()
    assert "crab_gain = 0.001" in text
    with pytest.raises(qc.ScenarioError, match=r"box: guidance.crab_gain: the ALOS adaptation gain must be >= 0, got -0.1"):
        qc.Scenario.from_toml_string(text.replace("crab_gain = 0.001", "crab_gain = -0.1"), "box")
    with pytest.raises(qc.ScenarioError, match=r"box: guidance.crab_gain: expected a number"):
        qc.Scenario.from_toml_string(text.replace("crab_gain = 0.001", 'crab_gain = "0.001"'), "box")
