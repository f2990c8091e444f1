"""qsscontrol.compare: the table's figures against formulas on the runs' own samples, the
controllers' update counts against their sampling, errors, the CLI's files."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import qsscontrol
from qsscontrol import _core
from qsscontrol.cli import main
from qsscontrol.studies.comparison import compare, npsauv_manoeuvre, remus100_manoeuvre


@pytest.fixture(scope="module")
def nps() -> qsscontrol.ComparisonResult:
    return compare(npsauv_manoeuvre(t_end=120.0), controllers=["odc", "pid", "smc", "mpc"])


def test_one_row_per_controller_all_in_the_loop(nps: qsscontrol.ComparisonResult) -> None:
    table = nps.table()
    assert list(table.index) == ["odc", "pid", "smc", "mpc"]
    assert (table.loc[["odc", "pid", "smc", "mpc"], "loop"] == "QSS2").all()
    assert set(nps.runs) == {"odc", "pid", "smc", "mpc"}


def test_figures_follow_from_the_samples(nps: qsscontrol.ComparisonResult) -> None:
    for name, run in nps.runs.items():
        row = next(r for r in nps.rows if r["controller"] == name)
        t, z = run.t, run.state("z")
        # IAE of depth: the trapezoid rule on |z - 30| (the reference is 30 m throughout).
        assert row["depth.z.iae"] == pytest.approx(float(np.sum(0.5 * (np.abs(z[1:] - 30) + np.abs(z[:-1] - 30))
                                                                * np.diff(t))), rel=1e-12)
        delta_s = run.input("delta_s")
        assert row["delta_s.travel"] == pytest.approx(float(np.abs(np.diff(delta_s)).sum()), rel=1e-12)
        n = run.input("n")
        assert row["energy_proxy_s"] == pytest.approx(float(np.trapezoid((n / 1000.0) ** 3, t)), rel=1e-12)
        # Settling: from then on within 2 % of the 20 m step, and not at the sample before.
        s = row["depth.z.settling_s"]
        assert s is not None
        within = np.abs(z - 30.0) <= 0.4
        assert within[t >= s].all() and not within[np.searchsorted(t, s) - 1]
        assert row["min_depth_m"] == pytest.approx(float(z.min()))


def test_update_counts_and_rates(nps: qsscontrol.ComparisonResult) -> None:
    rows = {r["controller"]: r for r in nps.rows}
    # The baselines sample at 20 Hz from 0 to 120 s: 2401 updates, each timed once.
    for kind in ("pid", "smc"):
        assert rows[kind]["updates"] == 2401
        assert rows[kind]["update_rate_hz"] == pytest.approx(2401 / 120.0)
        assert nps.runs[kind].update_times.size == 2401
    # ODC computes after integrator events: one timed value per calculation.
    assert nps.runs["odc"].update_times.size == rows["odc"]["updates"] > 0
    for kind in ("odc", "pid", "smc"):
        r = rows[kind]
        assert 0 < r["cpu_median_us"] <= r["cpu_p99_us"]
        total = nps.runs[kind].update_times.sum()
        assert r["cpu_per_sim_s_us"] == pytest.approx(total / 120.0 * 1e6, rel=1e-9)


def test_remus100_manoeuvre_runs_every_kind() -> None:
    result = compare(remus100_manoeuvre(t_end=60.0), controllers=["pid", "smc", "odc"])
    assert [r["controller"] for r in result.rows] == ["pid", "smc", "odc"]
    assert result.runs["pid"].input_names == ["delta_r", "delta_s", "n"]


def test_errors_name_the_key() -> None:
    with pytest.raises(ValueError, match="unknown"):
        compare(npsauv_manoeuvre(t_end=10.0), controllers=["lqr"])
    with pytest.raises(ValueError, match=r"controller\.pid\.pitch_kp must be >= 0"):
        compare(npsauv_manoeuvre(t_end=10.0), controllers=["pid"], gains={"pid": {"pitch_kp": -1.0}})
    with pytest.raises(ValueError, match=r"controller\.smc\.diving\.etta: unknown gain"):
        compare(npsauv_manoeuvre(t_end=10.0), controllers=["smc"], gains={"smc": {"diving.etta": 0.1}})


def test_save_writes_json_table_and_figures(nps: qsscontrol.ComparisonResult, tmp_path: Path) -> None:
    paths = nps.save(tmp_path)
    names = {p.name for p in paths}
    assert {"compare.json", "compare.csv", "compare.md", "compare_states.png", "compare_inputs.png"} <= names
    data = json.loads((tmp_path / "compare.json").read_text())
    assert [r["controller"] for r in data["rows"]] == ["odc", "pid", "smc", "mpc"]


def test_overlays_label_units_and_draw_angles_in_degrees(nps: qsscontrol.ComparisonResult) -> None:
    """The overlays name each panel's state or input with its unit (the plant's descriptor's):
    angles, and inputs in rad, in degrees, the propeller in its rpm; the data drawn converted."""
    import matplotlib.pyplot as plt

    figures = nps.figures()
    remus = compare(remus100_manoeuvre(t_end=20.0), controllers=["pid"]).figures()
    try:
        states = figures["compare_states.png"].axes
        assert [ax.get_ylabel() for ax in states] == ["depth z [m]", "heading psi [deg]", "speed u [m/s]",
                                                      "pitch theta [deg]", "roll phi [deg]"]
        assert states[-1].get_xlabel() == "t [s]"
        odc = next(line for line in states[1].get_lines() if line.get_label() == "odc")
        assert np.array_equal(odc.get_ydata(), np.degrees(nps.runs["odc"].state("psi")))
        references = [line for line in states[1].get_lines() if str(line.get_label()).endswith("reference")]
        assert references and all(line.get_linestyle() == "--" for line in references)
        assert all(line.get_ydata()[-1] == pytest.approx(np.degrees(0.9)) for line in references)
        inputs = figures["compare_inputs.png"].axes
        assert [ax.get_ylabel() for ax in inputs] == ["delta_r [deg]", "delta_s [deg]", "delta_b [deg]",
                                                      "delta_bs [deg]", "delta_bp [deg]", "n [rpm]"]
        pid = next(line for line in inputs[1].get_lines() if line.get_label() == "pid")
        assert np.array_equal(pid.get_ydata(), np.degrees(nps.runs["pid"].input("delta_s")))
        assert [ax.get_ylabel() for ax in remus["compare_inputs.png"].axes] == ["delta_r [deg]", "delta_s [deg]",
                                                                                "n [rpm]"]
    finally:
        for fig in [*figures.values(), *remus.values()]:
            plt.close(fig)


def test_cli_compare(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    toml = tmp_path / "short.toml"
    toml.write_text("t_end = 20.0\n")
    out = tmp_path / "cmp"
    assert main(["compare", str(toml), "--controllers", "odc,pid,smc", "--out", str(out), "--no-figures"]) == 0
    data = json.loads((out / "compare.json").read_text())
    assert [r["controller"] for r in data["rows"]] == ["odc", "pid", "smc"]
    assert "| pid |" in capsys.readouterr().out
    assert main(["compare", str(toml), "--controllers", "odc,lqr", "--out", str(tmp_path / "x")]) == 2


def test_kinds_and_gain_names() -> None:
    assert _core.controller_kinds()[:4] == ["odc", "pid", "smc", "mpc"]  # the built-ins, then any registered since
    gains = _core.controller_default_gains("pid", "remus100")
    assert set(gains) == set(_core.controller_gain_names("pid"))
    assert math.isinf(gains["depth_integral_time"])


def test_reallocations_run_under_the_scenarios_own_odc() -> None:
    scenario = npsauv_manoeuvre(t_end=30.0)
    change = _core.Reallocation()
    change.time, change.objective, change.actuators = 10.0, "depth", ["delta_bs", "delta_bp"]
    scenario.reallocations = [change]
    result = compare(scenario, controllers=["odc", "pid"])
    rows = {r["controller"]: r for r in result.rows}
    assert rows["odc"]["cpu_timing"] == "profile share only" and rows["odc"]["cpu_median_us"] is None
    assert rows["odc"]["profile_us_per_update"] > 0
    assert rows["pid"]["loop"].startswith("QSS2 (reallocations ignored")
    # After the reallocation the stern plane is out of the depth set: ODC holds it from 10 s.
    odc = result.runs["odc"]
    stern = odc.input("delta_s")[odc.t >= 10.0]
    assert np.all(stern == stern[0])
