"""PID autopilot tuning by pole placement on the exact linearisation (SIMremus100.m's structure).

For each vehicle at straight and level flight at 1.5 m/s (planes at zero, n at the surge
equilibrium), from the exact Jacobian:

* Heading. The sway-yaw subsystem (v, r) with the rudder gives r / delta = K (1 + T3 s) /
  ((1 + T1 s)(1 + T2 s)); its first-order Nomoto approximation has K the DC gain and
  T = T1 + T2 - T3. The toolbox's heading law on that model makes the heading error obey
  (s + lambda)^2 and the sliding variable sigma decay at (1 + K_d) / T: choosing lambda and that
  pole p_sigma gives K_d = p_sigma T - 1. The rudder sign is the sign of K.
* Pitch. The pitch subsystem (q, theta) with the stern plane, q_dot = a_qq q + a_qt theta + b delta,
  under c = -Kp e - Kd q - Ki int e (plant input sign(b) c) has the characteristic polynomial
  s^3 + (|b| Kd - a_qq) s^2 + (|b| Kp - a_qt) s + |b| Ki; it is matched to
  (s^2 + 2 zeta w s + w^2)(s + w / 10), the toolbox's pattern (w = 0.8 rad/s, zeta = 0.8).
* Depth. With theta following theta_d and small angles, z_dot ~ -u theta and the gradient law
  theta_d_dot = k sigma, sigma ~ z_dot + kp_z (z - z_d), give s^2 + u k s + u k kp_z: placed at
  natural frequency w_z and damping zeta_z by k = 2 zeta_z w_z / u, kp_z = w_z / (2 zeta_z).
  The depth command's low pass and the reference model are set fast enough for the manoeuvre.

Usage: python scripts/tuning/pid_design.py [npsauv|remus100 ...]
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from baseline_common import STATE, Vehicle, subsystem, trim, vehicle  # noqa: E402

from qsscontrol import _core  # noqa: E402

# Design choices (rad/s), the same for both vehicles.
HEADING_LAMBDA = 0.15        # double pole of the heading error
# Decay rate of the heading law's sliding variable, (1 + K_d) / T: 1.5 / T (K_d = 0.5, the
# toolbox's value) unless that is slower than 0.6 rad/s.
HEADING_SIGMA_FLOOR = 0.6
HEADING_REF_OMEGA = 0.15     # triple pole of the heading reference model
# The toolbox's w = 0.8 rad/s where it gives non-negative gains; REMUS 100's own pitch damping
# (a_qq = -1.43 1/s at 1.5 m/s) exceeds 2 zeta w + w / 10 there, so it needs w = 1.0.
PITCH_OMEGA = {"npsauv": 0.8, "remus100": 1.0}
PITCH_ZETA = 0.8
DEPTH_OMEGA, DEPTH_ZETA = 0.15, 1.2  # poles -0.081 and -0.279 rad/s
DEPTH_FILTER_OMEGA = 0.1
# The toolbox's depth integral (T_z = 100 s) winds up during a 20 m transit: with it the depth
# overshoots by 0.8-1.4 m and settles (0.5 m) after 119-136 s instead of 67-70 s without
# (docs/baselines.md). No current acts in the manoeuvre, so it is off; a vertical current needs it.
DEPTH_INTEGRAL_TIME = float("inf")


@dataclass
class PidDesign:
    vehicle: Vehicle
    speed: float
    n_trim: float
    nomoto_gain: float  # signed K (1/s)
    nomoto_time: float  # T (s)
    heading_kd: float
    pitch_kp: float
    pitch_kd: float
    pitch_ki: float
    stern_sign: float
    depth_kp: float
    depth_gradient_gain: float
    pitch_poles: np.ndarray  # the placed poles (for the check)
    pitch_model: tuple[float, float, float]  # a_qq, a_qt, b


def nomoto(A: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """K and T of the first-order Nomoto approximation of r / delta for the (v, r) subsystem."""
    d1, d0 = -np.trace(A), np.linalg.det(A)  # s^2 + d1 s + d0
    # Numerator of r / delta: [0 1] adj(sI - A) b = b_r s + (a_rv b_v - a_vv b_r).
    n1 = b[1]
    n0 = A[1, 0] * b[0] - A[0, 0] * b[1]
    K = n0 / d0
    T = d1 / d0 - n1 / n0
    return float(K), float(T)


def design(name: str, speed: float = 1.5) -> PidDesign:
    v = vehicle(name)
    x0, u0 = trim(v, speed)
    A2, b2 = subsystem(v, x0, u0, ("v", "r"), v.rudder)
    K, T = nomoto(A2, b2)
    if not T > 0:
        raise ValueError(f"{name}: the Nomoto time constant is not positive ({T})")
    kd = max(HEADING_SIGMA_FLOOR, 1.5 / T) * T - 1.0
    Ap, bp = subsystem(v, x0, u0, ("q", "theta"), v.stern)
    a_qq, a_qt, b = float(Ap[0, 0]), float(Ap[0, 1]), float(bp[0])
    w, z = PITCH_OMEGA[name], PITCH_ZETA
    p3 = w / 10
    bb = abs(b)
    kd_p = (2 * z * w + p3 + a_qq) / bb
    kp_p = (w**2 + 2 * z * w * p3 + a_qt) / bb
    ki_p = p3 * w**2 / bb
    if min(kd_p, kp_p, ki_p) < 0:
        raise ValueError(f"{name}: pitch pole placement needs a negative gain")
    poles = np.roots([1.0, 2 * z * w + p3, w**2 + 2 * z * w * p3, p3 * w**2])
    return PidDesign(v, speed, float(u0[v.propeller]), K, T, kd, kp_p, kd_p, ki_p, float(np.sign(b)),
                     DEPTH_OMEGA / (2 * DEPTH_ZETA), 2 * DEPTH_ZETA * DEPTH_OMEGA / speed, poles, (a_qq, a_qt, b))


def config(d: PidDesign, period: float = 0.05) -> _core.PidAutopilotConfig:
    v = d.vehicle
    c = _core.PidAutopilotConfig()
    ix = c.indices
    ix.n_states, ix.n_inputs = 12, v.n_inputs
    ix.surge, ix.heave, ix.pitch_rate, ix.yaw_rate = STATE["u"], STATE["w"], STATE["q"], STATE["r"]
    ix.depth, ix.pitch, ix.heading = STATE["z"], STATE["theta"], STATE["psi"]
    ix.rudder, ix.stern, ix.propeller = v.rudder, v.stern, v.propeller
    c.indices = ix
    c.period = period
    c.heading_ref_omega = HEADING_REF_OMEGA
    c.heading_lambda = HEADING_LAMBDA
    c.heading_kd = d.heading_kd
    c.nomoto_gain, c.nomoto_time = abs(d.nomoto_gain), d.nomoto_time
    c.rudder_sign = float(np.sign(d.nomoto_gain))
    c.rudder_limit = v.plane_limit
    c.depth_filter_omega = DEPTH_FILTER_OMEGA
    c.depth_kp = d.depth_kp
    c.depth_integral_time = DEPTH_INTEGRAL_TIME
    c.depth_gradient_gain = d.depth_gradient_gain
    c.pitch_kp, c.pitch_kd, c.pitch_ki = d.pitch_kp, d.pitch_kd, d.pitch_ki
    c.stern_sign = d.stern_sign
    c.stern_limit = v.plane_limit
    s = c.speed
    s.initial = s.feedforward = d.n_trim
    s.rate_per_step = v.propeller_rate * period
    s.limit = v.propeller_limit
    c.speed = s
    c.anti_windup = True
    return c


def toml_snippet(d: PidDesign) -> str:
    c = config(d)
    keys = ("heading_ref_omega", "heading_lambda", "heading_kd", "nomoto_gain", "nomoto_time", "rudder_sign",
            "depth_filter_omega", "depth_kp", "depth_integral_time", "depth_gradient_gain", "pitch_kp", "pitch_kd",
            "pitch_ki", "stern_sign")
    lines = [f"# PID autopilots for {d.vehicle.name} (scripts/tuning/pid_design.py, pole placement at {d.speed} m/s)",
             "[controller]", 'kind = "pid"', "period = 0.05", "", "[controller.pid]"]
    lines += [f"{k} = {float(getattr(c, k))!r}" for k in keys]
    lines += ["anti_windup = true", f"speed_feedforward = {d.n_trim!r}  # rpm, trim at {d.speed} m/s"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("vehicles", nargs="*", default=["npsauv", "remus100"])
    a = p.parse_args(argv)
    for name in a.vehicles:
        d = design(name)
        print(f"# {name}: Nomoto K = {d.nomoto_gain:.6g} 1/s, T = {d.nomoto_time:.6g} s; pitch poles "
              f"{np.round(d.pitch_poles, 6).tolist()}")
        print(toml_snippet(d))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
