"""The Python API does what it looks like: `run` by name or path, scenario fields
only, exact `==` of results, docstrings everywhere public, xarray output."""

from __future__ import annotations

import json

import copy
import inspect
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol.scenario import scenario as scenario_module

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"


# ------------------------------------------------------------------------------ run by name


@pytest.fixture
def shipped(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A stand-in for the package's scenarios/ folder: box.toml, envelope/slow_start.toml, a
    non-scenario file and a hidden one (the lookup must skip both)."""
    root = tmp_path / "scenarios"
    (root / "envelope").mkdir(parents=True)
    (root / "box.toml").write_text((SCENARIOS / "box.toml").read_text())
    (root / "envelope" / "slow_start.toml").write_text("\n# A slow start: 60 s at the preset.\n# more words\nt_end = 60.0\n")
    (root / "README.md").write_text("# not a scenario\n")
    (root / ".hidden.toml").write_text("t_end = 1.0\n")
    monkeypatch.setattr(scenario_module, "_scenarios_root", lambda: root)
    return root


def test_run_takes_a_preset_name_a_path_string_and_a_path(tmp_path: Path) -> None:
    """qc.run takes a preset's name ("paper") and a path, as a string ("scenarios/box.toml") or a Path."""
    by_name = qc.run("paper")
    assert by_name.scenario == qc.paper_scenario()
    assert np.array_equal(by_name.x, qc.run(qc.paper_scenario()).x)
    short = tmp_path / "short.toml"
    short.write_text("t_end = 12.0\n")
    for spec in (str(short), short):
        result = qc.run(spec)
        assert result.scenario == qc.Scenario.from_toml(short) and result.t[-1] == 12.0


def test_run_takes_the_name_of_a_shipped_scenario(shipped: Path) -> None:
    """A shipped file is found by its name, a subfolder's by "folder/name"; the file's own
    scenario is what runs."""
    assert scenario_module.scenario_names() == ["paper", "box", "envelope/slow_start"]
    result = qc.run("envelope/slow_start")
    assert result.t[-1] == 60.0
    assert result.scenario == qc.Scenario.from_toml(shipped / "envelope" / "slow_start.toml")
    spec = scenario_module.resolve_scenario("box")
    assert spec.label == "box" and spec.source == "shipped scenario 'box'"
    assert spec.scenario == qc.Scenario.from_toml(SCENARIOS / "box.toml")


def test_shipped_scenarios_are_described_by_their_first_comment(shipped: Path) -> None:
    described = scenario_module.describe_scenarios()
    assert list(described) == ["paper", "box", "envelope/slow_start"]
    assert described["envelope/slow_start"] == "A slow start: 60 s at the preset."
    # A sentence that runs over two comment lines is described whole, up to its full stop.
    (shipped / "two_lines.toml").write_text("# The first sentence runs\n# over two lines. A second one.\nt_end = 1.0\n")
    assert scenario_module.describe_scenarios()["two_lines"] == "The first sentence runs over two lines."
    assert described["box"] == "The box: four legs of 150 m at 20-30 m depth under waypoint guidance (ALOS)."
    # A title line stands alone when the text below it begins a sentence of its own.
    (shipped / "titled.toml").write_text("# A title\n# The text begins here.\nt_end = 1.0\n")
    assert scenario_module.describe_scenarios()["titled"] == "A title"


def test_without_shipped_files_only_the_preset_has_a_name(monkeypatch: pytest.MonkeyPatch) -> None:
    """A source checkout ships no files inside the package: the lookup falls back to nothing."""
    monkeypatch.setattr(scenario_module, "_scenarios_root", lambda: None)
    assert scenario_module.shipped_scenarios() == {}
    assert scenario_module.scenario_names() == ["paper"]
    with pytest.raises(ValueError, match=r"unknown scenario 'box': give a name \(paper\) or a scenario .toml file"):
        qc.run("box")


def test_an_unknown_name_lists_the_known_ones(shipped: Path) -> None:
    with pytest.raises(ValueError, match=r"^unknown scenario 'boxx' \(did you mean 'box'\?\): give a name "
                                         r"\(paper, box, envelope/slow_start\) or a scenario .toml file$"):
        qc.run("boxx")
    with pytest.raises(ValueError, match=r"^unknown scenario 'nowhere.toml': no such file \(give a name: paper, box, "
                                         r"envelope/slow_start; or a scenario .toml file\)$"):
        qc.run("nowhere.toml")
    with pytest.raises(ValueError, match="not a file"):
        qc.run(shipped)  # a folder
    with pytest.raises(TypeError, match="a scenario is a Scenario, a name"):
        qc.run(42)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------ fields only


@pytest.mark.parametrize(
    ("make", "typo", "field"),
    [
        (qc.paper_scenario, "horizon_lenght", "horizon_length"),
        (lambda: qc.paper_scenario().objectives[0], "weigths", "weights"),
        (lambda: qc.ReferenceChange(1.0, "depth", "z", 2.0), "vaule", "value"),
        (lambda: qc.InputFault(1.0, "delta_s"), "inptu", "input"),
        (lambda: qc.Reallocation(1.0, "depth", ["delta_bs"]), "actuator", "actuators"),
        (lambda: qc.Waypoint(1.0, 2.0, 3.0, 1.5), "sped", "speed"),
    ],
    ids=["Scenario", "Objective", "ReferenceChange", "InputFault", "Reallocation", "Waypoint"],
)
def test_an_unknown_attribute_is_refused_with_a_did_you_mean(make, typo: str, field: str) -> None:
    """`s.horizon_lenght = 2.0` is refused with a did-you-mean, not added as an attribute beside the field."""
    item = make()
    before = copy.deepcopy(item)
    with pytest.raises(AttributeError, match=rf"^{type(item).__name__} has no field '{typo}' \(did you mean '{field}'\?\)$"):
        setattr(item, typo, 2.0)
    assert item == before and not hasattr(item, typo)
    setattr(item, field, getattr(before, field))  # a field is still settable


def test_fields_stay_settable_and_scenarios_copy_and_pickle() -> None:
    s = qc.paper_scenario()
    s.horizon.length = 2.0
    s.objectives[0].weights = [3.0]
    s.guidance.waypoints = [qc.Waypoint(10.0, 0.0, 12.0, 1.2)]
    assert s.horizon.length == 2.0 and s.objectives[0].weights == [3.0]
    for twin in (s.copy(), copy.deepcopy(s), pickle.loads(pickle.dumps(s))):
        assert twin == s and twin is not s
    with pytest.raises(AttributeError, match="no field 'nonsense'; expected one of: plant, x0, u0"):
        s.nonsense = 1


def test_a_copy_shares_nothing_mutable_with_its_original() -> None:
    # Scenario.copy is a hand-written deep copy (run copies every scenario): every array, list,
    # dict and nested dataclass of the copy must be its own.
    s = qc.paper_scenario()
    s.guidance.waypoints = [qc.Waypoint(10.0, 0.0, 12.0, 1.2)]
    s.controller.pid = {"depth.kp": 1.0}
    before = pickle.loads(pickle.dumps(s))  # not the copy under test
    for twin in (s.copy(), copy.deepcopy(s)):
        assert twin == s
        twin.x0[0] += 1.0
        twin.P[0, 0] += 1.0
        twin.objectives[0].weights.append(2.0)
        twin.objectives[1].name = "other"
        twin.plant.parameters["extra"] = 1.0
        twin.horizon.length = 9.0
        twin.guidance.waypoints[0].x = -5.0
        twin.controller.pid["depth.kp"] = 2.0
        assert s == before and twin != s


# ------------------------------------------------------------------------------ equality


@pytest.fixture(scope="module")
def result() -> qc.RunResult:
    s = qc.Scenario.from_toml(SCENARIOS / "box.toml")
    s.t_end = 150.0  # one waypoint reached: the waypoint lists are not empty
    return qc.run(s)


def test_a_saved_result_loads_equal(result: qc.RunResult, tmp_path: Path) -> None:
    """`r == RunResult.load(...)` is a plain True, not "truth value of an array is ambiguous"."""
    assert result.waypoint_reached_times  # the lists take part in the comparison
    result.save(tmp_path)
    equal = result == qc.RunResult.load(tmp_path)
    assert equal is True
    assert (result != qc.RunResult.load(tmp_path)) is False


def _changed(result: qc.RunResult, change) -> qc.RunResult:
    other = copy.deepcopy(result)
    change(other)
    return other


def _set(result: qc.RunResult, name: str, value) -> None:
    setattr(result, name, value)


@pytest.mark.parametrize(
    "change",
    [
        lambda r: r.x.__setitem__((5, 8), np.nextafter(r.x[5, 8], np.inf)),  # one value, one ulp
        lambda r: _set(r, "t", r.t[:-1]),
        lambda r: _set(r, "waypoint_index", r.waypoint_index.astype(np.int64)),  # same values, other dtype
        lambda r: r.horizon.__setitem__(3, np.nan),  # NaN on one side only
        lambda r: r.reference_labels.reverse(),
        lambda r: r.waypoint_reached_times.__setitem__(0, r.waypoint_reached_times[0] + 1e-9),
        lambda r: r.stats.__setitem__("control_calculations", r.stats["control_calculations"] + 1),
        lambda r: setattr(r.scenario, "t_end", 151.0),
        lambda r: r.state_names.pop(),
    ],
    ids=["one_ulp", "shape", "dtype", "nan_one_side", "labels", "list_value", "stats", "scenario", "names"],
)
def test_results_differing_in_one_thing_are_unequal(result: qc.RunResult, change) -> None:
    assert (result == _changed(result, change)) is False
    assert (result != _changed(result, change)) is True


def test_nan_equals_nan_where_both_have_it(result: qc.RunResult) -> None:
    a, b = copy.deepcopy(result), copy.deepcopy(result)
    a.horizon[3] = b.horizon[3] = np.nan
    a.stats["real_time_factor"] = b.stats["real_time_factor"] = float("nan")
    assert (a == b) is True
    b.horizon[3], b.horizon[4] = a.horizon[4], np.nan  # as many NaNs, elsewhere
    assert (a == b) is False


def test_a_result_is_not_equal_to_other_things(result: qc.RunResult) -> None:
    assert (result == result.scenario) is False and (result == None) is False  # noqa: E711
    with pytest.raises(TypeError):
        hash(result)  # mutable, compared by value


# ------------------------------------------------------------------------------ docstrings


def _own_doc(obj: object) -> str:
    doc = inspect.getdoc(obj) or ""
    if inspect.isclass(obj) and doc.startswith(f"{obj.__name__}("):  # a dataclass's generated signature
        return ""
    return doc


def test_every_public_name_has_a_docstring() -> None:
    """Every public name, ReferenceChange, ModelDomainError and SimulationError among them (and
    the public methods of the Python classes), has a docstring. Data (PAPER_STATS, __version__) is described in
    the package docstring."""
    missing = []
    for name in qc.__all__:
        obj = getattr(qc, name)
        if not (inspect.isclass(obj) or callable(obj)):
            if name not in (qc.__doc__ or ""):
                missing.append(name)
            continue
        if not _own_doc(obj):
            missing.append(name)
        if inspect.isclass(obj) and not obj.__module__.startswith("qsscontrol._core"):
            for member, value in vars(obj).items():
                if member.startswith("_"):
                    continue
                function = value.__func__ if isinstance(value, (classmethod, staticmethod)) else value
                if (inspect.isfunction(function) or isinstance(function, property)) and not inspect.getdoc(function):
                    missing.append(f"{name}.{member}")
    assert missing == []


def test_plot_and_analysis_functions_have_docstrings() -> None:
    from qsscontrol.plots import figures as plots
    from qsscontrol.results import analysis

    for module in (plots, analysis):
        missing = [name for name, value in vars(module).items()
                   if inspect.isfunction(value) and value.__module__ == module.__name__
                   and not name.startswith("_") and not inspect.getdoc(value)]
        assert missing == [], module.__name__


# ------------------------------------------------------------------------------ xarray


def test_to_xarray_has_time_units_scenario_and_stats(result: qc.RunResult) -> None:
    """to_xarray: units per variable, the scenario as TOML text
    that reads back equal, the statistics as plain attributes."""
    pytest.importorskip("xarray")
    data = result.to_xarray()
    frame = result.to_pandas()
    assert list(data.coords) == ["t"] and data["t"].attrs["units"] == "s"
    assert np.array_equal(data["t"].to_numpy(), result.t)
    assert list(data.data_vars) == list(frame.columns)
    for name in data.data_vars:
        assert data[name].dims == ("t",)
        assert data[name].attrs["units"] == frame.attrs["units"][name], name
        assert np.array_equal(data[name].to_numpy(), frame[name].to_numpy()), name
    assert data["z"].attrs["units"] == "m" and data["n_dot"].attrs["units"] == "rpm/s"
    assert data["depth.z reference"].attrs["units"] == "m" and data["tau"].attrs["units"] == "s"
    assert qc.Scenario.from_toml_string(data.attrs["scenario"]) == result.scenario
    for key, value in result.stats.items():
        scalar = isinstance(value, (int, float, str)) and not isinstance(value, bool)
        assert data.attrs[key] == (value if scalar else json.dumps(value)), key
    assert all(isinstance(v, (str, int, float)) for v in data.attrs.values())  # as netCDF allows


def test_to_xarray_writes_a_non_scalar_statistic_as_json(result: qc.RunResult) -> None:
    import json

    pytest.importorskip("xarray")
    other = copy.deepcopy(result)
    other.stats["events_by_kind"] = [{"kind": "integrator", "count": 3}]
    data = other.to_xarray()
    assert json.loads(data.attrs["events_by_kind"]) == [{"kind": "integrator", "count": 3}]


def test_to_xarray_without_xarray_names_the_extra(result: qc.RunResult, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "xarray", None)  # import xarray now raises ImportError
    with pytest.raises(ImportError, match=r"pip install qsscontrol\[xarray\]"):
        result.to_xarray()


def test_import_loads_nothing_until_a_name_is_used() -> None:
    """`import qsscontrol` defers the C++ module, numpy and the Python modules to first use; the
    names and submodules are then there as an eager package would have them."""
    import subprocess

    code = ("import sys, qsscontrol as qc\n"
            "assert 'numpy' not in sys.modules and 'qsscontrol._core' not in sys.modules, sorted(sys.modules)\n"
            "assert qc._core.__name__ == 'qsscontrol._core' and qc.control.__name__ == 'qsscontrol.control'\n"
            "assert callable(qc.compare) and callable(qc.sweep) and qc.NpsAuv is qc._core.NpsAuv\n"
            "assert 'A simulation that cannot go on' in qc.SimulationError.__doc__\n"
            "try:\n    qc.no_such_name\nexcept AttributeError as e:\n    assert 'no_such_name' in str(e)\n"
            "else:\n    raise SystemExit('no AttributeError')\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
