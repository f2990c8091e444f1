"""Figures of a sampled signal against its target: settling time, overshoot, integrated error.

Plain functions of arrays, the bottom of the results layer: the analysis of a run and its
outcome both use them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


def settling_time(t: ArrayLike, y: ArrayLike, target: ArrayLike, band: float) -> float | None:
    """The time from which |y - target| <= band holds to the end of the record; None if never.

    `target` may be a number or an array (a reference that moves).
    """
    t, error = np.asarray(t, dtype=float), np.abs(np.asarray(y, dtype=float) - np.asarray(target, dtype=float))
    outside = np.nonzero(error > band)[0]
    if len(outside) == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return None
    return float(t[outside[-1] + 1])


def overshoot(y: ArrayLike, start: float, target: float) -> float:
    """How far y goes beyond `target` in the direction of the step from `start` (>= 0)."""
    y = np.asarray(y, dtype=float)
    direction = np.sign(target - start)
    if direction == 0:
        return 0.0
    return float(max(0.0, np.max(direction * (y - target))))


def integrated_absolute_error(t: ArrayLike, y: ArrayLike, target: ArrayLike) -> float:
    """Integral of |y - target| dt over the record (trapezoidal rule on the samples)."""
    t = np.asarray(t, dtype=float)
    error = np.abs(np.asarray(y, dtype=float) - np.asarray(target, dtype=float))
    return float(np.sum(0.5 * (error[1:] + error[:-1]) * np.diff(t)))


def last_step(reference: ArrayLike) -> int:
    """The index of the first sample at the reference's final value after its last change (0 for
    a constant reference): where the response to the last step begins."""
    r = np.asarray(reference, dtype=float)
    changes = np.nonzero(r[1:] != r[:-1])[0]
    return int(changes[-1]) + 1 if len(changes) else 0
