"""NPS AUV II as the classic MSS toolbox function npsauv.m computes it, in plain numpy.

Written for bench/bench_npsauv.py from ../shared/docs/npsauv-model.md (sections 3-8), quirks
included: the rounded inverse mass matrix, 11 equally weighted cross-flow nodes, the cross-flow
skipped when v = w = 0, `+Cz` and `(w + x q)` in the pitch term. Vectorised over N points:
x has shape (N, 12), u shape (N, 6) in the paper's input order
[delta_r, delta_s, delta_b, delta_bs, delta_bp, n] (the toolbox takes bp before bs).

No domain checks: where the C++ plant raises ModelDomainError this returns inf or NaN.
"""

from __future__ import annotations

import numpy as np

# --- constants (section 3) -------------------------------------------------------------------
L, rho = 5.3, 1000.0
r2, r3, r4, r5 = rho * L**2 / 2, rho * L**3 / 2, rho * L**4 / 2, rho * L**5 / 2
m_nd = 5454.54 / r3          # the toolbox's nondimensional mass m'
m = m_nd * r3                # and the kilograms it multiplies back
W, B = 53400.0, 53400.0
xG, yG, zG = 0.0, 0.0, 0.061
xB, yB, zB = 0.0, 0.0, 0.0
Ix, Iy, Iz = 2038.0, 13587.0, 13587.0
Ixy, Iyz, Ixz = -13.58, -13.58, -13.58
Cd0 = 0.00385

PLANE_LIMIT = 0.3490658503988659  # 20 deg
SHAFT_LIMIT = 1500.0              # rpm

# --- hydrodynamic derivatives (section 4; the unused acceleration derivatives are left out) ---
Xpp, Xqq, Xrr, Xpr, Xwq = 7.0e-3, -1.5e-2, 4.0e-3, 7.5e-4, -2.0e-1
Xvp, Xvr, Xqds, Xqdb2, Xrdr = -3.0e-3, 2.0e-2, 2.5e-2, -1.3e-3, -1.0e-3
Xvv, Xww, Xvdr, Xwds, Xwdb2 = 5.3e-2, 1.7e-1, 1.7e-3, 4.6e-2, 0.5e-2
Xdsds, Xdbdb2, Xdrdr, Xqdsn, Xwdsn, Xdsdsn = -1.0e-2, -4.0e-3, -1.0e-2, 2.0e-3, 3.5e-3, -1.6e-3

Ypq, Yqr, Yp, Yr, Yvq = 4.0e-3, -6.5e-3, 3.0e-3, 3.0e-2, 2.4e-2
Ywp, Ywr, Yv, Yvw, Ydr = 2.3e-1, -1.9e-2, -1.0e-1, 6.8e-2, 2.7e-2

Zpp, Zpr, Zrr, Zq, Zvp = 1.3e-4, 6.7e-3, -7.4e-3, -1.4e-1, -4.8e-2
Zvr, Zw, Zvv, Zds, Zdb2 = 4.5e-2, -3.0e-1, -6.8e-2, -7.3e-2, -1.3e-2
Zqn, Zwn, Zdsn = -2.9e-3, -5.1e-3, -1.0e-2

Kpq, Kqr, Kp, Kr, Kvq = -6.9e-5, 1.7e-2, -1.1e-2, -8.4e-4, -5.1e-3
Kwp, Kwr, Kv, Kvw, Kdb2 = -1.3e-4, 1.4e-2, 3.1e-3, -1.9e-1, 0.0
Kpn, Kprop = -5.7e-4, 0.0

Mpp, Mpr, Mrr, Muq, Mvp = 5.3e-5, 5.0e-3, 2.9e-3, -6.8e-2, 1.2e-3
Mvr, Muw, Mvv, Mds, Mdb2 = 1.7e-2, 1.0e-1, -2.6e-2, -4.1e-2, 3.5e-3
Mqn, Mwn, Mdsn = -1.6e-3, -2.9e-3, -5.2e-3

Npq, Nqr, Np, Nr, Nvq = -2.1e-2, 2.7e-3, -8.4e-4, -1.6e-2, -1.0e-2
Nwp, Nwr, Nv, Nvw, Ndr = -1.7e-2, 7.4e-3, -7.4e-3, -2.7e-2, -1.3e-2
Nprop = 0.0

# Cross-flow strips (section 7): the colon range -L/2 : L/10 : L/2 (its last element is the
# limit itself), every node weighted with dx = L/10.
DX = L / 10
NODES = -L / 2 + np.arange(11) * DX
NODES[-1] = L / 2

# The rounded inverse mass matrix hard-coded in npsauv.m (section 8): nudot = MINV @ tau.
MINV = np.array([
    [1.662e-4, 1.846e-10, 1.303e-7, 3.726e-9, -1.132e-6, 7.320e-10],
    [1.846e-10, 1.052e-4, 3.843e-10, 9.638e-6, -3.340e-9, 2.368e-6],
    [1.303e-7, 3.843e-10, 4.315e-5, 7.757e-9, -2.357e-6, 1.524e-9],
    [3.726e-9, 9.638e-6, 7.757e-9, 2.431e-4, -6.742e-8, -7.740e-7],
    [-1.132e-6, -3.340e-9, -2.357e-6, -6.742e-8, 2.049e-5, -1.324e-8],
    [7.320e-10, 2.368e-6, 1.524e-9, -7.740e-7, -1.324e-8, 4.838e-5],
])


def crossflow_sums(v: np.ndarray, w: np.ndarray, q: np.ndarray, r: np.ndarray):
    """Cy, Cz, Cm, Cn (section 7), each of shape (N,); zero where v = w = 0 exactly."""
    gated = (v * v + w * w) != 0.0
    x = NODES[None, :]                                   # (1, 11)
    vl = v[:, None] + x * r[:, None]                     # (N, 11)
    wl = w[:, None] - x * q[:, None]
    ucf = np.sqrt(vl * vl + wl * wl)
    ucf = np.where(gated[:, None], ucf, 1.0)             # gated-off rows: no 0/0
    d_over_u = (0.3 * vl * vl + 0.6 * wl * wl) / ucf * DX
    cy = (d_over_u * vl).sum(axis=1)
    cz = (d_over_u * wl).sum(axis=1)
    cm = (d_over_u * (w[:, None] + x * q[:, None]) * x).sum(axis=1)   # (w + x q): toolbox
    cn = (d_over_u * vl * x).sum(axis=1)
    return tuple(np.where(gated, c, 0.0) for c in (cy, cz, cm, cn))


def derivatives(x: np.ndarray, ui: np.ndarray) -> np.ndarray:
    """xdot, shape (N, 12), for x of shape (N, 12) and u of shape (N, 6) (paper's order)."""
    u, v, w, p, q, r = x[:, 0], x[:, 1], x[:, 2], x[:, 3], x[:, 4], x[:, 5]
    phi, theta, psi = x[:, 9], x[:, 10], x[:, 11]

    # Saturation, then rpm -> rad/s.
    planes = np.clip(ui[:, :5], -PLANE_LIMIT, PLANE_LIMIT)
    dr, ds, db, dbs, dbp = planes.T
    n = np.clip(ui[:, 5], -SHAFT_LIMIT, SHAFT_LIMIT) * 2 * np.pi / 60

    # Propulsion (section 6).
    eta = 0.012 * n / u
    Xprop = Cd0 * (eta * np.abs(eta) - 1)
    Ct = 0.008 * L**2 * eta * np.abs(eta) / 2
    Ct1 = 0.008 * L**2 / 2
    eps = -1 + (np.sign(n) / np.sign(u)) * (np.sqrt(Ct + 1) - 1) / (np.sqrt(Ct1 + 1) - 1)

    Cy, Cz, Cm, Cn = crossflow_sums(v, w, q, r)
    sphi, cphi = np.sin(phi), np.cos(phi)
    sth, cth = np.sin(theta), np.cos(theta)
    spsi, cpsi = np.sin(psi), np.cos(psi)

    # Forces and moments (section 5).
    tau1 = (r3 * (Xrdr * u * r * dr + (Xqds * ds + Xqdb2 * dbp + Xqdb2 * dbs) * u * q)
            + r2 * (Xvdr * u * v * dr + (Xwds * ds + Xwdb2 * dbs + Xwdb2 * dbp) * u * w
                    + (Xdsds * ds**2 + Xdbdb2 * db**2 + Xdrdr * dr**2) * u**2)
            + r3 * Xqdsn * u * q * ds * eps
            + r2 * (Xwdsn * u * w * ds + Xdsdsn * u**2 * ds**2) * eps
            + r2 * u**2 * Xprop)
    X = (r3 * ((m_nd + Xvr) * v * r + (Xwq - m_nd) * w * q + Xvp * v * p)
         + r4 * ((m_nd * xG / L + Xqq) * q**2 + (m_nd * xG / L + Xrr) * r**2
                 - (m_nd * yG / L) * p * q + (Xpr - m_nd * zG / L) * p * r + Xpp * p**2)
         + r2 * (Xvv * v**2 + Xww * w**2)
         - (W - B) * sth
         + tau1)

    Y = (r2 * (Yv * u * v + Yvw * v * w)
         + r3 * (Yp * u * p + Yr * u * r + Yvq * v * q + Ywp * w * p + Ywr * w * r)
         + r4 * (Ypq * p * q + Yqr * q * r)
         + (W - B) * cth * sphi
         - m * (u * r - w * p + xG * p * q - yG * (p**2 + r**2) + zG * q * r)
         + r2 * Ydr * u**2 * dr
         - rho / 2 * Cy)

    tau3 = (r2 * u**2 * (Zds * ds + Zdb2 * dbs + Zdb2 * dbp)
            + r3 * Zqn * u * q * eps
            + r2 * (Zwn * u * w + Zdsn * u**2 * ds) * eps)
    Z = (r2 * (Zw * w * u + Zvv * v**2)
         + r3 * (Zq * u * q + Zvp * v * p + Zvr * v * r)
         + r4 * (Zpp * p**2 + Zpr * p * r + Zrr * r**2)
         + (W - B) * cth * cphi
         - m * (v * p - u * q + xG * p * r + yG * q * r - zG * (p**2 + q**2))
         + tau3
         + rho / 2 * Cz)  # the toolbox's PLUS sign

    tau4 = r4 * Kpn * u * p * eps + r3 * u**3 * Kprop + r3 * u**2 * (Kdb2 * dbp + Kdb2 * dbs)
    K = (r3 * (Kv * u * v + Kvw * v * w)
         + r4 * (Kp * u * p + Kr * u * r + Kvq * v * q + Kwp * w * p + Kwr * w * r)
         + r5 * (Kpq * p * q + Kqr * q * r)
         + (Iy - Iz) * q * r - Ixy * p * r - (r**2 - q**2) * Iyz + Ixz * p * q
         - m * (yG * (v * p - u * q) - zG * (u * r - w * p))
         + (yG * W - yB * B) * cphi * cth - (zG * W - zB * B) * cth * sphi
         + tau4)

    tau5 = (r4 * Mqn * u * q * eps + r3 * (Mwn * w * u + Mdsn * u**2 * ds) * eps
            + r3 * u**2 * (Mds * ds + Mdb2 * dbp + Mdb2 * dbs))
    M = (r3 * (Muw * u * w + Mvv * v**2)
         + r4 * (Muq * u * q + Mvp * v * p + Mvr * v * r)
         + r5 * (Mpp * p**2 + Mpr * p * r + Mrr * r**2)
         - (xG * W - xB * B) * cphi * cth - (zG * W - zB * B) * sth
         + (Iz - Ix) * p * r + Ixy * q * r - Iyz * p * q - (p**2 - r**2) * Ixz
         + m * (xG * (v * p - u * q) - zG * (w * q - v * r))
         + tau5
         - rho / 2 * Cm)

    N = (r3 * (Nv * u * v + Nvw * v * w)
         + r4 * (Np * u * p + Nr * u * r + Nvq * v * q + Nwp * w * p + Nwr * w * r)
         + r5 * (Npq * p * q + Nqr * q * r)
         + (xG * W - xB * B) * sphi * cth + (yG * W - yB * B) * sth
         + (Ix - Iy) * p * q + (p**2 - q**2) * Ixy + Iyz * p * r - Ixz * q * r
         - m * (xG * (u * r - w * p) - yG * (w * q - v * r))
         + r3 * u**2 * Nprop + r3 * u**2 * Ndr * dr
         - rho / 2 * Cn)

    xdot = np.empty((x.shape[0], 12))
    xdot[:, :6] = np.stack([X, Y, Z, K, M, N], axis=1) @ MINV.T

    # Kinematics (section 8): zyx Euler angles.
    xdot[:, 6] = cpsi * cth * u + (cpsi * sth * sphi - spsi * cphi) * v + (spsi * sphi + cpsi * cphi * sth) * w
    xdot[:, 7] = spsi * cth * u + (cphi * cpsi + sphi * sth * spsi) * v + (cphi * sth * spsi - cpsi * sphi) * w
    xdot[:, 8] = -sth * u + cth * sphi * v + cphi * cth * w
    tth = np.tan(theta)
    xdot[:, 9] = p + sphi * tth * q + cphi * tth * r
    xdot[:, 10] = cphi * q - sphi * r
    xdot[:, 11] = sphi / cth * q + cphi / cth * r
    return xdot


def jacobian(x: np.ndarray, ui: np.ndarray) -> np.ndarray:
    """df/dz, shape (N, 12, 18), z = [x; u], by central differences in one batched call of
    derivatives() over 36 N perturbed points (step eps^(1/3) max(1, |z_k|))."""
    z = np.concatenate([x, ui], axis=1)                          # (N, 18)
    h = np.finfo(float).eps ** (1 / 3) * np.maximum(1.0, np.abs(z))
    steps = h[None, :, :] * np.eye(18)[:, None, :]               # (18, N, 18): column k bumped
    zz = np.concatenate([z[None] + steps, z[None] - steps])      # (36, N, 18)
    zz = zz.reshape(-1, 18)
    f = derivatives(zz[:, :12], zz[:, 12:]).reshape(2, 18, -1, 12)
    J = (f[0] - f[1]) / (2 * h.T[:, :, None])                     # (18, N, 12)
    return J.transpose(1, 2, 0)
