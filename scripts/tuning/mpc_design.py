"""LTV MPC weights per vehicle (qsscontrol.mpc), for the paper-like manoeuvre.

The plan: 10 steps of 0.5 s (5 s), re-linearised at every update from the exact Jacobian and
planned every 0.5 s. Weights (state units): surge 10, depth 0.2, heading 2, pitch 5, pitch and
yaw rates 1; planes 1, n 1e-6 (n is free within +-300 rpm of trim, its cost is the surge error).
The depth weight was chosen from a recorded sweep on the manoeuvre at 1.5 m/s with the first
plan of 10 x 0.2 s (depth weight 0.05 / 0.2 / 1.0: NPS AUV II settles to 0.5 m at 143 / 103 / 90 s
with 0.08 / 1.8 / 2.5 m overshoot, REMUS 100 at 73 / 37 / 36 s; 0.2 is the compromise).
The horizon and the pitch weight come from the QSS2 loop on the paper's own start (1.1 m/s,
scenarios/paper.toml) and the envelope cases (scripts/compare_matrix.py), measured 2026-12-17:
with 2 s of plan the MPC barely dives below 1.5 m/s (the planes' effect on depth grows as u^2 and,
through pitch, as the cube of the time: over 2 s it is too small to pay for the plane weight; at
0.9 m/s it pitches 0.4 deg and stays 28 m short of a 30 m dive), and it fails the paper's
manoeuvre (8.8 m off from 150 s). 25 steps of 0.2 s fly it (0.14 m) but cost 24 times as much per
update (27 ms against 1.1 ms); 10 steps of 0.5 s fly it too (0.37 m from 150 s) at 1.1 ms,
but pitch REMUS 100 to 41.3 deg, past its 40 deg envelope; a pitch weight of 5 keeps it at
37.6 deg (1: 41.4) and brings the paper's run to 0.22 m from 150 s and 0.011 rad from 90 s. That
plan chatters, though: the stern plane travels 73 rad in the paper's 300 s (NPS AUV II), swinging
between its limits. A weight on each plane's change per step (S) removes it: S = 20 gives 0.8 rad
of plane travel but 0.023 rad of heading from 90 s (fails), S = 5 lets the speed-down case
breach the surface (-0.26 m), S = 2 flies all of these (paper 0.064 m / 0.015 rad, 1.0 rad of
travel; speed down 0.46 m over the last 100 s, 1.4 m below the surface at its shallowest).
Keeping the actuators' rate limits in the QP instead left OSQP at its iteration limit.
Box: planes +-20 deg.
Rate limits are left to the actuators (the loop's rate limiter), as for the other baselines.
The values live in the package (qsscontrol.control.mpc_loop.MPC_TUNING, which the QSS2-loop MPC of
compare() uses); this script reads them from there and runs them in its RK4 loop.

Usage: python scripts/tuning/mpc_design.py [npsauv|remus100 ...] prints the configuration.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline_common import STATE, Array, Vehicle, trim, vehicle  # noqa: E402

from qsscontrol.control.mpc import MpcAutopilot, MpcConfig  # noqa: E402
from qsscontrol.control.mpc_loop import MPC_TUNING  # noqa: E402  (the package's copy of this design)

HORIZON, STEP = int(MPC_TUNING["horizon"]), float(MPC_TUNING["step"])
WEIGHTS = dict(MPC_TUNING["state_weights"])
PLANE_WEIGHT, PLANE_RATE_WEIGHT = float(MPC_TUNING["plane_weight"]), float(MPC_TUNING["plane_rate_weight"])
PROPELLER_WEIGHT, PROPELLER_SPAN = float(MPC_TUNING["propeller_weight"]), float(MPC_TUNING["propeller_span"])


def config(v: Vehicle, u_trim: Array) -> MpcConfig:
    Q = np.zeros(12)
    for name, w in WEIGHTS.items():
        Q[STATE[name]] = w
    m = v.n_inputs
    R, S = np.zeros(m), np.zeros(m)
    lo, hi = np.zeros(m), np.zeros(m)  # undriven inputs (NPS bow planes) pinned at 0
    for i in (v.rudder, v.stern):
        R[i], S[i], lo[i], hi[i] = PLANE_WEIGHT, PLANE_RATE_WEIGHT, -v.plane_limit, v.plane_limit
    n = float(u_trim[v.propeller])
    R[v.propeller] = PROPELLER_WEIGHT
    lo[v.propeller], hi[v.propeller] = max(0.0, n - PROPELLER_SPAN), min(v.propeller_limit, n + PROPELLER_SPAN)
    return MpcConfig(horizon=HORIZON, step=STEP, state_weights=Q.tolist(), input_weights=R.tolist(),
                     rate_weights=S.tolist(), lower=lo.tolist(), upper=hi.tolist())


class EveryNth:
    """Runs a law every `every` loop steps and holds its command in between (zero-order hold)."""

    def __init__(self, law: MpcAutopilot, every: int) -> None:
        self.law, self.every, self.k = law, every, 0
        self.u: Array | None = None

    def set_references(self, depth: float, heading: float, speed: float = 0.0) -> None:
        self.law.set_references(depth, heading, speed)

    def reset(self, x: Array) -> None:
        self.law.reset(x)
        self.k = 0

    def step(self, t: float, x: Array, u: Array | None = None) -> Array:
        if self.k % self.every == 0 or self.u is None:
            self.u = self.law.step(t, x, u)
        self.k += 1
        return self.u


def autopilot(name: str, loop_period: float = 0.05, speed: float = 1.5) -> EveryNth:
    v = vehicle(name)
    _, u0 = trim(v, speed)
    law = MpcAutopilot(v.plant, config(v, u0), input_trim=u0)
    return EveryNth(law, int(round(STEP / loop_period)))


def main(argv: list[str] | None = None) -> int:
    for name in (argv if argv is not None else sys.argv[1:]) or ["npsauv", "remus100"]:
        v = vehicle(name)
        print(name, config(v, trim(v, 1.5)[1]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
