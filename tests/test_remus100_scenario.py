"""scenarios/remus100.toml: REMUS 100 under objective directed control."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core


@pytest.fixture(scope="module")
def run() -> qc.RunResult:
    return qc.run("remus100")


def test_the_file_reads_the_plant_and_starts_at_its_trim() -> None:
    s = qc.Scenario.from_toml(Path(__file__).resolve().parents[1] / "scenarios" / "remus100.toml")
    assert s.plant.model == "remus100"
    assert s.u0.shape == (3,) and s.x0.shape == (12,)
    # The inputs left out start at the trim: the planes at 0 and the propeller where the
    # model's own surge acceleration vanishes (straight and level at 1.5 m/s).
    plant = qc.Remus100()
    assert s.u0[0] == 0.0 and s.u0[1] == 0.0
    assert abs(plant.derivatives(s.x0, s.u0)[0]) < 1e-9
    assert 850.0 < s.u0[2] < 950.0
    # Its preset is the trim at the references (the same speed here).
    assert s.u_f[2] == s.u0[2]


def test_remus100_converges_under_odc(run: qc.RunResult) -> None:
    t, x = run.t, run.x
    last = t >= t[-1] - 100.0
    z, psi = x[:, 8], x[:, 11]
    assert np.abs(z[last] - 30.0).max() <= 0.5
    assert np.abs(np.angle(np.exp(1j * (psi[last] + 1.0)))).max() <= 0.02
    assert z.min() >= 0.0
    assert run.stats["envelope_violations"] == []


def test_remus100_results_carry_its_names(run: qc.RunResult) -> None:
    assert run.u.shape[1] == 3
    described = _core.plant_descriptor("remus100")
    assert [i["name"] for i in described["inputs"]] == ["delta_r", "delta_s", "n"]


def test_remus100_results_save_and_load_with_its_names_and_units(run: qc.RunResult, tmp_path: Path) -> None:
    described = _core.plant_descriptor("remus100")
    assert run.input_names == [i["name"] for i in described["inputs"]]
    assert run.state_names == [x["name"] for x in described["states"]]
    assert run.input_unit("n") == "rpm" and run.state_unit("psi") == "rad"
    run.save(tmp_path / "remus")
    assert qc.RunResult.load(tmp_path / "remus") == run
