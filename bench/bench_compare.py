"""Cost of each controller in one run: per update and per simulated second, and the ratio to ODC.

    .venv/bin/python bench/bench_compare.py [--t-end 300] [--no-mpc] [--json FILE]

For each vehicle (NPS AUV II, REMUS 100) the paper-like manoeuvre (qsscontrol.studies.comparison's
npsauv_manoeuvre / remus100_manoeuvre: 1.5 m/s, 10 m -> 30 m, heading 0.9 rad, 300 s) is flown
once by each of odc, pid, smc and mpc in the same QSS2 loop, after one warm-up run each. CPU
time per update is measured in process around each control calculation (ODC through a timing
wrapper: two clock reads per update, about 40 ns, are part of its figure). The MPC (Python,
OSQP; qsscontrol.control.mpc_loop) is a Python law sampled by the C++ callback
controller, every step of its plan (qsscontrol.control.mpc_loop.MPC_TUNING): its figure includes
taking the GIL and the Python call. Without osqp (or with --no-mpc) its row is left out. The
docs build (docs/macros_guides.py) calls `measure`.

One run on a shared machine: figures move by some 10-20 % between runs.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
from pathlib import Path
from typing import Any

from qsscontrol.studies.comparison import ComparisonResult, compare, npsauv_manoeuvre, remus100_manoeuvre


def measure(t_end: float = 300.0, kinds: list[str] | None = None) -> dict[str, ComparisonResult]:
    """Each vehicle's comparison (after a warm-up one), its rows with the ratios to ODC's cost added."""
    out: dict[str, ComparisonResult] = {}
    for vehicle, make in (("npsauv", npsauv_manoeuvre), ("remus100", remus100_manoeuvre)):
        scenario = make(t_end)
        compare(scenario, controllers=kinds or default_kinds())  # warm-up
        result = compare(scenario, controllers=kinds or default_kinds())
        odc = result.rows[0]
        for r in result.rows:
            r["ratio_to_odc_per_update"] = r["cpu_median_us"] / odc["cpu_median_us"]
            r["ratio_to_odc_per_sim_s"] = r["cpu_per_sim_s_us"] / odc["cpu_per_sim_s_us"]
        out[vehicle] = result
    return out


def default_kinds(mpc: bool = True) -> list[str]:
    """odc, pid, smc, and mpc where osqp is installed."""
    return ["odc", "pid", "smc"] + (["mpc"] if mpc and importlib.util.find_spec("osqp") is not None else [])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--t-end", type=float, default=300.0)
    p.add_argument("--no-mpc", action="store_true")
    p.add_argument("--json", type=Path)
    a = p.parse_args(argv)
    out: dict[str, Any] = {}
    keys = ("updates", "update_rate_hz", "cpu_median_us", "cpu_p99_us", "cpu_per_sim_s_us", "profile_us_per_update",
            "real_time_factor")
    for vehicle, result in measure(a.t_end, default_kinds(not a.no_mpc)).items():
        rows = result.rows
        print(f"\n{vehicle}: {a.t_end:g} s")
        print(f"{'controller':10s} {'loop':36s} {'updates':>8s} {'median us':>10s} {'p99 us':>9s} "
              f"{'us/sim s':>10s} {'x ODC/upd':>9s} {'x ODC/s':>8s} {'RTF':>8s}")
        for r in rows:
            per_update, per_second = r["ratio_to_odc_per_update"], r["ratio_to_odc_per_sim_s"]
            rtf = r.get("real_time_factor")
            print(f"{r['controller']:10s} {r['loop'][:36]:36s} {r['updates']:8d} {r['cpu_median_us']:10.3f} "
                  f"{r['cpu_p99_us']:9.3f} {r['cpu_per_sim_s_us']:10.2f} {per_update:9.2f} {per_second:8.2f} "
                  f"{rtf if rtf is not None else float('nan'):8.0f}")
        out[vehicle] = [{k: r.get(k) for k in ("controller", "loop", *keys, "ratio_to_odc_per_update",
                                                 "ratio_to_odc_per_sim_s")} for r in rows]
    if a.json:
        a.json.write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
