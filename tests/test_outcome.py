"""A run says whether it worked: each objective's verdict by the scenario's [outcome] bands, the
envelope's, in RunResult.outcome(), summary.json, sweep rows and `qsscontrol run --check`."""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import qsscontrol
from qsscontrol.cli import main
from qsscontrol.scenario.schema import ScenarioError
from qsscontrol.studies.sweeps import run_metrics

# The stern plane stuck at 0 from 5 s: the bow planes alone cannot take the NPS AUV II down to
# 30 m in 300 s, which depth's verdict must say.
STUCK_STERN = """
[[faults]]
time = 5.0
input = "delta_s"
value = 0.0
"""


@pytest.fixture(scope="module")
def remus() -> qsscontrol.RunResult:
    return qsscontrol.run("remus100")


@pytest.fixture(scope="module")
def stuck() -> qsscontrol.RunResult:
    return qsscontrol.run(_loads(STUCK_STERN))


def _loads(text: str) -> qsscontrol.Scenario:
    from qsscontrol.scenario.scenario import loads_scenario

    return loads_scenario(text)


def _late_error(result: qsscontrol.RunResult, label: str, hold: float, wrap: bool) -> float:
    # Straight from the sampled arrays: the largest |state - reference| over [t_end - hold, t_end].
    state = label.rsplit(".", 1)[1]
    error = result.state(state) - result.reference(label)
    if wrap:
        error = np.angle(np.exp(1j * error))
    return float(np.abs(error[result.t >= result.t[-1] - hold]).max())


def test_each_term_is_judged_by_its_unit_band_over_the_last_hold_seconds(remus: qsscontrol.RunResult) -> None:
    outcome = remus.outcome()
    spec = remus.scenario.outcome
    bands = {"m": spec.length_band, "rad": spec.angle_band, "m/s": spec.speed_band, "rad/s": spec.rate_band}
    assert [t.label for t in outcome.terms] == remus.reference_labels
    for term in outcome.terms:
        assert term.band == bands[term.unit]
        expected = _late_error(remus, term.label, spec.hold, term.unit == "rad")
        assert term.late_error == pytest.approx(expected, rel=1e-12, abs=1e-15)
        assert term.settled == (expected <= term.band)
        # Settled from settling_time on: inside the band from there, outside just before.
        state = term.state
        error = np.abs(remus.state(state) - remus.reference(term.label))
        if term.settling_time is not None and term.settling_time > remus.t[0]:
            k = int(np.searchsorted(remus.t, term.settling_time))
            assert error[k:].max() <= term.band
            assert error[k - 1] > term.band
    assert outcome.ok
    assert outcome.lines()[-1] == "envelope: kept"


def test_a_depth_it_never_reaches_is_not_settled_and_says_how_far(stuck: qsscontrol.RunResult) -> None:
    outcome = stuck.outcome()
    assert not outcome.settled("depth")
    assert not outcome.ok
    depth = next(t for t in outcome.terms if t.label == "depth.z")
    assert depth.late_error == pytest.approx(_late_error(stuck, "depth.z", 100.0, False))
    assert depth.late_error > 1.0
    line = next(line for line in outcome.lines() if line.startswith("depth:"))
    assert line.startswith("depth: NOT settled: z ")
    assert f"{depth.late_error:.3g} m off (band 0.1 m) over the last 100 s" in line


def test_the_bands_and_the_hold_time_come_from_the_scenario(remus: qsscontrol.RunResult) -> None:
    s = copy.deepcopy(remus.scenario)
    s.outcome.angle_band = 1e-9
    s.outcome.hold = 50.0
    rerun = qsscontrol.run(s)
    outcome = rerun.outcome()
    heading = next(t for t in outcome.terms if t.label == "heading.psi")
    assert outcome.hold == 50.0
    assert not heading.settled and not outcome.ok
    assert heading.late_error == pytest.approx(_late_error(rerun, "heading.psi", 50.0, True))


def test_an_angle_error_is_wrapped(remus: qsscontrol.RunResult) -> None:
    # The same run with its heading a full turn further: the same verdict and errors.
    x = remus.x.copy()
    x[:, remus.state_names.index("psi")] += 2.0 * math.pi
    turned = dataclasses.replace(remus, x=x).outcome()
    heading = next(t for t in turned.terms if t.label == "heading.psi")
    original = next(t for t in remus.outcome().terms if t.label == "heading.psi")
    assert heading.settled and heading.late_error == pytest.approx(original.late_error, abs=1e-12)
    assert heading.final_error == pytest.approx(original.final_error, abs=1e-12)


@pytest.mark.parametrize("key", ["hold", "length_band", "angle_band", "speed_band", "rate_band", "band"])
def test_a_band_or_hold_that_is_not_positive_names_its_key(key: str) -> None:
    with pytest.raises(ScenarioError, match="must be a finite number > 0") as error:
        _loads(f"[outcome]\n{key} = 0.0\n").validate()
    assert error.value.key == f"outcome.{key}"


def test_summary_and_sweep_rows_carry_the_verdict(remus: qsscontrol.RunResult, stuck: qsscontrol.RunResult) -> None:
    row = run_metrics(stuck)
    assert row["settled"] is False and row["settled.depth"] is False
    assert row["late_error.depth.z"] == pytest.approx(_late_error(stuck, "depth.z", 100.0, False))
    assert run_metrics(remus)["settled"] is True
    d = stuck.outcome().to_dict()
    assert d["ok"] is False and d["objectives"]["depth"] is False and d["envelope_kept"] is True
    json.dumps(d)  # plain values


def test_run_check_exits_non_zero_when_an_objective_did_not_settle(tmp_path: Path,
                                                                   capsys: pytest.CaptureFixture[str]) -> None:
    good = main(["run", "remus100", "--no-figures", "--check", "--out", str(tmp_path / "good")])
    out = capsys.readouterr().out
    assert good == 0
    assert "depth: settled (z within 0.1 m, q within 0.01 rad/s) at" in out
    summary = json.loads((tmp_path / "good" / "summary.json").read_text())
    assert summary["outcome"]["ok"] is True
    path = tmp_path / "stuck.toml"
    path.write_text(STUCK_STERN)
    bad = main(["run", str(path), "--no-figures", "--check", "--out", str(tmp_path / "bad")])
    captured = capsys.readouterr()
    assert bad == 1
    assert "depth: NOT settled: z " in captured.out
    assert "check failed" in captured.err
    # Without --check the same run exits 0 and still prints its verdict.
    assert main(["run", str(path), "--no-figures", "--out", str(tmp_path / "bad2")]) == 0
    assert "depth: NOT settled" in capsys.readouterr().out


def test_a_run_shorter_than_the_hold_is_judged_over_the_whole_run() -> None:
    s = qsscontrol.paper_scenario()
    s.t_end = 20.0
    r = qsscontrol.run(s)
    outcome = r.outcome()
    assert outcome.hold == pytest.approx(20.0)
    depth = next(t for t in outcome.terms if t.label == "depth.z")
    assert depth.late_error == pytest.approx(float(np.abs(r.state("z") - r.reference("depth.z")).max()))
    assert not depth.settled
    assert "over the whole run (20 s)" in next(line for line in outcome.lines() if line.startswith("depth:"))


def test_a_run_that_does_not_check_its_envelope_says_so(remus: qsscontrol.RunResult) -> None:
    s = copy.deepcopy(remus.scenario)
    s.envelope.on_violation = "ignore"
    s.t_end = 20.0
    outcome = qsscontrol.run(s).outcome()
    assert not outcome.envelope_checked
    assert outcome.lines()[-1] == 'envelope: not checked ([envelope] on_violation = "ignore")'
    assert outcome.to_dict()["envelope_checked"] is False
