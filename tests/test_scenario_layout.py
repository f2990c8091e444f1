"""The scenario's one definition: the plant table, the nested Scenario, the table that converts
it to the core, validation done once in the core, and an import graph without circles."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.scenario.schema import FLAT_ALIASES, LIST_PATHS, LISTS, SCALARS, ScenarioError

PACKAGE = Path(qc.__file__).parent
SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

REMUS = """\
[plant]
model = "remus100"
current_speed = 0.5
current_direction = -1.2
current_vertical = 0.1

[states]
u = { initial = 1.0 }
z = { initial = 5.0 }

[[objectives]]
name = "speed"
states = ["u"]
references = [1.5]
actuators = ["n"]

[[objectives]]
name = "depth"
states = ["z", "theta"]
references = [25.0, 0.0]
actuators = ["delta_s"]

[[objectives]]
name = "heading"
states = ["psi"]
references = [-1.0]
actuators = ["delta_r"]
"""


# ------------------------------------------------------------------------------ [plant]

def test_remus100_is_read_with_its_own_names_limits_and_current() -> None:
    s = qc.Scenario.from_toml_string(REMUS, "remus.toml")
    assert s.plant == qc.PlantSpec("remus100", "", {"current_speed": 0.5, "current_direction": -1.2,
                                                    "current_vertical": 0.1})
    # Its three inputs, limited where remus100.m clips them (+-20 deg, 1525 rpm), the propeller
    # kept forward (the descriptor's controller limits).
    assert s.u0.shape == s.lower.shape == s.rate_limit.shape == (3,) and s.P.shape == (3, 3)
    np.testing.assert_array_equal(s.upper, [np.deg2rad(20.0), np.deg2rad(20.0), 1525.0])
    np.testing.assert_array_equal(s.lower, [-np.deg2rad(20.0), -np.deg2rad(20.0), 0.0])
    assert s.x0[0] == 1.0 and s.x0[8] == 5.0
    assert [o.actuators for o in s.objectives] == [["n"], ["delta_s"], ["delta_r"]]
    # Written out and read back: the same scenario, [plant] with the current.
    text = s.to_toml_string()
    assert re.search(r'^model\s*= "remus100"', text, re.M) and re.search(r"^current_speed\s*= 0\.5 ", text, re.M)
    assert qc.Scenario.from_toml_string(text) == s


def test_remus100_names_its_inputs_in_errors() -> None:
    text = REMUS.replace('actuators = ["delta_r"]', 'actuators = ["delta_b"]')
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml_string(text, "remus.toml")
    assert str(error.value) == ("remus.toml: objectives[2].actuators: unknown input 'delta_b' "
                                "(did you mean 'delta_s'?)")  # a tie with delta_r: difflib takes the larger
    with pytest.raises(ScenarioError, match=r"^remus\.toml: inputs\.delta_bs: unknown input 'delta_bs'"):
        qc.Scenario.from_toml_string(REMUS + "[inputs]\ndelta_bs = { initial = 0.0 }\n", "remus.toml")


@pytest.mark.parametrize(
    ("text", "key", "problem"),
    [
        ('[plant]\nmodel = "remus"\n', "plant.model", "unknown plant model 'remus' (did you mean 'remus100'?)"),
        ('[plant]\nmodel = "seaglider"\n', "plant.model", "unknown plant model 'seaglider'; expected one of: npsauv, "
                                                          "remus100"),
        ('[plant]\nmodel = 100\n', "plant.model", "expected a string, got the number 100"),
        ('[plant]\nmodel = "remus100"\ncurrent_sped = 0.5\n', "plant.current_sped",
         "unknown key 'current_sped' (did you mean 'current_speed'?)"),
        ('[plant]\nmodel = "remus100"\nvariant = "toolbox"\n', "plant.variant", "has no variants"),  # npsauv's
        ('[plant]\nmodel = "remus100"\ncurrent_speed = nan\n', "plant.current_speed", "expected a finite number"),
        ('[plant]\nvariant = "tolbox"\n', "plant.variant", "unknown plant variant 'tolbox' (did you mean 'toolbox'?)"),
    ],
)
def test_bad_plant_tables_name_the_key(text: str, key: str, problem: str) -> None:
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml_string(text, "p.toml")
    assert error.value.key == key, str(error.value)
    assert problem in error.value.problem, str(error.value)


def test_an_unknown_model_set_in_python_names_plant_model() -> None:
    s = qc.paper_scenario()
    s.plant.model = "npsauv2"
    with pytest.raises(ScenarioError, match=r"^scenario: plant\.model: unknown plant model 'npsauv2' \(did you mean "
                       r"'npsauv'\?\)"):
        s.validate()


# ------------------------------------------------------------------------------ old files

@pytest.mark.parametrize("path", sorted(SCENARIOS.rglob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_file_loads(path: Path) -> None:
    s = qc.Scenario.from_toml(path)
    assert s.plant.model == ("remus100" if path.stem.startswith("remus100") else "npsauv")


def test_a_file_of_the_old_layout_loads_unchanged() -> None:
    # Before [plant] had a model: variant alone, the flat names of the preset everywhere.
    old = '[plant]\nvariant = "corrected_crossflow"\n\n[horizon]\nlength = 2.0\n\n[guidance]\nperiod = 0.25\n'
    s = qc.Scenario.from_toml_string(old)
    expected = qc.paper_scenario()
    expected.plant.variant = "corrected_crossflow"
    expected.horizon.length = 2.0
    expected.guidance.period = 0.25
    assert s == expected


# ------------------------------------------------------------------------------ nesting

def test_the_scenario_nests_like_the_file_and_the_flat_names_still_work() -> None:
    s = qc.paper_scenario()
    assert (s.plant.model, s.plant.variant, s.horizon.length, s.guidance.waypoints) == ("npsauv", "toolbox", 1.8, [])
    assert (s.quantum.dq_rel, s.controller.boundary_layer, s.envelope.on_violation) == (1e-3, 0.5, "warn")
    for flat, path in FLAT_ALIASES.items():
        section, name = path.split(".")
        with pytest.warns(DeprecationWarning, match=rf"Scenario\.{flat} is deprecated: use Scenario\.{path}\b"):
            assert getattr(s, flat) is getattr(getattr(s, section), name), flat
    with pytest.warns(DeprecationWarning):
        s.horizon_length = 2.5
    with pytest.warns(DeprecationWarning):
        s.guidance_period = 0.2
    assert s.horizon.length == 2.5 and s.guidance.period == 0.2
    with pytest.raises(AttributeError, match=r"HorizonSpec has no field 'lenght' \(did you mean 'length'\?\)"):
        s.horizon.lenght = 2.0  # type: ignore[attr-defined]
    with pytest.raises(AttributeError, match="Scenario has no field 'horizon_lenght'"):
        s.horizon_lenght = 2.0  # type: ignore[attr-defined]


def test_an_old_flat_name_warns_and_reads_and_writes_the_nested_field() -> None:
    # [controller] boundary_layer is s.controller.boundary_layer, as in the file; the deprecated
    # flat name works too, pointing at the nested place.
    s = qc.paper_scenario()
    with pytest.warns(DeprecationWarning, match=r"Scenario\.boundary_layer is deprecated: use "
                                                r"Scenario\.controller\.boundary_layer") as caught:
        s.boundary_layer = 0.25
    assert caught[0].filename == __file__  # the warning names the caller's line (stacklevel)
    assert s.controller.boundary_layer == 0.25
    with pytest.warns(DeprecationWarning, match="use Scenario.controller.boundary_layer"):
        assert s.boundary_layer == 0.25
    assert qc.Scenario.from_toml_string(s.to_toml_string()).controller.boundary_layer == 0.25
    # The flat dict form maps to the nested fields too (without a warning: no attribute was used).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert qc.Scenario.from_core({"boundary_layer": 0.3, "dq_rel": 2e-3}).controller.boundary_layer == 0.3


def test_the_quick_starts_flat_horizon_length_fails_under_w_error() -> None:
    code = "import qsscontrol as qc\ns = qc.paper_scenario()\ns.horizon_length = 2.0\n"
    done = subprocess.run([sys.executable, "-W", "error", "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode != 0 and "DeprecationWarning: Scenario.horizon_length is deprecated" in done.stderr, done.stderr
    nested = code.replace("s.horizon_length", "s.horizon.length")
    done = subprocess.run([sys.executable, "-W", "error", "-c", nested], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr


def test_the_table_covers_every_field_of_the_core_structure() -> None:
    # Every attribute of the bound C++ Scenario is converted by the table (or is a vector, P
    # or the plant), so a field added in C++ and not in schema.py fails here.
    core_fields = {name for name in dir(_core.Scenario()) if not name.startswith("_")}
    # The Python layer's own settings ([outcome]) are not the core's.
    scalar_roots = {scalar.core_path.split(".")[0] for scalar in SCALARS if scalar.in_core}
    assert {scalar.section for scalar in SCALARS if not scalar.in_core} == {"outcome"}
    list_roots = {path.split(".")[0] for path, _, _ in LIST_PATHS.values()}
    vectors = {"x0", "u0", "rate_limit", "lower", "upper", "u_f", "dq_min", "P"}
    # estimation: the [truth], [current], [sensors.<name>], [estimator] tables (estimation_config.py)
    assert core_fields == scalar_roots | list_roots | vectors | {"plant", "estimation"}
    core_scalars = {scalar.core_path for scalar in SCALARS}
    for section, cls in (("horizon", _core.Horizon), ("guidance", _core.GuidanceConfig)):
        names = {name for name in dir(cls()) if not name.startswith("_")} - {"waypoints"}
        assert {f"{section}.{name}" for name in names} <= core_scalars, section
    for name, (_, item_type, core_class) in LIST_PATHS.items():
        core_names = {n for n in dir(getattr(_core, core_class)()) if not n.startswith("_")}
        assert core_names == set(LISTS[name]) == set(item_type.__dataclass_fields__), name


def test_to_core_and_back_is_the_identity() -> None:
    s = qc.Scenario.from_toml(SCENARIOS / "box.toml")
    s.faults = [qc.InputFault(10.0, "delta_b", 0.01)]
    s.reference_changes = [qc.ReferenceChange(5.0, "speed", "u", 1.2)]
    s.plant.variant = "corrected_crossflow"
    back = qc.Scenario.from_core(s.to_core())
    assert back == s
    assert back.guidance.waypoints == s.guidance.waypoints and len(back.guidance.waypoints) > 0


def test_the_flat_dict_of_before_still_converts() -> None:
    # What Scenario.to_core() returned before the core's structure was bound.
    old = {"plant_variant": "corrected_crossflow", "horizon_length": 2.0, "waypoints": [{"x": 1.0, "y": 2.0, "z": 3.0,
                                                                                        "speed": 1.2}],
           "guidance_period": 0.25, "x0": [1.1] + [0.0] * 11}
    s = qc.Scenario.from_core(old)
    assert s.plant.variant == "corrected_crossflow" and s.horizon.length == 2.0 and s.guidance.period == 0.25
    assert s.guidance.waypoints == [qc.Waypoint(1.0, 2.0, 3.0, 1.2)] and s.x0.dtype == np.float64


# ------------------------------------------------------------------------------ validation once

def test_a_file_is_validated_once_and_a_run_checks_its_values_in_the_core_only(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[object] = []
    original = _core.validate_scenario

    def counting(*args: object) -> None:
        calls.append(args)
        original(*args)

    monkeypatch.setattr(_core, "validate_scenario", counting)
    s = qc.Scenario.from_toml_string("t_end = 1.0\n")
    assert len(calls) == 1
    calls.clear()
    qc.run(s)  # the run's own construction in C++ checks the values; Python does not again
    assert calls == []


def test_value_errors_of_a_run_name_the_key() -> None:
    s = qc.paper_scenario()
    s.rate_limit[5] = 0.0
    with pytest.raises(ScenarioError, match=r"^scenario: inputs\.n\.rate_limit: the rate limit must be > 0, got 0$"):
        qc.run(s)


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[inputs]\nn = { rate_limit = -1.0 }\n", "inputs.n.rate_limit"),
        ("[states]\nz = { dq_min = 0.0 }\n", "states.z.dq_min"),
        ("[horizon]\nlength = 700.0\nmax_length = 800.0\n", "horizon.length"),
        ("[[waypoints]]\nx = 1.0\ny = 0.0\nz = 20.0\n[[waypoints]]\nx = 2.0\ny = 0.0\nz = 20.0\n"
         "[[waypoints]]\nx = 3.0\ny = 0.0\nz = 20.0\nspeed = 2.5\n", "waypoints[2].speed"),
        ('[[reference_changes]]\ntime = 10.0\nobjective = "depth"\nstate = "z"\nvalue = -3.0\n',
         "reference_changes[0].value"),
        ('[[reallocations]]\ntime = 10.0\nobjective = "depth"\nactuators = ["delta_r"]\n', "reallocations[0].actuators"),
    ],
)
def test_the_cores_key_paths_reach_the_file_error(text: str, key: str) -> None:
    with pytest.raises(ScenarioError) as error:
        qc.Scenario.from_toml_string(text, "k.toml")
    assert error.value.key == key and str(error.value).startswith(f"k.toml: {key}: "), str(error.value)


# ------------------------------------------------------------------------------ imports

def _module_name(path: Path) -> str:
    """The module's name inside the package: "runner", "scenario.files", "scenario" (its __init__)."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


_FILES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py")) if p.parent != PACKAGE or p.stem not in ("__init__", "__main__")}
_MODULES = sorted(_FILES)
SCENARIO_MODULES = ["scenario.schema", "scenario.validation", "scenario.files", "scenario.scenario"]


@pytest.mark.parametrize("module", SCENARIO_MODULES)
def test_each_scenario_module_imports_alone_in_a_fresh_interpreter(module: str) -> None:
    code = f"import importlib, sys; importlib.import_module('qsscontrol.{module}')"
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)


def _package_imports(module: str, module_level: bool) -> set[str]:
    """The package modules a module imports (by their names inside the package), at module level
    (outside `if TYPE_CHECKING:`) or inside functions."""
    tree = ast.parse(_FILES[module].read_text())
    package = module if _FILES[module].name == "__init__.py" else module.rpartition(".")[0]
    found: set[str] = set()

    def resolve(node: ast.ImportFrom) -> None:
        base = package.split(".") if package else []
        base = base[: len(base) - (node.level - 1)] + (node.module.split(".") if node.module else [])
        target = ".".join(base)
        for alias in node.names:
            sub = f"{target}.{alias.name}" if target else alias.name
            found.add(sub if sub in _FILES or sub == "_core" else target)

    def visit(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            inside = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.ImportFrom) and child.level >= 1 and inside != module_level:
                resolve(child)
            visit(child, inside)

    visit(tree, False)
    return found - {"_core", ""}


def test_module_level_imports_form_a_dag() -> None:
    graph = {m: _package_imports(m, True) & set(_MODULES) for m in _MODULES}
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        if state.get(m) == 1:
            raise AssertionError("import circle: " + " -> ".join([*path, m]))
        if state.get(m) == 2:
            return
        state[m] = 1
        for n in sorted(graph[m]):
            visit(n, [*path, m])
        state[m] = 2

    for m in _MODULES:
        visit(m, [])
    assert graph["scenario.schema"] == set()
    assert "scenario.scenario" not in graph["scenario.validation"] | graph["scenario.files"]
    assert graph["scenario.validation"] & {"control.mpc", "control.mpc_loop"}  # the found graph is not empty


@pytest.mark.parametrize("module", [*SCENARIO_MODULES, "runner"])
def test_the_scenario_modules_import_nothing_of_the_package_inside_functions(module: str) -> None:
    assert _package_imports(module, False) == set()


def test_list_fields_of_the_core_structure_are_copies() -> None:
    """An item read from a list field is a copy, never a reference into the C++ vector, which a
    new list would leave dangling."""
    s = _core.paper_scenario()
    fault = _core.InputFault()
    fault.time, fault.input, fault.value = 1.0, "delta_s", 0.0
    s.faults = [fault]
    kept = s.faults[0]
    kept.time = 5.0
    assert s.faults[0].time == 1.0  # the structure did not change through the copy
    s.faults = []
    assert kept.time == 5.0 and kept.input == "delta_s"
    spec = s.objectives[0]
    s.objectives = s.objectives[1:]
    assert spec.name == "speed"
