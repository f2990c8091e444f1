"""The nonlinear MPC (qsscontrol.nmpc) on the paper-like manoeuvre, beside the linear MPC.

    .venv/bin/python scripts/tuning/nmpc_manoeuvre.py [npsauv|remus100 ...] [--t-end 300]

Both with mpc_design.py's weights, horizon (10 steps of 0.2 s), box and plan period (0.2 s,
held in the 20 Hz RK4 loop of baseline_common.simulate, which applies the actuators' rate
limits): 1.5 m/s, depth 10 -> 30 m and heading 0.9 rad at t = 0. Prints the tracking figures of
docs/baselines.md's table and the solve time per update (wall clock, this process). Needs casadi
and osqp. One run on a shared machine: the times move by 10-20 %.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import baseline_common as common  # noqa: E402
import mpc_design  # noqa: E402

from qsscontrol.studies.comparison_metrics import tracking_metrics  # noqa: E402
from qsscontrol.control.nmpc import NmpcAutopilot, NmpcConfig  # noqa: E402


def fly(name: str, kind: str, t_end: float) -> dict[str, float]:
    v = common.vehicle(name)
    _, u0 = common.trim(v, 1.5)
    base = mpc_design.config(v, u0)
    if kind == "nmpc":
        fields = ("horizon", "step", "state_weights", "input_weights", "lower", "upper")
        law = NmpcAutopilot(v.plant, NmpcConfig(**{k: getattr(base, k) for k in fields}), input_trim=u0)
        pilot = mpc_design.EveryNth(law, int(round(mpc_design.STEP / 0.05)))  # type: ignore[arg-type]
    else:
        pilot = mpc_design.autopilot(name)
    times: list[float] = []
    inner = pilot.law.step

    def timed(t: float, x: np.ndarray, u: np.ndarray | None = None) -> np.ndarray:
        t0 = time.perf_counter()
        out = inner(t, x, u)
        times.append(time.perf_counter() - t0)
        return out

    pilot.law.step = timed  # type: ignore[method-assign]
    run = common.simulate(v, pilot, common.Manoeuvre(t_end=t_end))
    z, psi = run.x[:, common.STATE["z"]], run.x[:, common.STATE["psi"]]
    depth = tracking_metrics(run.t, z, 30.0, band=0.5)
    heading = tracking_metrics(run.t, common.wrap(psi - 0.9) + 0.9, 0.9, band=0.02)
    out = {"depth_settles_s": depth.settling_time or float("nan"), "depth_overshoot_m": depth.overshoot,
           "depth_iae": depth.iae, "heading_settles_s": heading.settling_time or float("nan"),
           "heading_iae": heading.iae, "max_pitch_deg": float(np.degrees(np.abs(run.x[:, 10]).max())),
           "stern_travel": float(np.abs(np.diff(run.u[:, v.stern])).sum()),
           "updates": len(times), "median_ms": float(np.median(times)) * 1e3,
           "p99_ms": float(np.percentile(times, 99)) * 1e3}
    if kind == "nmpc":
        out["failed_solves"] = pilot.law.nmpc.failures  # type: ignore[attr-defined]
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("vehicles", nargs="*", default=["npsauv", "remus100"])
    p.add_argument("--t-end", type=float, default=300.0)
    args = p.parse_args(argv)
    for name in args.vehicles:
        for kind in ("mpc", "nmpc"):
            r = fly(name, kind, args.t_end)
            print(name, kind, " ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()),
                  flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
