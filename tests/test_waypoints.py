"""Waypoint guidance: the box pattern of scenarios/box.toml, visited in order."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc

BOX = Path(__file__).resolve().parent.parent / "scenarios" / "box.toml"


@pytest.fixture(scope="module")
def box() -> qc.RunResult:
    return qc.run(qc.Scenario.from_toml(BOX))


def test_box_is_four_waypoints_at_20_to_30_m(box: qc.RunResult) -> None:
    s = box.scenario
    assert len(s.waypoints) == 4
    assert all(20.0 <= w.z <= 30.0 for w in s.waypoints)
    corners = {(w.x, w.y) for w in s.waypoints}
    assert len(corners) == 4


def test_box_visits_every_waypoint_within_its_acceptance_radius_in_order(box: qc.RunResult) -> None:
    s = box.scenario
    times, distances = box.waypoint_reached_times, box.waypoint_reached_distances
    assert len(times) == len(s.waypoints) == len(distances)
    assert all(a < b for a, b in zip(times, times[1:]))  # one after the other
    assert all(d <= s.acceptance_radius for d in distances)
    # The active waypoint only ever steps forward, through each index, to "all reached".
    index = box.waypoint_index
    assert index[0] == 0 and index[-1] == len(s.waypoints)
    assert np.all(np.diff(index) >= 0)
    assert set(np.unique(index)) == set(range(len(s.waypoints) + 1))
    # Checked again from the sampled trajectory: at each reached time the vehicle is there.
    position = box.x[:, [6, 7, 8]]
    for k, (w, time) in enumerate(zip(s.waypoints, times)):
        sample = int(np.argmin(np.abs(box.t - time)))
        assert box.t[sample] == pytest.approx(time, abs=1e-9)
        distance = np.linalg.norm(position[sample] - [w.x, w.y, w.z])
        assert distance == pytest.approx(distances[k], abs=1e-6)
        # Switching happens on the first guidance update inside the radius, not later.
        assert index[sample - 1] == k and index[sample] == k + 1


def test_guidance_sets_the_references_leg_by_leg(box: qc.RunResult) -> None:
    s = box.scenario
    z_ref = box.reference("depth.z")
    for k, w in enumerate(s.waypoints):
        on_leg = box.waypoint_index == k
        assert np.all(z_ref[on_leg] == w.z)
        assert np.all(box.reference("speed.u")[on_leg] == w.speed)
