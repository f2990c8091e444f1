"""Nonlinear MPC (the third baseline, optional): multiple shooting on the plant's own equations,
solved by IPOPT through CasADi. Needs the optional dependency casadi (`pip install 'qsscontrol[nmpc]'`).

Decision variables: the states X_0..X_N and the inputs U_0..U_{N-1} of N shooting intervals of
length dt. Constraints:
    X_0 = x(t),   X_{k+1} = F(X_k, U_k)                   (the plant over one interval)
    lower <= U_k <= upper,   |U_k - U_{k-1}| <= rate_limit dt,   U_{-1} = the input held now
Cost (the linear MPC's, qsscontrol.control.mpc, so that the two can be compared term by term):
    sum_{k=1..N} (X_k - r)^T Q (X_k - r) + (X_N - r)^T (Q_N - Q) (X_N - r)
  + sum_{k=0..N-1} (U_k - u_r)^T R (U_k - u_r) + (U_k - U_{k-1})^T S (U_k - U_{k-1})

F is `substeps` RK4 steps of the compiled plant (`plant.derivatives`), called from CasADi through a
callback; its Jacobian is exact, chained through the RK4 stages from the plant's exact Jacobian
(`plant.jacobian`, the same one the QSS2 integrator and ODC use). Writing the NPS AUV II's
equations again in CasADi symbolics (its cross-flow integral, the toolbox's quirks) would be a
second copy of the model to keep equal to the first; the callback costs a Python round trip per
interval but no second model, and serves every registered plant.

Hessian: "gauss-newton" (default) gives IPOPT the cost's exact Hessian and leaves out the model's
second derivatives (the multipliers times the Hessians of F), the generalised Gauss-Newton
approximation usual in multiple-shooting MPC: it converges in a few iterations when the
predicted trajectory is near feasible, as it is after the warm start from the shifted previous
plan. "limited-memory" is IPOPT's L-BFGS instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .mpc import AutopilotRoles, MpcConfig, MpcConfigError

__all__ = ["NmpcConfig", "NmpcConfigError", "Nmpc", "NmpcAutopilot", "rk4_step"]

Array = NDArray[np.float64]
EXTRA = "nmpc"


class NmpcConfigError(MpcConfigError):
    """A bad NMPC configuration; the message names the field (nmpc.<field>)."""


def _casadi() -> Any:
    try:
        import casadi
    except ImportError as exc:
        raise ImportError(f"qsscontrol.control.nmpc needs CasADi (with IPOPT): pip install 'qsscontrol[{EXTRA}]'") from exc
    return casadi


@dataclass(frozen=True)
class NmpcConfig(MpcConfig):
    """MpcConfig's horizon, step, weights, box and rate limits, and: `substeps` RK4 steps per
    shooting interval, `hessian` ("gauss-newton" or "limited-memory"); `eps` is IPOPT's tol,
    `max_iter` its iteration limit, `settings` further IPOPT options (without the "ipopt."
    prefix)."""

    substeps: int = 1
    hessian: str = "gauss-newton"
    max_iter: int = 100
    settings: dict[str, Any] = field(default_factory=dict)

    def check(self, n: int, m: int) -> None:
        try:
            super().check(n, m)
        except MpcConfigError as exc:
            raise NmpcConfigError(str(exc).replace("mpc.", "nmpc.", 1)) from None
        if not (isinstance(self.substeps, int) and self.substeps >= 1):
            raise NmpcConfigError(f"nmpc.substeps must be an integer >= 1, got {self.substeps!r}")
        if self.hessian not in ("gauss-newton", "limited-memory"):
            raise NmpcConfigError(f"nmpc.hessian must be 'gauss-newton' or 'limited-memory', got {self.hessian!r}")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise NmpcConfigError(f"nmpc.max_iter must be an integer >= 1, got {self.max_iter!r}")


def rk4_step(plant: Any, x: Array, u: Array, dt: float, substeps: int = 1,
             jacobian: bool = False) -> tuple[Array, Array | None]:
    """`substeps` RK4 steps of length dt / substeps with u held; with `jacobian`, also
    d x_next / d [x; u] (n x (n + m)), exact for the RK4 map, from the plant's exact Jacobian."""
    if jacobian:
        return _rk4_with_jacobian(plant, x, u, dt, substeps)
    h = dt / substeps
    xk = np.asarray(x, dtype=float)
    for _ in range(substeps):
        k1 = np.asarray(plant.derivatives(xk, u), dtype=float)
        k2 = np.asarray(plant.derivatives(xk + 0.5 * h * k1, u), dtype=float)
        k3 = np.asarray(plant.derivatives(xk + 0.5 * h * k2, u), dtype=float)
        k4 = np.asarray(plant.derivatives(xk + h * k3, u), dtype=float)
        xk = xk + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return xk, None


def _rk4_with_jacobian(plant: Any, x: Array, u: Array, dt: float, substeps: int) -> tuple[Array, Array]:
    """The RK4 map and its Jacobian by the chain rule through the stages: stage s at
    x_s = x_k + c_s h k_{s-1} has d k_s = A_s d x_s + B_s d u."""
    n, m = x.size, u.size
    h = dt / substeps
    xk = np.asarray(x, dtype=float)
    D = np.hstack([np.eye(n), np.zeros((n, m))])  # d x_k / d [x; u]
    Du = np.hstack([np.zeros((m, n)), np.eye(m)])
    for _ in range(substeps):
        ks: list[Array] = []
        dks: list[Array] = []
        for c in (0.0, 0.5, 0.5, 1.0):
            xs, dxs = (xk, D) if not ks else (xk + c * h * ks[-1], D + c * h * dks[-1])
            ks.append(np.asarray(plant.derivatives(xs, u), dtype=float))
            A, B = (np.asarray(M, dtype=float) for M in plant.jacobian(xs, u))
            dks.append(A @ dxs + B @ Du)
        xk = xk + (h / 6.0) * (ks[0] + 2.0 * ks[1] + 2.0 * ks[2] + ks[3])
        D = D + (h / 6.0) * (dks[0] + 2.0 * dks[1] + 2.0 * dks[2] + dks[3])
    return xk, D


def _interval_function(ca: Any, plant: Any, n: int, m: int, dt: float, substeps: int, gauss_newton: bool) -> Any:
    """F(z) = x_next for z = [x; u] as a CasADi Function (a callback) with its exact Jacobian;
    for Gauss-Newton the Jacobian's own derivative is declared zero (no model curvature)."""

    class Zero(ca.Callback):  # the derivative of the Jacobian: structurally zero
        def __init__(self, name: str, opts: dict[str, Any]) -> None:
            ca.Callback.__init__(self)
            self.construct(name, opts)

        def get_n_in(self) -> int:
            return 3

        def get_n_out(self) -> int:
            return 2

        def get_sparsity_in(self, i: int) -> Any:
            return [ca.Sparsity.dense(n + m, 1), ca.Sparsity(n, 1), ca.Sparsity(n, n + m)][i]

        def get_sparsity_out(self, i: int) -> Any:
            return [ca.Sparsity(n * (n + m), n + m), ca.Sparsity(n * (n + m), n)][i]

        def eval(self, arg: Any) -> Any:
            return [ca.DM(ca.Sparsity(n * (n + m), n + m)), ca.DM(ca.Sparsity(n * (n + m), n))]

    class Jacobian(ca.Callback):
        def __init__(self, name: str, opts: dict[str, Any]) -> None:
            ca.Callback.__init__(self)
            self.zero: Any = None
            self.construct(name, opts)

        def get_n_in(self) -> int:
            return 2

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int) -> Any:
            return ca.Sparsity.dense(n + m, 1) if i == 0 else ca.Sparsity(n, 1)  # z; the output, unused

        def get_sparsity_out(self, i: int) -> Any:
            return ca.Sparsity.dense(n, n + m)

        def eval(self, arg: Any) -> Any:
            z = np.asarray(arg[0]).ravel()
            return [ca.DM(_rk4_with_jacobian(plant, z[:n], z[n:], dt, substeps)[1])]

        # The buffer interface: no DM built per call (half the callback's time otherwise).
        def has_eval_buffer(self) -> bool:
            return True

        def eval_buffer(self, arg: Any, res: Any) -> int:
            z = np.frombuffer(arg[0], dtype=float)
            D = _rk4_with_jacobian(plant, z[:n], z[n:], dt, substeps)[1]
            np.frombuffer(res[0], dtype=float)[:] = D.ravel(order="F")  # CasADi is column-major
            return 0

        def has_jacobian(self) -> bool:
            return gauss_newton

        def get_jacobian(self, name: str, inames: Any, onames: Any, opts: dict[str, Any]) -> Any:
            self.zero = Zero(name, opts)
            return self.zero

    class Interval(ca.Callback):
        def __init__(self, name: str, opts: dict[str, Any]) -> None:
            ca.Callback.__init__(self)
            self.jac: Any = None
            self.construct(name, opts)

        def get_n_in(self) -> int:
            return 1

        def get_n_out(self) -> int:
            return 1

        def get_sparsity_in(self, i: int) -> Any:
            return ca.Sparsity.dense(n + m, 1)

        def get_sparsity_out(self, i: int) -> Any:
            return ca.Sparsity.dense(n, 1)

        def eval(self, arg: Any) -> Any:
            z = np.asarray(arg[0]).ravel()
            x_next, _ = rk4_step(plant, z[:n], z[n:], dt, substeps)
            return [ca.DM(x_next)]

        def has_eval_buffer(self) -> bool:
            return True

        def eval_buffer(self, arg: Any, res: Any) -> int:
            z = np.frombuffer(arg[0], dtype=float)
            np.frombuffer(res[0], dtype=float)[:] = rk4_step(plant, z[:n], z[n:], dt, substeps)[0]
            return 0

        def has_jacobian(self) -> bool:
            return True

        def get_jacobian(self, name: str, inames: Any, onames: Any, opts: dict[str, Any]) -> Any:
            self.jac = Jacobian(name, opts)
            return self.jac

    return Interval("plant_interval", {"enable_fd": False})


class Nmpc:
    """The multiple-shooting NLP, built once (CasADi nlpsol with IPOPT) and solved at each call
    with a warm start from the shifted previous plan."""

    def __init__(self, plant: Any, config: NmpcConfig) -> None:
        ca = _casadi()
        n, m = int(plant.n_states), int(plant.n_inputs)
        config.check(n, m)
        self.plant, self.config, self.n, self.m = plant, config, n, m
        N, dt = config.horizon, config.step
        self._F = _interval_function(ca, plant, n, m, dt, config.substeps, config.hessian == "gauss-newton")
        X = ca.MX.sym("X", n, N + 1)
        U = ca.MX.sym("U", m, N)
        P = ca.MX.sym("P", 2 * n + 2 * m)  # x0, reference, input reference, the input held now
        x0, r, ur, up = P[:n], P[n:2 * n], P[2 * n:2 * n + m], P[2 * n + m:]
        Q = np.asarray(config.state_weights, dtype=float)
        QN = np.asarray(config.terminal_weights if config.terminal_weights is not None else config.state_weights,
                        dtype=float)
        R = np.asarray(config.input_weights, dtype=float)
        S = np.zeros(m) if config.rate_weights is None else np.asarray(config.rate_weights, dtype=float)
        cost = 0
        g = [X[:, 0] - x0]
        for k in range(N):
            g.append(X[:, k + 1] - self._F(ca.vertcat(X[:, k], U[:, k])))
            e = X[:, k + 1] - r
            cost += ca.dot(Q if k < N - 1 else QN, e * e)
            du = U[:, k] - (up if k == 0 else U[:, k - 1])
            cost += ca.dot(R, (U[:, k] - ur) ** 2) + ca.dot(S, du * du)
        self._n_shooting = n * (N + 1)
        lbg, ubg = [np.zeros(self._n_shooting)], [np.zeros(self._n_shooting)]
        if config.rate_limit is not None:
            rate = np.asarray(config.rate_limit, dtype=float) * dt
            for k in range(N):
                g.append(U[:, k] - (up if k == 0 else U[:, k - 1]))
                lbg.append(-rate)
                ubg.append(rate)
        w = ca.vertcat(ca.vec(X), ca.vec(U))
        opts: dict[str, Any] = {
            "ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
            "ipopt.tol": config.eps, "ipopt.max_iter": config.max_iter,
            "ipopt.hessian_approximation": "exact" if config.hessian == "gauss-newton" else "limited-memory",
        }
        opts.update({f"ipopt.{k}": v for k, v in config.settings.items()})
        self._solver = ca.nlpsol("nmpc", "ipopt", {"x": w, "p": P, "f": cost, "g": ca.vertcat(*g)}, opts)
        self._lbg, self._ubg = np.concatenate(lbg), np.concatenate(ubg)
        lo, hi = np.asarray(config.lower, dtype=float), np.asarray(config.upper, dtype=float)
        self._lo, self._hi = lo, hi
        self._lbw = np.concatenate([np.full(n * (N + 1), -np.inf), np.tile(lo, N)])
        self._ubw = np.concatenate([np.full(n * (N + 1), np.inf), np.tile(hi, N)])
        self._rate = None if config.rate_limit is None else np.asarray(config.rate_limit, dtype=float) * dt
        self._last: Array | None = None
        self.plan: Array | None = None  # (N, m) inputs of the last solution
        self.states: Array | None = None  # (N + 1, n) its predicted states
        self.stats: dict[str, Any] = {}
        self.solves = 0
        self.failures = 0  # solves IPOPT did not report as converged

    def _guess(self, x0: Array, u_prev: Array) -> Array:
        n, m, N = self.n, self.m, self.config.horizon
        if self._last is None:
            # The first plan: hold the current input, states from rolling the model forward.
            u = np.clip(u_prev, self._lo, self._hi)
            xs = [x0]
            for _ in range(N):
                xs.append(rk4_step(self.plant, xs[-1], u, self.config.step, self.config.substeps)[0])
            return np.concatenate([np.concatenate(xs), np.tile(u, N)])
        X = self._last[:n * (N + 1)].reshape(N + 1, n)
        U = self._last[n * (N + 1):].reshape(N, m)
        X = np.vstack([x0, X[2:], X[-1]])  # shifted by one interval, starting where the vehicle is
        U = np.vstack([U[1:], U[-1]])
        return np.concatenate([X.ravel(), U.ravel()])

    def solve(self, x0: ArrayLike, u_prev: ArrayLike, reference: ArrayLike,
              input_reference: ArrayLike | None = None) -> Array:
        """The first input of the optimal plan from state x0 with u_prev held now."""
        xx = np.asarray(x0, dtype=float)
        up = np.asarray(u_prev, dtype=float)
        r = np.asarray(reference, dtype=float)
        ur = np.zeros(self.m) if input_reference is None else np.asarray(input_reference, dtype=float)
        p = np.concatenate([xx, r, ur, up])
        out = self._solver(x0=self._guess(xx, up), p=p, lbx=self._lbw, ubx=self._ubw, lbg=self._lbg, ubg=self._ubg)
        self.stats = dict(self._solver.stats())
        self.solves += 1
        if not self.stats.get("success", False):
            self.failures += 1
        w = np.asarray(out["x"], dtype=float).ravel()
        if not np.all(np.isfinite(w)):
            raise RuntimeError(f"nmpc: IPOPT returned a non-finite plan ({self.stats.get('return_status')})")
        self._last = w
        n, m, N = self.n, self.m, self.config.horizon
        self.states = w[:n * (N + 1)].reshape(N + 1, n)
        self.plan = w[n * (N + 1):].reshape(N, m)
        first = np.clip(self.plan[0], self._lo, self._hi)  # interior point: within tol of the bounds
        if self._rate is not None:
            first = np.clip(first, up - self._rate, up + self._rate)
        return first

    def reset(self) -> None:
        self._last = None


class NmpcAutopilot:
    """The NMPC as a sampled-data autopilot with the baselines' interface (set_references, reset,
    step, period), as qsscontrol.control.mpc.MpcAutopilot: towards the depth, heading (shortest turn) and
    speed references, the other weighted states to zero; inputs with a zero-width box stay at
    their trim."""

    def __init__(self, plant: Any, config: NmpcConfig, roles: AutopilotRoles = AutopilotRoles(),
                 input_trim: ArrayLike | None = None) -> None:
        self.plant, self.roles, self.config = plant, roles, config
        self.n, self.m = int(plant.n_states), int(plant.n_inputs)
        self.nmpc = Nmpc(plant, config)
        self._trim = np.zeros(self.m) if input_trim is None else np.asarray(input_trim, dtype=float)
        self._refs = (0.0, 0.0, 0.0)
        self._u = self._trim.copy()
        self.updates = 0

    @property
    def period(self) -> float:
        """[s] one update per shooting interval."""
        return float(self.config.step)

    def set_references(self, depth: float, heading: float, speed: float = 0.0) -> None:
        self._refs = (float(depth), float(heading), float(speed))

    def reset(self, x: ArrayLike) -> None:
        self._u = self._trim.copy()
        self.nmpc.reset()
        self.updates = 0

    def reference(self, x: ArrayLike) -> Array:
        """The state reference of a plan from x: depth, speed, heading on x's branch; 0 elsewhere."""
        xx = np.asarray(x, dtype=float)
        depth, heading, speed = self._refs
        r = np.zeros(self.n)
        r[self.roles.depth] = depth
        r[self.roles.surge] = speed
        psi = xx[self.roles.heading]
        r[self.roles.heading] = psi + ((heading - psi + math.pi) % (2 * math.pi) - math.pi)
        return r

    def step(self, t: float, x: ArrayLike, u: ArrayLike | None = None) -> Array:
        xx = np.asarray(x, dtype=float)
        held = self._u if u is None else np.asarray(u, dtype=float)
        self._u = self.nmpc.solve(xx, held, self.reference(xx), input_reference=self._trim)
        self.updates += 1
        return self._u.copy()
