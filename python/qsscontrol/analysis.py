"""Analysis helpers: the trim linearisation and Gamma[z, delta_s](tau)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import _core
from .scenario import gamma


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
