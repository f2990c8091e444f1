"""Analysis: the trim linearisation, Gamma[z, delta_s](tau), and the figures of merit of a run.

The run metrics work on the samples (every `sample_period`); where that loses something (an
actuator reversing between two samples) the docstring says so.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from .run_result import RunResult
from .signals import integrated_absolute_error, last_step, overshoot, settling_time


def gamma(A: NDArray[np.float64], B: NDArray[np.float64], tau: float, terms: int | None = None) -> NDArray[np.float64]:
    """Gamma(tau) = int_0^tau e^{A s} ds B, exact (the controller's own computation); with
    `terms`, the paper's series sum_{k<terms} A^k tau^(k+1)/(k+1)! B (eq. 13 truncated)."""
    if terms is None:
        return np.asarray(_core.gamma_exact(A, B, tau))
    return np.asarray(_core.gamma(A, B, tau, terms))


def gamma_exact(A: NDArray[np.float64], B: NDArray[np.float64], tau: float) -> NDArray[np.float64]:
    """The untruncated eq. 13, Gamma(tau) = integral_0^tau exp(A s) ds B.

    It is the top-right block of exp([[A, B], [0, 0]] tau) (Van Loan, 1978), computed here by
    scaling and squaring a Taylor series. For judging where the truncated series holds.
    """
    A, B = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A * tau, B * tau
    return _expm(block)[:n, n:]


def _expm(M: NDArray[np.float64]) -> NDArray[np.float64]:
    """exp(M): M scaled by 2^-s to a 1-norm <= 1/2, a 20-term Taylor series, s squarings.

    With ||M / 2^s|| <= 1/2 the series' remainder is below 0.5^21 / 21! (1e-26) of the result,
    far under the rounding of the squarings.
    """
    norm = float(np.linalg.norm(M, 1))
    squarings = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    scaled = M / 2.0**squarings
    result = np.eye(len(M))
    term = np.eye(len(M))
    for k in range(1, 21):
        term = term @ scaled / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def gamma_series_limit(u: float = 1.1, terms: int | None = None, rtol: float = 0.01) -> float:
    """The longest horizon at trim for which the truncated Gamma series stays within `rtol`.

    The error is that of the whole matrix (Frobenius norm, relative to the exact Gamma), with
    `terms` series terms (default n = 12, as the law uses): beyond it the series grows like
    tau^terms while the exact Gamma does not, so a horizon there means nothing. Found by
    bisection between 0.01 s and 1000 s (the error grows with tau).
    """
    A, B = _core.NpsAuv().jacobian(*trim_point(u))

    def error(tau: float) -> float:
        exact = gamma_exact(A, B, tau)
        series = gamma(A, B, tau, A.shape[0] if terms is None else terms)
        return float(np.linalg.norm(series - exact) / np.linalg.norm(exact))

    lo, hi = 0.01, 1000.0
    if error(hi) <= rtol:
        return hi
    for _ in range(60):
        mid = float(np.sqrt(lo * hi))  # the horizons span decades
        if error(mid) <= rtol:
            lo = mid
        else:
            hi = mid
    return lo


def trim_point(u: float = 1.1, z: float = 10.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Straight level flight at surge speed u: planes at zero, n = 2500 u / pi rpm."""
    x = np.zeros(12)
    x[0], x[8] = u, z
    inputs = np.zeros(6)
    inputs[5] = _core.NpsAuv.trim_rpm(u)
    return x, inputs


def gamma_z_stern(taus: NDArray[np.float64], u: float = 1.1) -> tuple[NDArray[np.float64], float | None]:
    """Gamma[z, delta_s](tau) at trim for each tau, and the tau where it changes sign."""
    plant = _core.NpsAuv()
    x, inputs = trim_point(u)
    A, B = plant.jacobian(x, inputs)
    values = np.array([gamma(A, B, float(tau))[8, 1] for tau in taus])
    crossing = None
    sign_changes = np.nonzero(np.diff(np.sign(values)))[0]
    if len(sign_changes):
        k = sign_changes[0]
        lo, hi = float(taus[k]), float(taus[k + 1])
        for _ in range(60):  # bisection on the sign change
            mid = 0.5 * (lo + hi)
            if np.sign(gamma(A, B, mid)[8, 1]) == np.sign(values[k]):
                lo = mid
            else:
                hi = mid
        crossing = 0.5 * (lo + hi)
    return values, crossing


def gamma_z_stern_exact(taus: NDArray[np.float64], u: float = 1.1) -> NDArray[np.float64]:
    """The untruncated Gamma[z, delta_s](tau) at trim for each tau (gamma_exact)."""
    A, B = _core.NpsAuv().jacobian(*trim_point(u))
    return np.array([gamma_exact(A, B, float(tau))[8, 1] for tau in taus])


# ------------------------------------------------------------------------------ terms


# Bands for a step of zero size (the term only regulates), by unit.
_BAND_FLOOR = {"m/s": 0.01, "rad/s": 0.001, "m": 0.1, "rad": 0.01}


@dataclass
class TermResponse:
    """How one objective term (a state and its reference) answered the last step of its reference.

    With a constant reference the step is the whole run; with reference changes or waypoints
    it is the part after the last change (`step_time`), from the state there to the new value.
    """

    label: str
    unit: str
    step_time: float  # [s] when the reference took its final value
    start: float  # the state at step_time
    target: float  # the final reference
    band: float
    settling_time: float | None  # [s] (absolute) from which |error| <= band to the end; None if never
    overshoot: float  # [unit] past the target, in the direction of the step
    overshoot_percent: float | None  # of the step size; None for a zero step
    final_error: float  # state - reference at the end
    iae: float  # [unit s] over the whole run


def term_response(result: RunResult, label: str, band: float | None = None) -> TermResponse:
    """Settling time (to `band`, default 2 % of the step or a small floor), overshoot and IAE."""
    state = label.rsplit(".", 1)[1]
    y, r = result.state(state), result.reference(label)
    k = last_step(r)
    start, target = float(y[k]), float(r[-1])
    unit = result.state_unit(state)
    step = abs(target - start)
    if band is None:
        band = max(0.02 * step, _BAND_FLOOR.get(unit, 0.0))
    over = overshoot(y[k:], start, target)
    return TermResponse(
        label=label,
        unit=unit,
        step_time=float(result.t[k]),
        start=start,
        target=target,
        band=float(band),
        settling_time=settling_time(result.t, y, r, band),
        overshoot=over,
        overshoot_percent=100.0 * over / step if step > 0 else None,
        final_error=float(y[-1] - r[-1]),
        iae=integrated_absolute_error(result.t, y, r),
    )


def iae_per_term(result: RunResult) -> dict[str, float]:
    """Integrated absolute error of every objective term, by label ("depth.z": m s, ...)."""
    return {
        label: integrated_absolute_error(result.t, result.state(label.rsplit(".", 1)[1]), result.reference(label))
        for label in result.reference_labels
    }


@dataclass
class ActuatorUsage:
    """How hard one input worked. From the samples: `travel` (sum of |change| between samples)
    is a lower bound, since a bang-bang slope may reverse between two samples."""

    input: str
    unit: str
    time_at_limit: float  # [s] on its lower or upper limit
    fraction_at_limit: float
    travel: float  # [unit]
    travel_per_second: float  # [unit/s] travel over the record's length
    max_abs: float  # [unit]
    min: float
    max: float


def actuator_usage(result: RunResult, tolerance: float = 1e-9) -> dict[str, ActuatorUsage]:
    """Per input: time at a limit (within tolerance x range), total travel and travel per second, extremes."""
    s = result.scenario
    dt = np.diff(result.t)
    usage = {}
    for i, name in enumerate(result.input_names):
        u = result.u[:, i]
        lower, upper = float(s.lower[i]), float(s.upper[i])
        slack = tolerance * (upper - lower)
        at_limit = (u <= lower + slack) | (u >= upper - slack)
        # Sample-and-hold: a sample at a limit counts for the interval after it.
        time = float(np.sum(dt[at_limit[:-1]])) if len(dt) else 0.0
        span = float(result.t[-1] - result.t[0]) if len(dt) else 0.0
        travel = float(np.sum(np.abs(np.diff(u))))
        usage[name] = ActuatorUsage(
            input=name,
            unit=result.input_unit(name),
            time_at_limit=time,
            fraction_at_limit=time / span if span > 0 else 0.0,
            travel=travel,
            travel_per_second=travel / span if span > 0 else 0.0,
            max_abs=float(np.max(np.abs(u))),
            min=float(np.min(u)),
            max=float(np.max(u)),
        )
    return usage


def control_update_stats(result: RunResult) -> dict[str, Any]:
    """Control calculations: counts and rates (from stats), the horizon tau over the samples."""
    stats, s = result.stats, result.scenario
    calculations = int(stats["control_calculations"])
    tau = result.horizon[result.horizon > 0]  # 0 before the first calculation
    out: dict[str, Any] = {
        "control_calculations": calculations,
        "mean_update_rate_hz": calculations / s.t_end,
        "mean_interval_s": s.t_end / calculations if calculations else None,
        "calculations_per_integrator_event": calculations / stats["integrator_events"] if stats["integrator_events"] else None,
        "tau_min_s": float(tau.min()) if len(tau) else None,
        "tau_median_s": float(np.median(tau)) if len(tau) else None,
        "tau_max_s": float(tau.max()) if len(tau) else None,
        # With "at_least", how often the floor T (not the time to the next event) set tau.
        "tau_at_floor_fraction": float(np.mean(tau == s.horizon.length)) if len(tau) else None,
    }
    out["max_local_update_rate_hz"] = float(np.max(local_update_rate(result)))
    return out


def local_update_rate(result: RunResult, window_s: float = 2.0) -> NDArray[np.float64]:
    """Control calculations per second over the `window_s` before each sample after the first.

    One sample interval holds only a handful of calculations, so the rate is counted over a
    window; `window_s` at or below the sample period gives the per-interval rate.
    """
    t, counts = result.t, result.control_counts
    start = np.searchsorted(t, t[1:] - window_s, side="left")
    start = np.minimum(start, np.arange(len(t) - 1))  # at least one interval
    return (counts[1:] - counts[start]) / (t[1:] - t[start])


def waypoint_report(result: RunResult) -> list[dict[str, Any]]:
    """Per waypoint: where it is, when it was reached and how close the vehicle came."""
    s = result.scenario
    rows = []
    for k, w in enumerate(s.guidance.waypoints):
        reached = k < len(result.waypoint_reached_times)
        rows.append({
            "index": k, "x": w.x, "y": w.y, "z": w.z, "speed": w.speed,
            "reached": reached,
            "time_s": result.waypoint_reached_times[k] if reached else None,
            "distance_m": result.waypoint_reached_distances[k] if reached else None,
        })
    return rows


def _distance_to_segment(p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """Horizontal distance of each point p (N, 2) to the segment from a to b."""
    d = b - a
    length2 = float(d @ d)
    s = np.zeros(len(p)) if length2 == 0 else np.clip((p - a) @ d / length2, 0.0, 1.0)
    return np.asarray(np.linalg.norm(p - (a + s[:, None] * d), axis=1))


def cross_track_report(result: RunResult) -> list[dict[str, Any]]:
    """Per leg: the horizontal cross-track error once the vehicle has turned onto it.

    Leg k runs from waypoint k - 1 (for k = 0 from the start position) to waypoint k. While the
    guidance heads for waypoint k, a sample belongs to leg k once it is nearer to leg k than to
    leg k - 1 (it has passed the bisector of the corner), and to leg k - 1 before: so a leg's
    figures start after the turn onto it and include the turn off it. The error is the
    distance to the leg's segment; max and RMS over the samples up to the last waypoint.
    """
    s = result.scenario
    if not s.guidance.waypoints:
        return []
    plan = result.x[:, [6, 7]]
    corners = np.array([plan[0]] + [[w.x, w.y] for w in s.guidance.waypoints], dtype=float)
    count = len(s.guidance.waypoints)
    active = np.asarray(result.waypoint_index)
    leg_of = np.full(len(result.t), -1)
    for k in range(count):
        on = np.nonzero(active == k)[0]
        leg_of[on] = k
        if k > 0 and len(on):
            here = _distance_to_segment(plan[on], corners[k], corners[k + 1])
            before = _distance_to_segment(plan[on], corners[k - 1], corners[k])
            leg_of[on[before < here]] = k - 1
    rows = []
    for k in range(count):
        samples = np.nonzero(leg_of == k)[0]
        error = _distance_to_segment(plan[samples], corners[k], corners[k + 1])
        rows.append({
            "leg": k, "to_waypoint": k, "samples": int(len(samples)),
            "from_s": float(result.t[samples[0]]) if len(samples) else None,
            "to_s": float(result.t[samples[-1]]) if len(samples) else None,
            "max_m": float(error.max()) if len(samples) else None,
            "rms_m": float(np.sqrt(np.mean(error**2))) if len(samples) else None,
        })
    return rows


def summarize(result: RunResult) -> dict[str, Any]:
    """The figures of merit of a run as plain values (for summary.json)."""
    return {
        "terms": {label: asdict(term_response(result, label)) for label in result.reference_labels},
        "iae": iae_per_term(result),
        "actuators": {name: asdict(u) for name, u in actuator_usage(result).items()},
        "control_updates": control_update_stats(result),
        "waypoints": waypoint_report(result),
        "cross_track": cross_track_report(result),
    }
