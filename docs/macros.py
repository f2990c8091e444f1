"""Numbers the documentation shows, computed while the site is built (mkdocs-macros).

A page that sets `render_macros: true` in its front matter can call the macros below; each runs
the package on a shipped scenario and returns a Markdown table, so that a figure in the docs is
the code's figure of the day and cannot go stale. Runs are cached for one build. Times that
depend on the machine (real-time factors) are measured here, on the machine that builds the
site, and say so.
"""

from __future__ import annotations

import functools
import importlib.util
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc

# The variants of the paper's controller that the paper-results page compares.
PAPER_RULES: dict[str, Callable[[Any], None]] = {
    "default: adaptive, boundary layer, predicted E": lambda s: None,
    "`at_least` 1.8 s, boundary layer, predicted E": lambda s: setattr(s.horizon, "policy", "at_least"),
    "paper's rule, adaptive": lambda s: (setattr(s.controller, "boundary_layer", 0.0),
                                         setattr(s.controller, "gradient", "current")),
    "paper's rule, `at_least` 1.8 s": lambda s: (
        setattr(s.controller, "boundary_layer", 0.0), setattr(s.controller, "gradient", "current"),
        setattr(s.horizon, "policy", "at_least")),
}


@functools.cache
def paper_run(rule: str) -> Any:
    s = qc.paper_scenario()
    PAPER_RULES[rule](s)
    return qc.run(s)


@functools.cache
def shipped_run(name: str) -> Any:
    return qc.run(name)


def _error(result: Any, objective: str, state: str, start: float) -> float:
    reference = result.scenario.objective(objective).reference(state)
    late = result.t >= start
    return float(np.abs(result.state(state)[late] - reference).max())


def _overshoot(result: Any, objective: str, state: str) -> float:
    """How far the state passes its reference, in the direction it travels from its start."""
    reference = result.scenario.objective(objective).reference(state)
    x = result.state(state)
    direction = np.sign(reference - x[0])
    return float(max(0.0, (direction * (x - reference)).max()))


def paper_rule_table() -> str:
    rows: dict[str, list[str]] = {
        "control calculations": [], "mean update rate": [],
        "depth error from 150 s / over the last 100 s": [], "heading error from 60 s": [],
        "largest roll / pitch": [], "depth overshoot": [], "real-time factor (this build's machine)": [],
    }
    for rule in PAPER_RULES:
        r = paper_run(rule)
        rows["control calculations"].append(f"{r.stats['control_calculations']}")
        rows["mean update rate"].append(f"{r.stats['mean_update_rate_hz']:.1f} Hz")
        rows["depth error from 150 s / over the last 100 s"].append(
            f"{_error(r, 'depth', 'z', 150.0):.3f} / {_error(r, 'depth', 'z', r.t[-1] - 100.0):.3f} m")
        rows["heading error from 60 s"].append(f"{_error(r, 'heading', 'psi', 60.0):.4f} rad")
        roll, pitch = (np.degrees(np.abs(r.state(name)).max()) for name in ("phi", "theta"))
        rows["largest roll / pitch"].append(f"{roll:.2f} / {pitch:.1f} deg")
        rows["depth overshoot"].append(f"{_overshoot(r, 'depth', 'z'):.2f} m")
        rows["real-time factor (this build's machine)"].append(f"{r.stats['real_time_factor']:,.0f}x")
    paper = qc.PAPER_STATS
    published = {"control calculations": f"{paper['control_calculations']}",
                 "mean update rate": f"{paper['mean_update_rate_hz']:.0f} Hz",
                 "real-time factor (this build's machine)": f"{paper['real_time_factor']:.0f}x (1.6 GHz laptop)"}
    lines = ["| | " + " | ".join(PAPER_RULES) + " | the paper |", "| --- |" + " --- |" * (len(PAPER_RULES) + 1)]
    for label, cells in rows.items():
        lines.append(f"| {label} | " + " | ".join(cells) + f" | {published.get(label, '')} |")
    return "\n".join(lines)


def remus100_table() -> str:
    r = shipped_run("remus100")
    z_ref = r.scenario.objective("depth").reference("z")
    inside = np.abs(r.state("z") - z_ref) <= 0.5
    first = float(r.t[np.argmax(inside)]) if inside.any() else float("nan")
    last = r.t[-1] - 100.0
    theta = np.degrees(np.abs(r.state("theta")).max())
    rate = r.stats["control_calculations"] / r.t[-1]
    return "\n".join([
        "| REMUS 100, `qsscontrol run remus100` | value |",
        "| --- | --- |",
        f"| depth first within 0.5 m of {z_ref:g} m | {first:.1f} s, overshoot {_overshoot(r, 'depth', 'z'):.2f} m |",
        f"| largest depth / heading / speed error over the last 100 s | {_error(r, 'depth', 'z', last):.2g} m / "
        f"{_error(r, 'heading', 'psi', last):.2g} rad / {_error(r, 'speed', 'u', last):.2g} m/s |",
        f"| largest pitch | {theta:.1f} deg; safe-envelope violations: {len(r.stats['envelope_violations'])} |",
        f"| control calculations | {r.stats['control_calculations']} in {r.t[-1]:g} s ({rate:.0f} Hz) |",
    ])


def box_waypoints() -> str:
    """When the box reaches each waypoint and how near it passes (scenarios/box.toml)."""
    from qsscontrol.results import analysis

    waypoints = analysis.summarize(shipped_run("box"))["waypoints"]
    times = ", ".join(f"{w['time_s']:g}" for w in waypoints if w["reached"])
    distances = [w["distance_m"] for w in waypoints if w["reached"]]
    return (f"It reaches the waypoints at {times} s, {min(distances):.1f}-{max(distances):.1f} m from each"
            if len(distances) == len(waypoints) else f"It reaches {len(distances)} of {len(waypoints)} waypoints")


def box_cross_track_table() -> str:
    from qsscontrol.results import analysis

    legs = analysis.summarize(shipped_run("box"))["cross_track"]
    return "\n".join([
        "| leg | " + " | ".join(f"{leg['leg'] + 1}" for leg in legs) + " |",
        "| --- |" + " --- |" * len(legs),
        "| max / RMS [m] | " + " | ".join(f"{leg['max_m']:.2f} / {leg['rms_m']:.2f}" for leg in legs) + " |",
    ])


SWEEPS = Path(__file__).resolve().parents[1] / "sweeps"


@functools.cache
def sweep_table(name: str) -> Any:
    """The table of a shipped sweep spec, run serially into a temporary folder."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        return qc.sweep(SWEEPS / f"{name}.toml", Path(folder) / name)


def quantum_horizon_table() -> str:
    """Depth error at the end and mean update rate per (dQrel, T) of sweeps/quantum_horizon.toml."""
    t = sweep_table("quantum_horizon")
    lengths = sorted(t["horizon.length"].unique())
    lines = ["| dQrel \\ T | " + " | ".join(f"{T:g} s" for T in lengths) + " |",
             "| --- |" + " --- |" * len(lengths)]
    for dq, rows in t.groupby("quantum.dq_rel"):
        cells = []
        for T in lengths:
            row = rows[rows["horizon.length"] == T].iloc[0]
            if row["status"] != "ok":
                cells.append(f"{row['status']}")
            else:
                cells.append(f"{abs(row['final_error.depth.z']):.4f} m, {row['update_rate_hz']:.1f} Hz")
        lines.append(f"| {dq:g} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def envelope_map_table() -> str:
    """Heading settling time (2 % band) per start speed and heading reference of sweeps/envelope_map.toml."""
    t = sweep_table("envelope_map")
    speed_key = "states.u.initial"
    heading_key = "objectives[1].references[0]"  # the heading objective's psi_r
    headings = sorted(t[heading_key].unique())
    lines = ["| start speed \\ heading reference | " + " | ".join(f"{h:g} rad" for h in headings) + " |",
             "| --- |" + " --- |" * len(headings)]
    for speed, rows in t.groupby(speed_key):
        cells = []
        for h in headings:
            row = rows[rows[heading_key] == h].iloc[0]
            settle = row["settling_time.heading.psi"]
            cells.append(row["status"] if row["status"] != "ok" else ("-" if settle != settle else f"{settle:.1f} s"))
        lines.append(f"| {speed:g} m/s | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def monte_carlo_summary() -> str:
    """The Monte Carlo study of sweeps/monte_carlo_paper.toml in a few figures."""
    t = sweep_table("monte_carlo_paper")
    ok = t[t["status"] == "ok"]
    z = ok["final_error.depth.z"]
    psi = ok["final_error.heading.psi"].abs()
    rate = ok["update_rate_hz"]
    settled = ok["settling_time.depth.z"].notna()
    return "\n".join([
        "| Monte Carlo of the paper's manoeuvre | value |",
        "| --- | --- |",
        f"| runs that completed | {len(ok)} of {len(t)} |",
        f"| depth error at the end: median, 5-95 % | {z.median():.4f} m, {z.quantile(0.05):.4f} .. {z.quantile(0.95):.4f} m |",
        f"| largest heading error at the end | {psi.max():.2g} rad |",
        f"| mean update rate, 5-95 % | {rate.quantile(0.05):.1f} .. {rate.quantile(0.95):.1f} Hz |",
        f"| runs whose depth settles into its band | {int(settled.sum())} of {len(ok)} |",
    ])


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _preset_value(scenario: Any, attr: str) -> str:
    value: Any = scenario
    for part in attr.split("."):
        value = getattr(value, part, None)
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:g}"
    return f"`{value!r}`" if isinstance(value, str) else f"{value}"


def _key_table(fields: Any, scenario: Any = None) -> str:
    head = "| key | type | unit | preset | meaning |" if scenario is not None else "| key | type | meaning |"
    lines = [head, "| --- | --- | --- | --- | --- |" if scenario is not None else "| --- | --- | --- |"]
    for f in fields:
        kind = f.kind.__name__ if isinstance(f.kind, type) else f.kind
        required = " (required)" if f.required else ""
        if scenario is not None:
            lines.append(f"| `{f.key}` | {kind} | {_cell(f.unit)} | {_preset_value(scenario, f.attr)} | "
                         f"{_cell(f.help)}{required} |")
        else:
            lines.append(f"| `{f.key}` | {kind} | {_cell(f.help)}{required} |")
    return "\n".join(lines)


def scenario_key_reference() -> str:
    """Every key of a scenario file, from the one table that the reader, writer and checks use."""
    from qsscontrol import _core
    from qsscontrol.scenario import schema

    preset = qc.paper_scenario()
    out: list[str] = []
    sections: dict[str | None, list[Any]] = {}
    for f in schema.SCALARS:
        sections.setdefault(f.section, []).append(f)
    for section, fields in sections.items():
        out += [f"## {'Top level' if section is None else f'[{section}]'}", "", _key_table(fields, preset), ""]
    out += ["## [states] and [inputs]", "",
            "One inline table per state, `name = { initial = ..., dq_min = ... }`, and per input:", "",
            _key_table(schema.STATE_KEYS.values()), "", _key_table(schema.INPUT_KEYS.values()), ""]
    for name, fields in schema.LISTS.items():
        out += [f"## [[{name}]]", "", "An array of tables; a file that has one replaces the preset's list.", "",
                _key_table(fields.values()), ""]
    out += ["## [controller.mpc]", "", _key_table(schema.MPC_KEYS.values()), ""]
    models = list(_core.plant_models())
    for kind in schema.gain_tables():  # every registered kind with a gain table, from the core's registry
        tuned: dict[str, dict[str, float]] = {}
        for model in models:
            try:
                tuned[model] = _core.controller_default_gains(kind, model)
            except ValueError:  # no tuned set for this vehicle: a scenario gives every gain
                pass
        info = _core.controller_kind_info(kind)
        out += [f"## [controller.{kind}]", "",
                f"{info['description']}. Any gain left out takes the table's default, or the plant's tuned value "
                "where the default is the vehicle's.", "",
                "| gain | rule | default | meaning | " + " | ".join(tuned) + " |",
                "| --- | --- | --- | --- | " + " | ".join("---" for _ in tuned) + " |"]
        for row in _core.controller_gain_table(kind):
            default = "the vehicle's" if row["default"] is None else f"{row['default']:g}"
            values = " | ".join(f"{tuned[m].get(row['name'], '')}" for m in tuned)
            out.append(f"| `{row['name']}` | {_cell(row['rule_text'])} | {default} | {_cell(row['doc'])} | {values} |")
        out.append("")
    for table, fields in schema.ESTIMATION_TABLES.items():
        title = "[sensors.<name>]" if table == "sensors" else f"[{table}]"
        out += [f"## {title}", "", _key_table(fields.values()), ""]
    return "\n".join(out)


def define_env(env: Any) -> None:
    """The mkdocs-macros entry point."""
    env.macro(paper_rule_table)
    env.macro(remus100_table)
    env.macro(quantum_horizon_table)
    env.macro(monte_carlo_summary)
    env.macro(envelope_map_table)
    env.macro(box_waypoints)
    env.macro(box_cross_track_table)
    env.macro(scenario_key_reference)
    # mkdocs-macros loads this file by path: its folder, docs/, is not on sys.path for the siblings.
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import macros_guides
    import macros_results

    macros_results.define_env(env)
    macros_guides.define_env(env)
    # The mutation table of the development page, from the harness's own list (scripts/ is no package).
    spec = importlib.util.spec_from_file_location(
        "mutations_script", Path(__file__).resolve().parents[1] / "scripts" / "mutations.py")
    assert spec is not None and spec.loader is not None
    mutations = sys.modules.setdefault(spec.name, importlib.util.module_from_spec(spec))  # dataclasses look their module up
    spec.loader.exec_module(mutations)
    env.macro(mutations.markdown_table, "mutation_table")
