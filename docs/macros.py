"""Numbers the documentation shows, computed while the site is built (mkdocs-macros).

A page that sets `render_macros: true` in its front matter can call the macros below; each runs
the package on a shipped scenario and returns a Markdown table, so that a figure in the docs is
the code's figure of the day and cannot go stale. Runs are cached for one build. Times that
depend on the machine (real-time factors) are measured here, on the machine that builds the
site, and say so.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any

import numpy as np

import qsscontrol as qc

# The variants of the paper's controller that the paper-results page compares.
PAPER_RULES: dict[str, Callable[[Any], None]] = {
    "default: adaptive, boundary layer, predicted E": lambda s: None,
    "`at_least` 1.8 s, boundary layer, predicted E": lambda s: setattr(s, "horizon_policy", "at_least"),
    "paper's rule, adaptive": lambda s: (setattr(s, "boundary_layer", 0.0), setattr(s, "gradient", "current")),
    "paper's rule, `at_least` 1.8 s": lambda s: (
        setattr(s, "boundary_layer", 0.0), setattr(s, "gradient", "current"), setattr(s, "horizon_policy", "at_least")),
}


@functools.cache
def paper_run(rule: str) -> Any:
    import warnings

    s = qc.paper_scenario()
    with warnings.catch_warnings():  # the flat names are the short way to say it here
        warnings.simplefilter("ignore", DeprecationWarning)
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


def define_env(env: Any) -> None:
    """The mkdocs-macros entry point."""
    env.macro(paper_rule_table)
    env.macro(remus100_table)
