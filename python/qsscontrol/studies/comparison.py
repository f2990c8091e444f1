"""Controllers side by side: one scenario flown by objective directed control and the baselines
(PID, sliding mode) in the same QSS2 closed loop, with one table of what each achieves and
what each costs.

    result = qsscontrol.compare("paper", controllers=["odc", "pid", "smc", "mpc"])
    result.table()            # pandas DataFrame, one row per controller
    result.save("out/cmp")    # compare.json, compare.csv, compare.md, overlay figures

Every controller runs in C++ in the same loop: the same plant, QSS2 quanta, actuator limits,
faults and reference changes (cpp/controllers/controller_registry.hpp). The baselines are
sampled (20 Hz by default) and hold their commands through the actuators' zero-order hold;
ODC computes after every integrator event.

CPU time per update is measured in process: each control calculation is timed with two clock
reads around it (the baselines' own update, and ODC's update through a timing wrapper). The
result's profile (the share of the wall time in control calculations) is reported next to
it as a check.

`run_outcome(run, criteria)` judges a run by the pass/fail rules (comparison_metrics.HoldCriteria;
a guided run by its waypoints); scripts/compare_matrix.py applies it to every scenario of the
harness. A controller whose run stops with a SimulationError (the model's domain left, the
envelope's "stop") gets a row with the error instead of a run; the others still fly.

The MPC (qsscontrol.control.mpc, Python and OSQP) runs in the same loop as a Python law sampled by the
C++ callback controller (qsscontrol.control.mpc_loop.run_mpc); its per-update time includes the Python call.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..control.mpc_loop import mpc_config, run_mpc
from ..control.runs import ControllerRun, run_controller, run_from_raw  # noqa: F401  (the comparison's names)
from ..plant_models import STATE_MEANINGS
from ..results.analysis import integrated_absolute_error
from ..scenario.scenario import Scenario, resolve_scenario
from ..scenario.schema import python_table
from ..scenario.validation import validate
from .comparison_metrics import (ENVELOPE_CRITERIA, HoldCriteria, HoldOutcome, actuator_metrics, energy_proxy,
                                 hold_outcome, tracking_metrics, wrap_angle)

if TYPE_CHECKING:  # pragma: no cover
    import pandas

NOT_IN_LOOP: dict[str, str] = {}  # every kind is in the QSS2 loop (mpc: a Python law, control/mpc_loop.py)


def controller_kinds() -> tuple[str, ...]:
    """The kinds compare can fly: the core's registry at the call (a kind registered later is seen)."""
    return tuple(_core.controller_kinds())


def __getattr__(name: str) -> tuple[str, ...]:
    # KINDS and IN_LOOP, computed when read: every registered kind flies in the loop.
    if name in ("KINDS", "IN_LOOP"):
        return controller_kinds()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# Reversals are counted above this change per sample (the settled loops' sampled-data wobble
# would count hundreds otherwise; docs/baselines.md).
REVERSAL_DEADBAND = 1e-4
# The NPS AUV's attitude angles, for a run that does not say which plant it flew; a run of a
# compare names its plant, whose descriptor then says which states are angles.
ANGLES = ("phi", "theta", "psi")
# Settling bands: 2 % of the step, with floors for a zero step (unit: band).
BAND_FRACTION = 0.02
ZERO_STEP_BAND = {"m": 0.05, "rad": 0.005, "m/s": 0.01, "rad/s": 0.005}


@dataclass
class ComparisonResult:
    """The comparison of one scenario: a row per controller (`rows`) and each run (`runs`)."""

    scenario: str
    rows: list[dict[str, Any]]
    runs: dict[str, ControllerRun] = field(default_factory=dict)
    lower: list[float] = field(default_factory=list)
    upper: list[float] = field(default_factory=list)

    def table(self) -> pandas.DataFrame:
        """One row per controller, indexed by its name."""
        import pandas as pd

        return pd.DataFrame(self.rows).set_index("controller")

    def to_dict(self) -> dict[str, Any]:
        """compare.json: the scenario's label and the rows (plain JSON: NaN and inf as null)."""
        return {"scenario": self.scenario, "rows": [_plain(r) for r in self.rows]}

    def markdown(self, columns: Sequence[str] | None = None) -> str:
        """The table as Markdown (all columns, or `columns`); '-' for a missing value."""
        cols = list(columns) if columns else [k for k in self.rows[0] if k != "controller"]
        lines = ["| controller | " + " | ".join(cols) + " |", "| --- |" + " --- |" * len(cols)]
        for r in self.rows:
            lines.append(f"| {r['controller']} | " + " | ".join(_fmt(r.get(c)) for c in cols) + " |")
        return "\n".join(lines) + "\n"

    def figures(self) -> dict[str, Any]:
        """The overlay figures by file name (matplotlib Figures, not yet saved): compare_states.png
        (the plant's depth, heading and surge speed, then its other attitude angles: pitch and
        roll on an AUV) and compare_inputs.png (every actuator), one colour per controller;
        references dashed: one black line when every controller had the same, else each
        controller's own (guidance follows each vehicle's position) in its colour. Names, units
        and which states are angles come from the plant's descriptor; angles, and inputs in rad,
        are drawn in degrees (the runs keep radians). matplotlib is imported here only."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        runs = list(self.runs.values())
        if not runs:
            return {}
        colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
        states, inputs, roles = _plant_of(runs[0])
        out: dict[str, Any] = {}
        panels = [(name, f"{role} {name}") for role, name in (("depth", roles.get("depth")),
                                                              ("heading", roles.get("heading")),
                                                              ("speed", roles.get("surge")))
                  if name in runs[0].state_names]
        panels += [(name, f"{STATE_MEANINGS.get(name, 'angle')} {name}") for name in _attitude(runs[0], states, roles)]
        fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.2 * len(panels)), sharex=True, squeeze=False)
        for ax, (name, label) in zip(axes[:, 0], panels):
            scale, unit = _shown(str(states[name]["unit"]), bool(states[name]["angle"]))
            for k, run in enumerate(runs):
                ax.plot(run.t, scale * run.state(name), color=colours[k % len(colours)], label=run.name, lw=1.2)
            refs = [(run, _reference_of(run, name)) for run in runs]
            if refs[0][1] is not None:
                same = all(r is not None and len(r) == len(refs[0][1]) and np.array_equal(r, refs[0][1])
                           for _, r in refs)
                if same:
                    ax.plot(runs[0].t, scale * refs[0][1], "k--", lw=0.9, label="reference")
                else:
                    for k, (run, r) in enumerate(refs):
                        if r is not None:
                            ax.plot(run.t, scale * r, "--", color=colours[k % len(colours)], lw=0.8,
                                    label=f"{run.name} reference")
            ax.set_ylabel(f"{label} [{unit}]")
            if name == roles.get("depth"):
                ax.invert_yaxis()  # depth down
        _finish(fig, axes[:, 0], self.scenario)
        out["compare_states.png"] = fig
        names = runs[0].input_names
        fig, axes = plt.subplots(len(names), 1, figsize=(9, 1.9 * len(names)), sharex=True, squeeze=False)
        for ax, name in zip(axes[:, 0], names):
            scale, unit = _shown(str(inputs.get(name, {}).get("unit", "")), False)
            for k, run in enumerate(runs):
                ax.plot(run.t, scale * run.input(name), color=colours[k % len(colours)], label=run.name, lw=1.2)
            ax.set_ylabel(f"{name} [{unit}]")
        _finish(fig, axes[:, 0], self.scenario)
        out["compare_inputs.png"] = fig
        return out

    def plot(self, out: str | Path, dpi: int = 110) -> list[Path]:
        """Writes the overlay figures (`figures`) into the folder `out`; returns their paths."""
        figures = self.figures()  # selects the Agg backend before pyplot is imported here
        import matplotlib.pyplot as plt

        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        paths: list[Path] = []
        for name, fig in figures.items():
            paths.append(folder / name)
            fig.savefig(paths[-1], dpi=dpi)
            plt.close(fig)
        return paths

    def save(self, out: str | Path, figures: bool = True) -> list[Path]:
        """Writes compare.json, compare.csv, compare.md and (with `figures`) the overlays."""
        folder = Path(out)
        folder.mkdir(parents=True, exist_ok=True)
        paths = [folder / "compare.json", folder / "compare.csv", folder / "compare.md"]
        paths[0].write_text(json.dumps(self.to_dict(), indent=2) + "\n")
        self.table().to_csv(paths[1])
        paths[2].write_text(self.markdown())
        if figures:
            paths += self.plot(folder)
        return paths


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            return "-"
        return f"{value:.4g}"
    return str(value)


def _shown(unit: str, angle: bool) -> tuple[float, str]:
    """The factor and unit a value is drawn in: angles (an angle state, or an input in rad) in
    degrees, anything else in its own unit ("-" for none)."""
    if angle or unit == "rad":
        return 180.0 / math.pi, "deg"
    return 1.0, unit or "-"


def _finish(fig: Any, axes: Any, title: str) -> None:
    """The overlays' common frame: a grid on each panel, the legend in the top one, the time axis
    under the lowest, the scenario's name as the title."""
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()


def _reference_of(run: ControllerRun, state: str) -> NDArray[np.float64] | None:
    for i, label in enumerate(run.reference_labels):
        if label.rsplit(".", 1)[1] == state:
            return run.references[:, i]
    return None


def core_scenario(scenario: Scenario | Any | str | Path) -> tuple[Any, str]:
    """The core's structure (`_core.Scenario`) of a scenario and its label: a Scenario, a name or
    file (validated as `run` does), or a `_core.Scenario` as given (any registered plant)."""
    if isinstance(scenario, _core.Scenario):
        return scenario, f"{scenario.plant.model}_scenario"
    spec = resolve_scenario(scenario)
    validate(spec.scenario, "scenario")
    return spec.scenario.to_core(), spec.label


def _objective(name: str, states: list[str], weights: list[float], references: list[float],
               actuators: list[str]) -> Any:
    spec = _core.ObjectiveSpec()
    spec.name, spec.states, spec.weights, spec.references, spec.actuators = name, states, weights, references, actuators
    return spec


def _cruising(model: str, speed: float, depth: float) -> NDArray[np.float64]:
    """A start at rest but for the surge speed and the depth, placed by the plant's roles."""
    d = _core.plant_descriptor(model)
    names = [str(x["name"]) for x in d["states"]]
    x0 = np.zeros(len(names))
    x0[names.index(d["roles"]["surge"])], x0[names.index(d["roles"]["depth"])] = speed, depth
    return x0


def npsauv_manoeuvre(t_end: float = 300.0, sample_period: float = 0.1) -> Any:
    """The paper's objectives and actuator sets on the NPS AUV II (ODC has the bow planes too; the
    baselines drive rudder, stern plane and propeller only), but from 1.5 m/s trim rather than
    1.1 m/s, as the baselines were tuned and docs/baselines.md measures them; the inputs, limits,
    penalties, quanta and u_f left to the plant's descriptor. A `_core.Scenario`."""
    s = _core.paper_scenario()
    s.plant.model, s.plant.variant, s.plant.parameters = "npsauv", "", {}
    s.x0 = _cruising("npsauv", speed=1.5, depth=10.0)
    for name in ("u0", "rate_limit", "lower", "upper", "u_f", "dq_min"):
        setattr(s, name, np.zeros(0))
    s.P = np.zeros((0, 0))
    s.t_end, s.sample_period = float(t_end), float(sample_period)
    s.reference_changes, s.faults, s.reallocations, s.guidance.waypoints = [], [], [], []
    return s


def remus100_manoeuvre(t_end: float = 300.0, sample_period: float = 0.1) -> Any:
    """The same manoeuvre on REMUS 100: straight and level at 1.5 m/s and 10 m on the plant's trim,
    references 30 m, 0.9 rad, 1.5 m/s from t = 0; speed by n, heading by delta_r, depth and
    pitch rate by delta_s."""
    s = npsauv_manoeuvre(t_end, sample_period)
    s.plant.model = "remus100"
    s.x0 = _cruising("remus100", speed=1.5, depth=10.0)
    s.objectives = [
        _objective("speed", ["u"], [10.0], [1.5], ["n"]),
        _objective("heading", ["psi"], [2.0], [0.9], ["delta_r"]),
        _objective("depth", ["z", "q"], [1.0, 3.0], [30.0, 0.0], ["delta_s"]),
    ]
    return s


def _limits(scenario: Any) -> tuple[list[float], list[float]]:
    d = _core.plant_descriptor(scenario.plant.model, scenario.plant.variant, dict(scenario.plant.parameters))
    lower = [float(i["lower"]) for i in d["inputs"]]
    upper = [float(i["upper"]) for i in d["inputs"]]
    given_lower, given_upper = np.asarray(scenario.lower), np.asarray(scenario.upper)
    if given_lower.size == len(lower):
        lower = [float(v) for v in given_lower]
    if given_upper.size == len(upper):
        upper = [float(v) for v in given_upper]
    return lower, upper


def _plant_of(run: ControllerRun) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any]], dict[str, Any]]:
    """The descriptor's entry of each state (unit, angle) and each input (unit, limits) of the
    run's plant by name, and its roles: from the plant the run names (run_from_raw records it);
    without one, the NPS AUV's layout by the states' names, and no units."""
    plant = run.stats.get("plant")
    if plant:
        d = _core.plant_descriptor(plant["model"], plant["variant"], dict(plant["parameters"]))
        return ({str(x["name"]): dict(x) for x in d["states"]}, {str(x["name"]): dict(x) for x in d["inputs"]},
                dict(d["roles"]))
    states = {name: {"name": name, "unit": "", "angle": name in ANGLES} for name in run.state_names}
    return states, {}, {"depth": "z" if "z" in run.state_names else None,
                        "heading": "psi" if "psi" in run.state_names else None}


def _attitude(run: ControllerRun, states: Mapping[str, Mapping[str, Any]], roles: Mapping[str, Any]) -> list[str]:
    """The attitude angles besides the heading (pitch, roll): the angle states that are not the
    heading's, in the order theta, phi where those names are the plant's."""
    angles = [name for name in run.state_names if states[name]["angle"] and name != roles.get("heading")]
    return sorted(angles, key=lambda name: (name != "theta", name != "phi"))


def metrics_row(run: ControllerRun, lower: Sequence[float], upper: Sequence[float],
                propeller: str = "n") -> dict[str, Any]:
    """The table's row for one run (compare_metrics on the samples)."""
    states, _, roles = _plant_of(run)
    t = run.t
    span = float(t[-1] - t[0])
    row: dict[str, Any] = {"controller": run.name, "loop": "QSS2"}
    for i, label in enumerate(run.reference_labels):
        state = label.rsplit(".", 1)[1]
        y, r = run.state(state), run.references[:, i]
        if states[state]["angle"]:
            y = r + wrap_angle(y - r)  # the short-way error, whichever branch y and r are on
        changes = np.nonzero(r[1:] != r[:-1])[0]
        k = int(changes[-1]) + 1 if len(changes) else 0
        step = abs(float(r[-1]) - float(y[k]))
        band = BAND_FRACTION * step if step > 0 else 0.0
        if band <= 0.0:
            band = ZERO_STEP_BAND.get(str(states[state]["unit"]), 1e-3)
        m = tracking_metrics(t[k:], y[k:], r[k:], band=band)
        row[f"{label}.iae"] = integrated_absolute_error(t, y, r)  # over the whole run, as run_metrics
        row[f"{label}.overshoot"] = m.overshoot
        row[f"{label}.settling_s"] = m.settling_time
    for i, name in enumerate(run.input_names):
        u = run.u[:, i]
        if np.all(u == u[0]):
            continue  # an input nobody moved (the NPS AUV's bow planes under the baselines)
        a = actuator_metrics(t, u, float(lower[i]), float(upper[i]), deadband=REVERSAL_DEADBAND)
        row[f"{name}.travel"] = a.travel
        row[f"{name}.at_limits_s"] = a.time_at_limits
        row[f"{name}.reversals"] = a.rate_reversals
    if propeller in run.input_names:
        row["energy_proxy_s"] = energy_proxy(t, run.input(propeller))
    depth = roles.get("depth")
    row["min_depth_m"] = float(run.state(depth).min()) if depth in run.state_names else None
    for state in _attitude(run, states, roles):
        row[f"max_abs_{state}_rad"] = float(np.abs(run.state(state)).max())
    if run.stats.get("waypoints"):
        row["waypoints_reached"] = len(run.stats["waypoint_reached_times"])
        row["waypoints"] = run.stats["waypoints"]
    calc = run.stats["control_calculations"]
    row["updates"] = calc
    row["update_rate_hz"] = calc / span if span > 0 else None
    times = run.update_times
    row["cpu_timing"] = "per update" if run.stats["timed"] else "profile share only"
    row["cpu_median_us"] = float(np.median(times)) * 1e6 if times.size else None
    row["cpu_p99_us"] = float(np.percentile(times, 99)) * 1e6 if times.size else None
    row["cpu_per_sim_s_us"] = (run.stats["update_time_total_s"] / span * 1e6 if span > 0 and run.stats["timed"]
                               else None)
    # The profile's control share of the wall time, per update: a check of the timing above.
    share = run.stats["control_fraction"] * run.stats["wall_time_s"]
    row["profile_us_per_update"] = share / calc * 1e6 if calc else None
    row["real_time_factor"] = run.stats["real_time_factor"]
    row["envelope_violations"] = len(run.stats["envelope_violations"])
    return row


def run_outcome(run: ControllerRun, criteria: HoldCriteria = ENVELOPE_CRITERIA) -> HoldOutcome:
    """Whether a run flew its manoeuvre by `criteria` (comparison_metrics.hold_outcome on the
    depth and heading objectives' recorded references). A guided run (waypoints) is judged on
    reaching every waypoint instead of holding depth and heading (its references move with the
    vehicle): "waypoints" fails when one was not reached. A run the safe-envelope monitor flagged
    fails "envelope" too (it checks the exact state between samples)."""
    def ref(state: str) -> NDArray[np.float64]:
        r = _reference_of(run, state)
        return r if r is not None else run.state(state)  # no objective term: hold what it does

    states, _, roles = _plant_of(run)
    depth, heading = roles.get("depth"), roles.get("heading")
    if depth not in run.state_names or heading not in run.state_names:
        raise ValueError(f"run_outcome judges depth and heading: the plant has no depth or heading role "
                         f"(its roles: {roles})")
    # Pitch and roll: the other attitude angles (a plant without them holds none: zeros).
    attitude = [run.state(name) for name in _attitude(run, states, roles)][:2]
    attitude += [np.zeros_like(run.t)] * (2 - len(attitude))
    outcome = hold_outcome(run.t, run.state(depth), run.state(heading), attitude[0], attitude[1],
                           ref(depth), ref(heading), criteria)
    failed = list(outcome.failed)
    if run.stats.get("waypoints"):
        failed = [f for f in failed if f not in ("depth", "heading")]
        if len(run.stats["waypoint_reached_times"]) < run.stats["waypoints"]:
            failed.append("waypoints")
    if run.stats["envelope_violations"]:
        failed.append("envelope")
    return HoldOutcome(outcome.depth_error, outcome.heading_error, outcome.shallowest, outcome.pitch,
                       outcome.roll, tuple(failed))


def compare(scenario: Scenario | Any | str | Path,
            controllers: Sequence[str] = ("odc", "pid", "smc", "mpc"),
            gains: Mapping[str, Mapping[str, float]] | None = None,
            memory_budget: int = 0) -> ComparisonResult:
    """Flies `scenario` under each controller and tabulates per objective term IAE, overshoot
    and settling time; actuator travel, time at limits and rate reversals; energy proxy
    (integral of (n / 1000 rpm)^3); control updates and their rate; CPU time per update (median,
    99th percentile) and per simulated second; the real-time factor.

    `scenario`: a Scenario, a shipped name, a TOML path, or a `_core.Scenario` (any plant, e.g.
    remus100_manoeuvre()). `gains`: per kind, gains over the tuned defaults
    (qsscontrol._core.controller_gain_names lists them). Unknown kinds raise ValueError.
    """
    core, label = core_scenario(scenario)
    # Each kind's gains: its [controller.<kind>] table in the scenario, then `gains` over them.
    tables = (scenario.controller.tables() if isinstance(scenario, Scenario)
              else {} if isinstance(scenario, _core.Scenario) else resolve_scenario(scenario).scenario.controller.tables())
    if isinstance(scenario, _core.Scenario):
        tables[scenario.controller.kind] = dict(scenario.controller.gains)
    known = controller_kinds()
    unknown = [c for c in controllers if c not in known]
    if unknown:
        raise ValueError(f"controllers: unknown {unknown}; known: {', '.join(known)}")
    if not controllers:
        raise ValueError("controllers: name at least one")
    lower, upper = _limits(core)
    result = ComparisonResult(label, [], {}, lower, upper)
    for kind in controllers:
        reallocations = list(core.reallocations)
        ignored = kind != "odc" and len(reallocations) > 0
        if ignored:
            # A baseline has no actuator sets to reallocate: it flies the scenario without them.
            core.reallocations = []
        try:
            if python_table(kind):  # a Python law in the QSS2 loop (mpc_loop), its table over the tuned design
                settings = {**tables.get(kind, {}), **(gains or {}).get(kind, {})}
                run = run_mpc(core, mpc_config(core, settings), memory_budget=memory_budget)
            else:
                run = run_controller(core, kind, {**tables.get(kind, {}), **(gains or {}).get(kind, {})}, memory_budget)
        except (_core.SimulationError, _core.ModelDomainError) as exc:
            if isinstance(exc, _core.MemoryBudgetError):
                raise  # the run's settings, not the controller
            # A controller that cannot fly the case (the model's domain left, a diverging run,
            # the envelope's "stop"): its row says why, the others still run.
            result.rows.append({"controller": kind, "loop": "QSS2", "error": str(exc)})
            continue
        finally:
            core.reallocations = reallocations
        result.runs[kind] = run
        row = metrics_row(run, lower, upper)
        if ignored:
            row["loop"] = "QSS2 (reallocations ignored: no actuator sets)"
        result.rows.append(row)
    return result
