"""A controller kind registered from Python and flown from a scenario file: the registry's kind
list, gain table and reference text are the package's, with no edit to it.

The law is a proportional depth autopilot on the stern plane (depth error and pitch), flown on
the paper's NPS AUV II manoeuvre (dive from 10 m to 30 m); the other inputs stay where they
start.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.scenario import schema
from qsscontrol.studies import comparison

KIND = "test_depth_p"
GAINS = [
    {"name": "period", "rule": "positive", "default": 0.1, "doc": "sampling period (s)"},
    {"name": "depth_kp", "rule": "any", "default": -0.1, "doc": "stern plane per metre of depth error (rad/m)"},
    {"name": "pitch_kp", "rule": "any", "default": 1.0, "doc": "stern plane per radian of pitch (rad/rad)"},
]


class DepthP:
    """delta_s = depth_kp (z - z_r) + pitch_kp theta, within the plane's limits."""

    def __init__(self, depth: int, pitch: int, plane: int, limit: float, gains: dict[str, float]) -> None:
        self.depth, self.pitch, self.plane, self.limit = depth, pitch, plane, limit
        self.kz, self.ktheta = gains["depth_kp"], gains["pitch_kp"]
        self.z_r = 0.0

    def set_references(self, depth: float, heading: float, speed: float = 0.0) -> None:
        self.z_r = depth

    def step(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        out = np.array(u, dtype=float)
        command = self.kz * (x[self.depth] - self.z_r) + self.ktheta * x[self.pitch]
        out[self.plane] = np.clip(command, -self.limit, self.limit)
        return out


def make_depth_p(scenario: Any, gains: dict[str, float]) -> tuple[DepthP, float]:
    p = scenario.plant
    d = _core.plant_descriptor(p.model, p.variant, dict(p.parameters))
    states = [x["name"] for x in d["states"]]
    inputs = [i["name"] for i in d["inputs"]]
    plane = inputs.index("delta_s")
    limit = min(-d["inputs"][plane]["lower"], d["inputs"][plane]["upper"])
    return DepthP(states.index(d["roles"]["depth"]), states.index("theta"), plane, limit, gains), gains["period"]


@pytest.fixture(scope="module", autouse=True)
def registered() -> None:
    _core.register_controller_kind(KIND, make_depth_p, "proportional depth on the stern plane (tests only)", GAINS)


def _file(tmp_path: Path, table: str) -> Path:
    path = tmp_path / "depth_p.toml"
    path.write_text(f"t_end = 120.0\n\n[controller]\nkind = \"{KIND}\"\n\n[controller.{KIND}]\n{table}")
    return path


def test_the_registry_is_the_package_s_kind_list() -> None:
    assert KIND in schema.controller_kinds() and KIND in schema.gain_tables()
    assert KIND in comparison.controller_kinds() and KIND in comparison.KINDS
    assert KIND in schema.CONTROLLER_TABLES  # the module-level constant, computed when read


def test_a_registered_kind_flies_from_a_toml_file(tmp_path: Path) -> None:
    path = _file(tmp_path, "depth_kp = -0.1\npitch_kp = 1.0\n")
    scenario = qc.Scenario.from_toml(path)
    assert scenario.controller.kind == KIND and scenario.controller.gains == {"depth_kp": -0.1, "pitch_kp": 1.0}
    result = qc.run(path)
    assert result.stats["control_calculations"] == 1201  # every 0.1 s (the table's default) over 120 s
    z, z_r = result.state("z"), result.reference("depth.z")
    assert z[0] == 10.0 and z_r[-1] == 30.0
    assert abs(z[-1] - z_r[-1]) < 0.05  # the 20 m dive reached
    # The file a run writes gives the table back, and reads as the same scenario.
    again = qc.Scenario.from_toml_string(scenario.to_toml_string())
    assert again.controller.gains == scenario.controller.gains


def test_an_unknown_gain_of_a_registered_kind_is_refused_by_its_key(tmp_path: Path) -> None:
    with pytest.raises(qc.ScenarioError, match=rf"controller\.{KIND}\.depth_kpp: unknown {KIND} gain 'depth_kpp' "
                                               r"\(did you mean 'depth_kp'\?\)") as caught:
        qc.Scenario.from_toml(_file(tmp_path, "depth_kpp = -0.1\n"))
    assert caught.value.key == f"controller.{KIND}.depth_kpp"
    # The core's rule of the row, by its key too.
    with pytest.raises(qc.ScenarioError, match=rf"controller\.{KIND}\.period"):
        qc.run(_file(tmp_path, "period = -1.0\n"))
