"""The comparison matrix: every scenario of the harness under every controller.

    .venv/bin/python scripts/compare_matrix.py [--out out/compare_matrix] [--controllers odc,pid,smc]
                                                [--cases paper,box,...] [--figures paper,box] [--no-csv]

Cases: the paper's manoeuvre (scenarios/paper.toml), the 21 envelope cases
(scenarios/envelope/*.toml), the box (scenarios/box.toml, waypoint guidance), REMUS 100
(scenarios/remus100.toml) and the paper's manoeuvre with the stern plane stuck at 0 from 5 s
(`paper_stuck_stern`: ODC drops it from the depth set and dives with the bow planes; the
baselines' stern channel is lost, nothing takes over). Each is flown by qsscontrol.studies.comparison in
the same QSS2 loop; mpc is added when compare runs it in the loop (not while it is marked
NOT_IN_LOOP).

Criteria (compare_metrics): the paper's manoeuvre, on both vehicles and stuck, depth
within 0.5 m from 150 s and heading within 0.02 rad from 90 s; the envelope cases both bands
over the last 100 s; the box every waypoint reached. All: never above the
surface, |theta| <= 40 deg, |phi| <= 10 deg, no safe-envelope violation.

Writes matrix.csv, matrix.md (the full table and the envelope summary) and, for --figures, the
overlay figures of those cases into OUT/<case>/.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from qsscontrol import _core
from qsscontrol.studies.comparison import ComparisonResult, compare, core_scenario, run_outcome
from qsscontrol.studies.comparison_metrics import ENVELOPE_CRITERIA, PAPER_CRITERIA, HoldCriteria

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
STUCK_TIME = 5.0  # [s] the stern plane sticks at 0 before the dive has gone far


@dataclass(frozen=True)
class Case:
    name: str
    group: str  # "paper", "envelope", "box", "remus100", "fault"
    file: Path
    criteria: HoldCriteria
    stuck: str | None = None  # an input stuck at 0 from STUCK_TIME

    def scenario(self) -> Any:
        """The core scenario (validated as `qsscontrol run` does), with the fault added."""
        core, _ = core_scenario(self.file)
        if self.stuck:
            fault = _core.InputFault()
            fault.time, fault.input, fault.value = STUCK_TIME, self.stuck, 0.0
            core.faults = [*core.faults, fault]
        return core


def cases() -> list[Case]:
    out = [Case("paper", "paper", SCENARIOS / "paper.toml", PAPER_CRITERIA)]
    out += [Case(p.stem, "envelope", p, ENVELOPE_CRITERIA) for p in sorted((SCENARIOS / "envelope").glob("*.toml"))]
    out.append(Case("box", "box", SCENARIOS / "box.toml", ENVELOPE_CRITERIA))
    out.append(Case("remus100", "remus100", SCENARIOS / "remus100.toml", PAPER_CRITERIA))
    out.append(Case("paper_stuck_stern", "fault", SCENARIOS / "paper.toml", PAPER_CRITERIA, stuck="delta_s"))
    return out


def default_controllers() -> list[str]:
    """odc, pid, smc, and mpc once compare flies it in the loop."""
    not_in_loop = getattr(importlib.import_module("qsscontrol.studies.comparison"), "NOT_IN_LOOP", {})  # the mpc row's marker while it is outside
    mpc = "mpc" not in not_in_loop and importlib.util.find_spec("osqp") is not None  # the MPC's QP solver
    return ["odc", "pid", "smc"] + (["mpc"] if mpc else [])


def _get(row: dict[str, Any], key: str) -> Any:
    v = row.get(key)
    return None if isinstance(v, float) and not math.isfinite(v) else v


def matrix_rows(case: Case, result: ComparisonResult) -> list[dict[str, Any]]:
    """One row per controller of a case: what it achieved, whether it flew, what it cost."""
    rows = []
    for r in result.rows:
        kind = r["controller"]
        row: dict[str, Any] = {"case": case.name, "group": case.group, "controller": kind, "loop": r.get("loop")}
        run = result.runs.get(kind)
        if run is None:  # not flown: mpc outside the loop, or a run that stopped with an error
            row["flies"] = False if "error" in r else None
            row["failed"] = f"error: {r['error']}" if "error" in r else "not flown"
            rows.append(row)
            continue
        outcome = run_outcome(run, case.criteria)
        row["flies"] = outcome.ok
        row["failed"] = ",".join(outcome.failed)
        row["depth_error_m"] = outcome.depth_error
        row["heading_error_rad"] = outcome.heading_error
        row["depth_settling_s"] = _get(r, "depth.z.settling_s")
        row["heading_settling_s"] = _get(r, "heading.psi.settling_s")
        row["depth_iae_ms"] = _get(r, "depth.z.iae")
        row["heading_iae_rads"] = _get(r, "heading.psi.iae")
        row["depth_overshoot_m"] = _get(r, "depth.z.overshoot")
        row["max_pitch_deg"] = math.degrees(outcome.pitch)
        row["max_roll_deg"] = math.degrees(outcome.roll)
        row["min_depth_m"] = outcome.shallowest
        row["envelope_violations"] = len(run.stats["envelope_violations"])
        row["violated"] = "; ".join(run.stats["envelope_violations"])
        if run.stats.get("waypoints"):
            row["waypoints"] = f"{len(run.stats['waypoint_reached_times'])}/{run.stats['waypoints']}"
        for name in run.input_names:
            if name == "n":
                continue
            row[f"{name}_travel_rad"] = r.get(f"{name}.travel", 0.0)  # absent: the input never moved
        row["n_travel_rpm"] = r.get("n.travel", 0.0)
        row["updates"] = r["updates"]
        row["cpu_median_us"] = r["cpu_median_us"]
        row["cpu_p99_us"] = r["cpu_p99_us"]
        row["cpu_timing"] = r["cpu_timing"]
        rows.append(row)
    return rows


def run_case(case: Case, controllers: Sequence[str]) -> tuple[ComparisonResult, list[dict[str, Any]], float]:
    t0 = time.perf_counter()
    result = compare(case.scenario(), controllers=controllers)
    result.scenario = case.name
    return result, matrix_rows(case, result), time.perf_counter() - t0


# ----------------------------------------------------------------------------------- tables

COLUMNS = [("case", "case"), ("controller", "ctrl"), ("flies", "flies"), ("failed", "fails"),
           ("depth_settling_s", "depth settles s"), ("heading_settling_s", "heading settles s"),
           ("depth_iae_ms", "depth IAE m s"), ("heading_iae_rads", "heading IAE rad s"),
           ("depth_overshoot_m", "depth overshoot m"), ("depth_error_m", "depth err m"),
           ("heading_error_rad", "heading err rad"), ("max_pitch_deg", "max pitch deg"),
           ("max_roll_deg", "max roll deg"), ("envelope_violations", "envelope viol."),
           ("plane_travel_rad", "plane travel rad"), ("delta_s_travel_rad", "stern travel rad"),
           ("updates", "updates"), ("cpu_median_us", "CPU us/update")]


def _plane_travel(row: dict[str, Any]) -> float | None:
    values = [v for k, v in row.items() if k.startswith("delta") and k.endswith("_travel_rad")]
    return float(sum(values)) if values else None


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "**no**"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "-"
        return f"{value:.3g}" if abs(value) < 1000 else f"{value:.0f}"
    return str(value) if value != "" else "-"


def markdown_table(rows: Sequence[dict[str, Any]]) -> str:
    lines = ["| " + " | ".join(h for _, h in COLUMNS) + " |", "|" + " --- |" * len(COLUMNS)]
    for r in rows:
        r = {**r, "plane_travel_rad": _plane_travel(r)}
        lines.append("| " + " | ".join(_cell(r.get(k)) for k, _ in COLUMNS) + " |")
    return "\n".join(lines) + "\n"


def envelope_summary(rows: Sequence[dict[str, Any]]) -> str:
    """Per controller: how many envelope cases it flies, and which fail with what."""
    env = [r for r in rows if r["group"] == "envelope"]
    lines = ["| controller | flies | fails (criteria missed: largest depth error over the window, max pitch) |",
             "| --- | --- | --- |"]
    for kind in dict.fromkeys(r["controller"] for r in env):
        mine = [r for r in env if r["controller"] == kind]
        ok = [r for r in mine if r["flies"]]
        bad = [r for r in mine if r["flies"] is False]
        detail = "; ".join(
            f"`{r['case']}` ({r['failed']}: {_cell(r.get('depth_error_m'))} m, {_cell(r.get('max_pitch_deg'))} deg)"
            for r in bad) or "none"
        lines.append(f"| {kind} | {len(ok)} / {len(mine)} | {detail} |")
    return "\n".join(lines) + "\n"


def write(out: Path, rows: list[dict[str, Any]], csv: bool = True) -> list[Path]:
    import pandas as pd

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    if csv:
        frame = pd.DataFrame([{**r, "plane_travel_rad": _plane_travel(r)} for r in rows])
        paths.append(out / "matrix.csv")
        frame.to_csv(paths[-1], index=False)
    others = [r for r in rows if r["group"] != "envelope"]
    env = [r for r in rows if r["group"] == "envelope"]
    text = ("# Controllers side by side: the matrix\n\n" + markdown_table(others) +
            "\n## Envelope cases (last 100 s: depth 0.5 m, heading 0.02 rad)\n\n" + envelope_summary(rows) +
            "\n" + markdown_table(env))
    paths.append(out / "matrix.md")
    paths[-1].write_text(text)
    return paths


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(ROOT / "out" / "compare_matrix"))
    p.add_argument("--controllers", default=",".join(default_controllers()))
    p.add_argument("--cases", default="", help="comma-separated case names (default: all)")
    p.add_argument("--figures", default="", help="comma-separated case names whose overlays are written")
    p.add_argument("--dpi", type=int, default=80)
    args = p.parse_args(argv)
    controllers = [c for c in args.controllers.split(",") if c]
    wanted = {c for c in args.cases.split(",") if c}
    figures = {c for c in args.figures.split(",") if c}
    out = Path(args.out)
    all_cases = cases()
    unknown = (wanted | figures) - {c.name for c in all_cases}
    if unknown:
        p.error(f"unknown cases {sorted(unknown)}; known: {', '.join(c.name for c in all_cases)}")
    rows: list[dict[str, Any]] = []
    for case in all_cases:
        if wanted and case.name not in wanted:
            continue
        result, case_rows, seconds = run_case(case, controllers)
        rows += case_rows
        verdict = " ".join(f"{r['controller']}={'ok' if r['flies'] else r['failed'] or '-'}" for r in case_rows)
        print(f"{case.name:24s} {seconds:6.1f} s  {verdict}", flush=True)
        if case.name in figures:
            result.plot(out / case.name, dpi=args.dpi)
    for path in write(out, rows):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
