"""Figures of merit for comparing controllers on the same scenario.

Everything works on sample arrays (times, a signal, its reference or its limits), so it serves a
`RunResult`, a baseline's sampled-data run or a toolbox trajectory alike; `run_metrics` applies it
to a `RunResult`. The tracking figures reuse the settling time, overshoot and IAE of
qsscontrol.results.analysis (one definition in the package); this module adds what a comparison
needs on top: actuator travel, time at limits and rate reversals as standalone functions, the
energy proxy and the update rate.

Conventions (the same as qsscontrol.results.analysis's):
- integrals use the trapezoidal rule on the samples;
- a sample at a limit counts for the interval after it (sample and hold);
- travel and reversals are counted between samples, so they are lower bounds when the signal can
  move between two samples.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..results.analysis import _BAND_FLOOR, integrated_absolute_error, overshoot, settling_time
from ..results.run_result import RunResult

__all__ = [
    "TrackingMetrics", "ActuatorMetrics", "UpdateMetrics",
    "tracking_metrics", "travel", "time_at_limits", "rate_reversals", "actuator_metrics",
    "energy_proxy", "update_metrics", "run_metrics",
    "wrap_angle", "HoldCriteria", "HoldOutcome", "hold_outcome", "PAPER_CRITERIA", "ENVELOPE_CRITERIA",
]


def _samples(t: ArrayLike, *signals: ArrayLike) -> tuple[NDArray[np.float64], ...]:
    tt = np.asarray(t, dtype=float)
    if tt.ndim != 1 or len(tt) < 1:
        raise ValueError("t must be a non-empty 1-D array of sample times")
    if np.any(np.diff(tt) < 0) or not np.all(np.isfinite(tt)):
        raise ValueError("t must be finite and non-decreasing")
    out = [tt]
    for s in signals:
        a = np.broadcast_to(np.asarray(s, dtype=float), tt.shape)
        out.append(a)
    return tuple(out)


@dataclass(frozen=True)
class TrackingMetrics:
    """How a signal followed its reference over the record."""

    iae: float  # [unit s] integral of |y - r|
    start: float  # y at the first sample
    target: float  # the final reference
    overshoot: float  # [unit] past the target in the direction of the step (>= 0)
    overshoot_percent: float | None  # of |target - start|; None for a zero step
    band: float  # [unit] the settling band used
    settling_time: float | None  # [s] from which |y - r| <= band to the end; None if never
    final_error: float  # y - r at the last sample


def tracking_metrics(t: ArrayLike, y: ArrayLike, reference: ArrayLike, band: float | None = None,
                     band_fraction: float = 0.02) -> TrackingMetrics:
    """IAE, overshoot and settling time of y against a reference (a number or an array).

    The step runs from y's first sample to the reference's last value. `band` (absolute) defaults
    to band_fraction times the step size; a zero step needs an explicit band.
    """
    tt, yy, rr = _samples(t, y, reference)
    start, target = float(yy[0]), float(rr[-1])
    step = abs(target - start)
    if band is None:
        if step == 0.0:
            raise ValueError("tracking_metrics: a zero step needs an explicit band")
        band = band_fraction * step
    if not band > 0:
        raise ValueError(f"tracking_metrics: band must be > 0, got {band}")
    over = overshoot(yy, start, target)
    return TrackingMetrics(
        iae=integrated_absolute_error(tt, yy, rr),
        start=start,
        target=target,
        overshoot=over,
        overshoot_percent=100.0 * over / step if step > 0 else None,
        band=float(band),
        settling_time=settling_time(tt, yy, rr, band),
        final_error=float(yy[-1] - rr[-1]),
    )


def travel(u: ArrayLike) -> float:
    """Sum of |u_{k+1} - u_k| over the samples [unit]."""
    uu = np.asarray(u, dtype=float)
    return float(np.sum(np.abs(np.diff(uu))))


def time_at_limits(t: ArrayLike, u: ArrayLike, lower: float, upper: float, tolerance: float = 1e-9) -> float:
    """Time [s] with u within tolerance x (upper - lower) of either limit (sample and hold)."""
    if not upper > lower:
        raise ValueError(f"time_at_limits: upper ({upper}) must exceed lower ({lower})")
    tt, uu = _samples(t, u)
    slack = tolerance * (upper - lower)
    at_limit = (uu <= lower + slack) | (uu >= upper - slack)
    return float(np.sum(np.diff(tt)[at_limit[:-1]]))


def rate_reversals(u: ArrayLike, deadband: float = 0.0) -> int:
    """How often u's direction of motion reverses between samples.

    Increments with |du| <= deadband do not count as motion (a held input, rounding noise), so
    moving, holding and moving on in the same direction is no reversal.
    """
    if deadband < 0:
        raise ValueError(f"rate_reversals: deadband must be >= 0, got {deadband}")
    du = np.diff(np.asarray(u, dtype=float))
    moves = np.sign(du[np.abs(du) > deadband])
    return int(np.count_nonzero(moves[1:] != moves[:-1]))


@dataclass(frozen=True)
class ActuatorMetrics:
    travel: float  # [unit]
    travel_per_second: float  # [unit/s]
    time_at_limits: float  # [s]
    fraction_at_limits: float
    rate_reversals: int
    max_abs: float  # [unit]


def actuator_metrics(t: ArrayLike, u: ArrayLike, lower: float, upper: float, tolerance: float = 1e-9,
                     deadband: float = 0.0) -> ActuatorMetrics:
    """Travel, time at limits and rate reversals of one input."""
    tt, uu = _samples(t, u)
    span = float(tt[-1] - tt[0])
    total = travel(uu)
    at = time_at_limits(tt, uu, lower, upper, tolerance)
    return ActuatorMetrics(
        travel=total,
        travel_per_second=total / span if span > 0 else 0.0,
        time_at_limits=at,
        fraction_at_limits=at / span if span > 0 else 0.0,
        rate_reversals=rate_reversals(uu, deadband),
        max_abs=float(np.max(np.abs(uu))),
    )


def energy_proxy(t: ArrayLike, n: ArrayLike, reference_speed: float = 1000.0) -> float:
    """Integral of |n / reference_speed|^3 dt [s]: propeller power scales with n^3, so this is the
    energy in units of the power at reference_speed for one second."""
    if not reference_speed > 0:
        raise ValueError(f"energy_proxy: reference_speed must be > 0, got {reference_speed}")
    tt, nn = _samples(t, n)
    p = np.abs(nn / reference_speed) ** 3
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(tt)))


@dataclass(frozen=True)
class UpdateMetrics:
    updates: int
    duration: float  # [s]
    update_rate_hz: float
    mean_interval_s: float | None


def update_metrics(updates: int | ArrayLike, duration: float) -> UpdateMetrics:
    """Control updates over a run of `duration` seconds: a count, or the update times."""
    if not duration > 0:
        raise ValueError(f"update_metrics: duration must be > 0, got {duration}")
    count = int(updates) if isinstance(updates, (int, np.integer)) else int(np.size(updates))
    if count < 0:
        raise ValueError("update_metrics: a negative number of updates")
    return UpdateMetrics(
        updates=count,
        duration=float(duration),
        update_rate_hz=count / duration,
        mean_interval_s=duration / count if count else None,
    )


def run_metrics(result: RunResult, band_fraction: float = 0.02, propeller: str = "n",
                reference_speed: float = 1000.0) -> dict[str, Any]:
    """The comparison table's figures for one RunResult: per objective term (from the last change
    of its reference, as analysis.term_response does, IAE over the whole run), per input, the
    energy proxy of `propeller` (if the run has that input) and the control updates."""
    t = result.t
    terms: dict[str, Any] = {}
    for label in result.reference_labels:
        y, r = result.state(label.rsplit(".", 1)[1]), result.reference(label)
        changes = np.nonzero(r[1:] != r[:-1])[0]
        k = int(changes[-1]) + 1 if len(changes) else 0
        step = abs(float(r[-1]) - float(y[k]))
        band = band_fraction * step if step > 0 else _zero_step_band(result, label)
        m = asdict(tracking_metrics(t[k:], y[k:], r[k:], band=band))
        m["iae"] = integrated_absolute_error(t, y, r)
        terms[label] = m
    s = result.scenario
    inputs = {name: asdict(actuator_metrics(t, result.u[:, i], float(s.lower[i]), float(s.upper[i])))
              for i, name in enumerate(result.input_names)}
    out: dict[str, Any] = {"terms": terms, "inputs": inputs}
    if propeller in result.input_names:
        out["energy_proxy"] = energy_proxy(t, result.input(propeller), reference_speed)
    out["updates"] = asdict(update_metrics(int(result.stats["control_calculations"]), float(t[-1] - t[0])))
    return out


def _zero_step_band(result: RunResult, label: str) -> float:
    return _BAND_FLOOR.get(result.state_unit(label.rsplit(".", 1)[1]), 1e-3)


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """An angle (or an angle error) in [-pi, pi): the heading error of a turn the short way."""
    a = np.asarray(angle, dtype=float)
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@dataclass(frozen=True)
class HoldCriteria:
    """Pass/fail rules of a manoeuvre (the paper-like manoeuvre's and the envelope cases'):
    depth and heading held within their bands from a time on, never above the surface, pitch
    and roll within limits.

    `depth_from` / `heading_from` are absolute times [s]; None means the last `hold` seconds of
    the run (the envelope cases' rule, tests/test_envelope.py)."""

    depth_band: float = 0.5  # [m]
    heading_band: float = 0.02  # [rad], on the wrapped error
    max_pitch: float = math.radians(40.0)  # [rad]
    max_roll: float = math.radians(10.0)  # [rad]
    hold: float = 100.0  # [s]
    depth_from: float | None = None
    heading_from: float | None = None


# The paper-like manoeuvre: depth within 0.5 m from 150 s, heading within 0.02 rad from 90 s,
# no surface breach.
PAPER_CRITERIA = HoldCriteria(depth_from=150.0, heading_from=90.0)
# The envelope cases: both bands over the last 100 s of the run.
ENVELOPE_CRITERIA = HoldCriteria()


@dataclass(frozen=True)
class HoldOutcome:
    depth_error: float  # largest |z - z_r| over the depth window [m]
    heading_error: float  # largest wrapped |psi - psi_r| over the heading window [rad]
    shallowest: float  # smallest z [m]
    pitch: float  # largest |theta| [rad]
    roll: float  # largest |phi| [rad]
    failed: tuple[str, ...] = field(default_factory=tuple)  # of: depth, heading, surface, pitch, roll

    @property
    def ok(self) -> bool:
        return not self.failed


def hold_outcome(t: ArrayLike, z: ArrayLike, psi: ArrayLike, theta: ArrayLike, phi: ArrayLike,
                 z_ref: ArrayLike, psi_ref: ArrayLike, criteria: HoldCriteria = ENVELOPE_CRITERIA) -> HoldOutcome:
    """The criteria on sampled depth, heading, pitch and roll against the references (numbers or
    per-sample arrays). A window that is empty (a run shorter than its start) fails its rule."""
    tt, zz, pp, th, ph, zr, pr = _samples(t, z, psi, theta, phi, z_ref, psi_ref)
    end = float(tt[-1])

    def window(start: float | None) -> NDArray[np.bool_]:
        return tt >= (end - criteria.hold if start is None else start)

    wz, wp = window(criteria.depth_from), window(criteria.heading_from)
    depth_error = float(np.abs(zz[wz] - zr[wz]).max()) if wz.any() else math.inf
    heading_error = float(np.abs(wrap_angle(pp[wp] - pr[wp])).max()) if wp.any() else math.inf
    shallowest, pitch, roll = float(zz.min()), float(np.abs(th).max()), float(np.abs(ph).max())
    checks = {
        "depth": depth_error <= criteria.depth_band,
        "heading": heading_error <= criteria.heading_band,
        "surface": shallowest >= 0.0,
        "pitch": pitch <= criteria.max_pitch,
        "roll": roll <= criteria.max_roll,
    }
    return HoldOutcome(depth_error, heading_error, shallowest, pitch, roll,
                       tuple(name for name, ok in checks.items() if not ok))
