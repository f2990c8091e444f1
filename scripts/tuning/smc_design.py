"""Sliding-mode autopilot design after Healey and Lienard (1993), for the NPS AUV II and REMUS 100.

Procedure (the paper's, section on the steering and diving controllers):
1. Linearise the plant exactly (jacobian(x, u)) at straight and level flight at 1.5 m/s, planes at
   zero, n at the surge equilibrium.
2. Take the decoupled subsystems: steering (v, r, psi) with the rudder, diving (w, q, theta, z)
   with the stern plane.
3. Place the poles of A - b k^T with one pole at zero (Ackermann). The sliding surface s is the
   left eigenvector of that zero pole: s^T (A - b k^T) = 0, so sigma = s^T x_tilde obeys
   sigma_dot = s^T b u_bar.
4. u = u_trim - k^T x_tilde - (eta / s^T b) tanh(sigma / phi): sigma_dot = -eta tanh(sigma / phi).
   In the boundary layer the zero pole moves to -eta / phi; the others stay where placed.

Usage: python scripts/tuning/smc_design.py [npsauv|remus100 ...] [--out FILE.toml]
Prints the gains as a TOML snippet per vehicle ([controller] kind = "smc").
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline_common import (  # noqa: E402
    DIVING_STATES, STATE, STEERING_STATES, Array, Vehicle, left_zero_eigenvector, place, subsystem, trim, vehicle,
)

from qsscontrol import _core  # noqa: E402

# The design choices, per vehicle (rad/s). The nonzero poles are a little faster than the
# open-loop sway-yaw and heave-pitch modes; eta / phi sets the sliding variable's rate. The
# error clamps keep a 20 m depth step or a 0.9 rad turn inside the range where the linear
# design holds (a clamped error commands a steady dive or turn instead of a saturated plane).
DESIGN = {
    "npsauv": {
        "steering_poles": [0.0, -0.4, -0.5], "steering_eta": 0.03, "steering_phi": 0.1,
        "steering_error_limit": {"psi": 0.3},
        "diving_poles": [0.0, -0.3, -0.4, -0.5], "diving_eta": 0.03, "diving_phi": 0.1,
        "diving_error_limit": {"z": 3.0},
    },
    "remus100": {
        "steering_poles": [0.0, -0.6, -0.8], "steering_eta": 0.03, "steering_phi": 0.1,
        "steering_error_limit": {"psi": 0.3},
        "diving_poles": [0.0, -0.4, -0.6, -0.8], "diving_eta": 0.03, "diving_phi": 0.1,
        "diving_error_limit": {"z": 3.0},
    },
}


@dataclass
class ChannelDesign:
    states: tuple[str, ...]
    input_name: str
    input_index: int
    A: Array
    b: Array
    poles: list[float]
    k: Array
    s: Array
    s_dot_b: float
    eta: float
    phi: float
    trim: Array
    error_limit: dict[str, float]
    reference: str  # the state the channel's reference is for

    def closed_loop(self) -> Array:
        """A - b k^T (the linear part alone)."""
        return self.A - np.outer(self.b, self.k)

    def boundary_layer_loop(self) -> Array:
        """The linear closed loop inside the boundary layer: tanh(sigma/phi) ~ sigma/phi."""
        return self.closed_loop() - np.outer(self.b, self.s) * (self.eta / (self.s_dot_b * self.phi))


@dataclass
class SmcDesign:
    vehicle: Vehicle
    speed: float
    x0: Array
    u0: Array
    steering: ChannelDesign
    diving: ChannelDesign


def design_channel(v: Vehicle, x0: Array, u0: Array, states: tuple[str, ...], input_index: int, poles: list[float],
                   eta: float, phi: float, error_limit: dict[str, float], reference: str) -> ChannelDesign:
    A, b = subsystem(v, x0, u0, states, input_index)
    k = place(A, b, poles)
    s = left_zero_eigenvector(A - np.outer(b, k))
    sb = float(s @ b)
    if abs(sb) < 1e-9:
        raise ValueError(f"{v.name}: the sliding surface of {states} does not see its input")
    return ChannelDesign(states, v.plant.input_names[input_index], input_index, A, b, list(poles), k, s, sb, eta, phi,
                         x0[[STATE[n] for n in states]], dict(error_limit), reference)


def design(name: str, speed: float = 1.5) -> SmcDesign:
    v = vehicle(name)
    d = DESIGN[name]
    x0, u0 = trim(v, speed)
    x0 = x0.copy()
    x0[STATE["z"]] = 0.0  # depth is tracked as an error; its trim plays no part
    steer = design_channel(v, x0, u0, STEERING_STATES, v.rudder, d["steering_poles"], d["steering_eta"],
                           d["steering_phi"], d["steering_error_limit"], "psi")
    dive = design_channel(v, x0, u0, DIVING_STATES, v.stern, d["diving_poles"], d["diving_eta"], d["diving_phi"],
                          d["diving_error_limit"], "z")
    return SmcDesign(v, speed, x0, u0, steer, dive)


def _channel_config(c: ChannelDesign, limit: float) -> _core.SlidingModeChannelConfig:
    cfg = _core.SlidingModeChannelConfig()
    cfg.input = c.input_index
    cfg.states = [STATE[n] for n in c.states]
    cfg.trim = [float(x) for x in c.trim]
    cfg.k = [float(x) for x in c.k]
    cfg.s = [float(x) for x in c.s]
    cfg.wrap = [n in ("psi", "phi", "theta") for n in c.states]
    cfg.error_limit = [float(c.error_limit.get(n, 0.0)) for n in c.states]
    cfg.reference_slot = c.states.index(c.reference)
    cfg.s_dot_b = c.s_dot_b
    cfg.eta = c.eta
    cfg.phi = c.phi
    cfg.input_trim = 0.0
    cfg.limit = limit
    return cfg


def config(d: SmcDesign, period: float = 0.05) -> _core.SmcAutopilotConfig:
    """The compiled law's configuration for a design (speed: trim rpm feed-forward)."""
    v = d.vehicle
    c = _core.SmcAutopilotConfig()
    c.n_states, c.n_inputs = 12, v.n_inputs
    c.surge, c.propeller, c.period = STATE["u"], v.propeller, period
    c.steering = _channel_config(d.steering, v.plane_limit)
    c.diving = _channel_config(d.diving, v.plane_limit)
    n_trim = float(d.u0[v.propeller])
    c.speed.initial = n_trim
    c.speed.feedforward = n_trim
    c.speed.rate_per_step = v.propeller_rate * period
    c.speed.limit = v.propeller_limit
    return c


def _toml_list(values: list[float] | Array | list[str]) -> str:
    return "[" + ", ".join(f'"{x}"' if isinstance(x, str) else repr(float(x)) for x in values) + "]"


def toml_snippet(d: SmcDesign) -> str:
    v = d.vehicle
    lines = [
        f"# Sliding-mode autopilots for {v.name}, designed by scripts/tuning/smc_design.py on the exact",
        f"# linearisation at {d.speed} m/s straight and level (n_trim = {float(d.u0[v.propeller])!r} rpm).",
        "[controller]",
        'kind = "smc"',
        "period = 0.05",
        "",
        "[controller.smc.speed]",
        f"feedforward = {float(d.u0[v.propeller])!r}  # rpm, trim at {d.speed} m/s",
    ]
    for title, c in (("steering", d.steering), ("diving", d.diving)):
        lines += [
            "",
            f"[controller.smc.{title}]",
            f'input = "{c.input_name}"',
            f"states = {_toml_list(list(c.states))}",
            f'reference = "{c.reference}"',
            f"poles = {_toml_list(c.poles)}  # of A - b k (rad/s)",
            f"k = {_toml_list(c.k)}",
            f"s = {_toml_list(c.s)}",
            f"s_dot_b = {c.s_dot_b!r}",
            f"eta = {c.eta!r}",
            f"phi = {c.phi!r}",
            f"error_limit = {_toml_list([c.error_limit.get(n, 0.0) for n in c.states])}  # 0: none",
        ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("vehicles", nargs="*", default=["npsauv", "remus100"])
    p.add_argument("--out", type=Path, help="also write the snippets to this file")
    a = p.parse_args(argv)
    text = []
    for name in a.vehicles:
        d = design(name)
        for c in (d.steering, d.diving):
            eig = np.sort(np.linalg.eigvals(c.boundary_layer_loop()).real)
            text.append(f"# {name} {c.states}: closed-loop poles in the boundary layer {np.round(eig, 6).tolist()}"
                        f" (placed {c.poles[1:]}, sliding -eta/phi = {-c.eta / c.phi})")
        text.append(toml_snippet(d))
    out = "\n".join(text)
    print(out)
    if a.out:
        a.out.write_text(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
