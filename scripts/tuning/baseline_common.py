"""Shared pieces of the baseline tuning scripts: the vehicles, their straight-and-level trim and
exact linearisation, the decoupled subsystems, single-input pole placement, and the sampled-data
closed loop (RK4 per period, zero-order hold) that the tests and the tuning runs use.

numpy only (plus the compiled package); no vehicle constant lives in the laws, they live here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np
from numpy.typing import NDArray

from qsscontrol import _core
from qsscontrol.results.analysis import settling_time  # noqa: F401  (re-exported for the scripts and tests)

Array = NDArray[np.float64]

# State order of both plants: u v w p q r x y z phi theta psi.
STATE = {name: i for i, name in enumerate("u v w p q r x y z phi theta psi".split())}
STEERING_STATES = ("v", "r", "psi")
DIVING_STATES = ("w", "q", "theta", "z")


@dataclass(frozen=True)
class Vehicle:
    name: str  # "npsauv" or "remus100"
    plant: _core.Plant
    rudder: int
    stern: int
    propeller: int
    plane_limit: float  # rad
    # Rate limits the loop applies to the commands (the paper scenario's: rad/s, rpm/s).
    rudder_rate: float = 0.2
    stern_rate: float = 0.4
    propeller_rate: float = 1.2
    propeller_limit: float = 1500.0

    @property
    def n_inputs(self) -> int:
        return int(self.plant.n_inputs)


def vehicle(name: str) -> Vehicle:
    if name == "npsauv":
        return Vehicle("npsauv", _core.NpsAuv(), rudder=0, stern=1, propeller=5,
                       plane_limit=_core.NpsAuv.PLANE_LIMIT, propeller_limit=_core.NpsAuv.SHAFT_SPEED_LIMIT)
    if name == "remus100":
        return Vehicle("remus100", _core.Remus100(), rudder=0, stern=1, propeller=2,
                       plane_limit=_core.Remus100.PLANE_LIMIT, propeller_limit=_core.Remus100.SHAFT_SPEED_LIMIT)
    raise ValueError(f"unknown vehicle {name!r}: 'npsauv' or 'remus100'")


def trim(v: Vehicle, speed: float = 1.5, depth: float = 10.0) -> tuple[Array, Array]:
    """Straight and level at `speed`, planes at zero; n from the surge equilibrium u_dot = 0
    (Newton on the exact Jacobian's d u_dot / d n)."""
    x = np.zeros(12)
    x[STATE["u"]], x[STATE["z"]] = speed, depth
    u = np.zeros(v.n_inputs)
    u[v.propeller] = 1000.0
    for _ in range(50):
        f = v.plant.derivatives(x, u)
        _, B = v.plant.jacobian(x, u)
        step = f[0] / B[0, v.propeller]
        u[v.propeller] -= step
        if abs(step) < 1e-10:
            break
    else:
        raise RuntimeError(f"{v.name}: no surge equilibrium found at {speed} m/s")
    return x, u


def subsystem(v: Vehicle, x0: Array, u0: Array, states: tuple[str, ...], input_index: int) -> tuple[Array, Array]:
    """The decoupled linear subsystem (A_ss, b_ss): rows and columns of the exact Jacobian."""
    A, B = v.plant.jacobian(x0, u0)
    idx = [STATE[s] for s in states]
    return np.asarray(A)[np.ix_(idx, idx)], np.asarray(B)[idx, input_index]


def place(A: Array, b: Array, poles: list[float] | Array) -> Array:
    """k with eig(A - b k^T) = poles (Ackermann's formula, single input, real poles)."""
    n = A.shape[0]
    ctrb = np.column_stack([np.linalg.matrix_power(A, i) @ b for i in range(n)])
    if np.linalg.matrix_rank(ctrb) < n:
        raise ValueError("the subsystem is not controllable from its input")
    coeffs = np.poly(np.asarray(poles, dtype=float))  # s^n + c1 s^{n-1} + ... + cn
    phi = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(coeffs))
    e_n = np.zeros(n)
    e_n[-1] = 1.0
    return np.asarray(e_n @ np.linalg.solve(ctrb, phi))


def left_zero_eigenvector(Ac: Array) -> Array:
    """The left eigenvector s of Ac for its eigenvalue 0 (s^T Ac = 0), unit length, sign so that
    its largest entry is positive."""
    w, vl = np.linalg.eig(Ac.T)
    i = int(np.argmin(np.abs(w)))
    if abs(w[i]) > 1e-8 * max(1.0, np.abs(w).max()):
        raise ValueError(f"the closed loop has no zero eigenvalue (closest {w[i]})")
    s = np.real(vl[:, i])
    s = s / np.linalg.norm(s)
    return s if s[np.argmax(np.abs(s))] > 0 else -s


class Law(Protocol):
    def set_references(self, depth: float, heading: float, speed: float = 0.0) -> None: ...
    def reset(self, x: Array) -> None: ...
    def step(self, t: float, x: Array, u: Array | None = None) -> Array: ...


@dataclass
class Run:
    t: Array
    x: Array  # (steps + 1, 12)
    u: Array  # (steps + 1, m): the input held over [t_k, t_k + h]


def rk4(plant: _core.Plant, x: Array, u: Array, h: float) -> Array:
    k1 = plant.derivatives(x, u)
    k2 = plant.derivatives(x + 0.5 * h * k1, u)
    k3 = plant.derivatives(x + 0.5 * h * k2, u)
    k4 = plant.derivatives(x + h * k3, u)
    return x + (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4)


@dataclass
class Manoeuvre:
    """The paper-like manoeuvre: straight and level at `speed` and `depth0`, at t = 0 the depth
    reference steps by `depth_step` and the heading reference to `heading`."""

    speed: float = 1.5
    depth0: float = 10.0
    depth_step: float = 20.0
    heading: float = 0.9
    t_end: float = 300.0
    period: float = 0.05
    rate_limited: bool = True  # apply the vehicle's actuator rate limits to the commands
    references: Callable[[float], tuple[float, float, float]] | None = field(default=None)


def simulate(v: Vehicle, law: Law, m: Manoeuvre) -> Run:
    """Sampled-data loop: at t_k the law reads x_k; the command (rate-limited to the vehicle's
    actuator rates if asked) is held over one RK4 step of the period."""
    x0, u0 = trim(v, m.speed, m.depth0)
    steps = int(round(m.t_end / m.period))
    xs, us = np.empty((steps + 1, 12)), np.empty((steps + 1, v.n_inputs))
    law.reset(x0)
    x, u = x0.copy(), u0.copy()
    rates = np.full(v.n_inputs, np.inf)
    if m.rate_limited:
        rates[v.rudder], rates[v.stern], rates[v.propeller] = v.rudder_rate, v.stern_rate, v.propeller_rate
    for k in range(steps + 1):
        t = k * m.period
        refs = m.references(t) if m.references else (m.depth0 + m.depth_step, m.heading, m.speed)
        law.set_references(*refs)
        command = law.step(t, x, u)
        u = u + np.clip(command - u, -rates * m.period, rates * m.period)
        xs[k], us[k] = x, u
        if k < steps:
            x = rk4(v.plant, x, u, m.period)
    return Run(np.arange(steps + 1) * m.period, xs, us)


def wrap(angle: Array) -> Array:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi
