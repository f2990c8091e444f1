"""Linear time-varying MPC: a condensed QP over the input sequence, solved by OSQP with warm start.

Prediction over N steps of length dt from x_0, with one affine model per step (or one for all):
    x_{k+1} = A_k x_k + B_k u_k + c_k,   k = 0..N-1
Cost:
    sum_{k=1..N} (x_k - r_k)^T Q (x_k - r_k) + (x_N - r_N)^T (Q_N - Q) (x_N - r_N)
  + sum_{k=0..N-1} (u_k - u_r)^T R (u_k - u_r) + (u_k - u_{k-1})^T S (u_k - u_{k-1}),  u_{-1} = u_prev
Constraints: lower <= u_k <= upper, |u_k - u_{k-1}| <= rate_limit dt.

`discretise(plant, x, u, dt)` gives the affine model of a plant re-linearised at (x, u) from its
exact Jacobian (zero-order hold: A_d = e^{A dt}, B_d = int_0^dt e^{As} ds B, and the free motion
c = x + int_0^dt e^{As} ds f(x, u) - A_d x - B_d u), so the LTV controller re-linearises at every
update. Needs the optional dependency osqp (`pip install qsscontrol[mpc]`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MpcConfig", "MpcConfigError", "LtvMpc", "discretise"]

Array = NDArray[np.float64]


class MpcConfigError(ValueError):
    """A bad MPC configuration; the message names the field (mpc.<field>)."""


@dataclass(frozen=True)
class MpcConfig:
    horizon: int = 20  # N steps
    step: float = 0.1  # dt [s]
    state_weights: Sequence[float] = ()  # diag Q (n)
    input_weights: Sequence[float] = ()  # diag R (m)
    rate_weights: Sequence[float] | None = None  # diag S (m); None: 0
    terminal_weights: Sequence[float] | None = None  # diag Q_N (n); None: Q
    lower: Sequence[float] = ()  # input box (m)
    upper: Sequence[float] = ()
    rate_limit: Sequence[float] | None = None  # per second (m); None: unlimited
    eps: float = 1e-4  # OSQP eps_abs = eps_rel
    max_iter: int = 4000
    settings: dict[str, Any] = field(default_factory=dict)  # further OSQP settings

    def check(self, n: int, m: int) -> None:
        """MpcConfigError naming the field for: a horizon < 1, dt <= 0, weights of the wrong length,
        negative or non-finite weights, lower > upper, a rate limit <= 0, and a horizon too short
        for an input to cross its box at its rate limit (the plan could not use the whole range)."""
        if not (isinstance(self.horizon, int) and self.horizon >= 1):
            raise MpcConfigError(f"mpc.horizon must be an integer >= 1, got {self.horizon!r}")
        if not (math.isfinite(self.step) and self.step > 0):
            raise MpcConfigError(f"mpc.step must be > 0, got {self.step!r}")
        if not self.eps > 0:
            raise MpcConfigError(f"mpc.eps must be > 0, got {self.eps!r}")
        for name, values, size in (("state_weights", self.state_weights, n), ("input_weights", self.input_weights, m),
                                   ("rate_weights", self.rate_weights, m), ("terminal_weights", self.terminal_weights, n)):
            if values is None:
                continue
            v = np.asarray(values, dtype=float)
            if v.shape != (size,):
                raise MpcConfigError(f"mpc.{name} must have {size} entries, got {v.size}")
            for i, w in enumerate(v):
                if not math.isfinite(w) or w < 0:
                    raise MpcConfigError(f"mpc.{name}[{i}] must be a finite weight >= 0, got {w}")
        lo, hi = np.asarray(self.lower, dtype=float), np.asarray(self.upper, dtype=float)
        for name, v in (("lower", lo), ("upper", hi)):
            if v.shape != (m,) or np.any(np.isnan(v)):
                raise MpcConfigError(f"mpc.{name} must have {m} numbers")
        for i in range(m):
            if lo[i] > hi[i]:
                raise MpcConfigError(f"mpc.lower[{i}] = {lo[i]} exceeds mpc.upper[{i}] = {hi[i]}")
        if self.rate_limit is not None:
            rate = np.asarray(self.rate_limit, dtype=float)
            if rate.shape != (m,):
                raise MpcConfigError(f"mpc.rate_limit must have {m} entries, got {rate.size}")
            span = self.horizon * self.step
            for i, r in enumerate(rate):
                if not r > 0:
                    raise MpcConfigError(f"mpc.rate_limit[{i}] must be > 0 (inf: none), got {r}")
                needed = (hi[i] - lo[i]) / r
                if needed > span * (1 + 1e-12):
                    raise MpcConfigError(
                        f"mpc.horizon: {self.horizon} steps of {self.step} s ({span:g} s) do not fit the rate limit "
                        f"of input {i}: crossing its range [{lo[i]:g}, {hi[i]:g}] at {r:g}/s takes {needed:g} s")


# Padé [6/6] coefficients c_k = (12 - k)! 6! / (12! k! (6 - k)!).
_PADE6 = [math.factorial(12 - k) * math.factorial(6) / (math.factorial(12) * math.factorial(k) * math.factorial(6 - k))
          for k in range(7)]


def expm_small(M: Array) -> Array:
    """e^M for a small dense matrix: Padé [6/6] after scaling to ||M||_1 <= 1/2, then squaring
    (the approximant's relative error there is of order 1e-17). numpy only, on purpose: scipy's expm
    calls its own bundled BLAS, whose threads on a loaded 2-core machine made one 19 x 19 call
    take 12-15 ms (85 us with one thread); numpy's small products stay at a few us."""
    norm = float(np.abs(M).sum(axis=0).max())
    s = max(0, math.ceil(math.log2(norm / 0.5))) if norm > 0.5 else 0
    A = M / 2.0 ** s
    eye = np.eye(M.shape[0])
    A2 = A @ A
    A4 = A2 @ A2
    A6 = A4 @ A2
    c = _PADE6
    U = A @ (c[1] * eye + c[3] * A2 + c[5] * A4)
    V = c[0] * eye + c[2] * A2 + c[4] * A4 + c[6] * A6
    E = np.asarray(np.linalg.solve(V - U, V + U), dtype=np.float64)
    for _ in range(s):
        E = E @ E
    return E


def discretise(plant: Any, x: ArrayLike, u: ArrayLike, dt: float) -> tuple[Array, Array, Array]:
    """(A_d, B_d, c) of x_{k+1} = A_d x_k + B_d u_k + c, exact for the plant linearised at (x, u)."""
    xx, uu = np.asarray(x, dtype=float), np.asarray(u, dtype=float)
    A, B = (np.asarray(M) for M in plant.jacobian(xx, uu))
    f = np.asarray(plant.derivatives(xx, uu), dtype=float)
    n, m = A.shape[0], B.shape[1]
    M = np.zeros((n + m + 1, n + m + 1))
    M[:n, :n], M[:n, n:n + m], M[:n, -1] = A, B, f
    E = expm_small(M * dt)
    Ad, Bd, free = E[:n, :n], E[:n, n:n + m], E[:n, -1]  # free = int_0^dt e^{As} ds f
    return Ad, Bd, xx + free - Ad @ xx - Bd @ uu


class LtvMpc:
    """The condensed QP, set up once (sparsity fixed) and updated at each call."""

    def __init__(self, config: MpcConfig, n_states: int, n_inputs: int) -> None:
        try:
            import osqp
            from scipy import sparse
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("LtvMpc needs osqp and scipy: pip install 'qsscontrol[mpc]'") from exc
        config.check(n_states, n_inputs)
        self.config, self.n, self.m = config, n_states, n_inputs
        N, m = config.horizon, n_inputs
        self._osqp, self._sparse = osqp, sparse
        self._Q = np.diag(np.asarray(config.state_weights, dtype=float))
        self._QN = np.diag(np.asarray(config.terminal_weights if config.terminal_weights is not None
                                      else config.state_weights, dtype=float))
        self._R = np.asarray(config.input_weights, dtype=float)
        self._S = np.zeros(m) if config.rate_weights is None else np.asarray(config.rate_weights, dtype=float)
        self._lo = np.tile(np.asarray(config.lower, dtype=float), N)
        self._hi = np.tile(np.asarray(config.upper, dtype=float), N)
        self._rate = None if config.rate_limit is None else np.asarray(config.rate_limit, dtype=float) * config.step
        # Constraint rows: the box on U, then the differences D U (first row relative to u_prev).
        D = np.eye(N * m) - np.eye(N * m, k=-m)
        self._D = D
        rows = [np.eye(N * m)] + ([D] if self._rate is not None else [])
        self._Aineq = sparse.csc_matrix(np.vstack(rows))
        # The upper triangle in CSC order (column by column, rows 0..j): P's values are then
        # H[rows, cols] as they stand, with no sparse matrix built per update.
        lower_rows, lower_cols = np.tril_indices(N * m)
        self._upper = (lower_cols, lower_rows)
        self._solver: Any = None
        self._last: Array | None = None
        self.plan: Array | None = None  # the last solution, (N, m)
        self.info: Any = None

    def _prediction(self, x0: Array, A: Sequence[Array], B: Sequence[Array], c: Sequence[Array]) -> tuple[Array, Array]:
        """X = F + G U with X = [x_1; ...; x_N]."""
        n, m, N = self.n, self.m, self.config.horizon
        F, G = np.zeros(N * n), np.zeros((N * n, N * m))
        x = x0
        for k in range(N):
            x = A[k] @ x + c[k]
            F[k * n:(k + 1) * n] = x
            if k > 0:
                G[k * n:(k + 1) * n, :k * m] = A[k] @ G[(k - 1) * n:k * n, :k * m]
            G[k * n:(k + 1) * n, k * m:(k + 1) * m] = B[k]
        return F, G

    def solve(self, x0: ArrayLike, u_prev: ArrayLike, A: Array | Sequence[Array], B: Array | Sequence[Array],
              c: ArrayLike | Sequence[ArrayLike] | None = None, reference: ArrayLike | None = None,
              input_reference: ArrayLike | None = None) -> Array:
        """The first input of the optimal plan. A, B, c: one model or N; reference: (n,) or (N, n)."""
        n, m, N = self.n, self.m, self.config.horizon
        x0 = np.asarray(x0, dtype=float)
        up = np.asarray(u_prev, dtype=float)
        A_array, B_array = np.asarray(A, dtype=float), np.asarray(B, dtype=float)
        # One model for every step, or one per step (the rows of a stacked array).
        As: list[Array] = [A_array] * N if A_array.ndim == 2 else [np.asarray(a) for a in A_array]
        Bs: list[Array] = [B_array] * N if B_array.ndim == 2 else [np.asarray(b) for b in B_array]
        c_array = np.zeros(n) if c is None else np.asarray(c, dtype=float)
        cs: list[Array] = [c_array] * N if c_array.ndim == 1 else [np.asarray(ci) for ci in c_array]
        if len(As) != N or len(Bs) != N or len(cs) != N:
            raise ValueError(f"mpc: give one model or {N} (one per step)")
        r = np.zeros((N, n)) if reference is None else np.broadcast_to(np.asarray(reference, dtype=float), (N, n))
        ur = np.zeros(m) if input_reference is None else np.asarray(input_reference, dtype=float)
        F, G = self._prediction(x0, As, Bs, cs)
        # Diagonal weights as vectors: no dense N n x N n products.
        qbar = np.tile(np.diag(self._Q), N)
        qbar[-n:] = np.diag(self._QN)
        e0 = F - r.reshape(-1)
        rbar = np.tile(self._R, N)
        sbar = np.tile(self._S, N)
        d0 = np.zeros(N * m)
        d0[:m] = up  # D U - d0 are the input changes
        D = self._D
        H = G.T @ (qbar[:, None] * G) + np.diag(rbar) + D.T @ (sbar[:, None] * D)
        g = G.T @ (qbar * e0) - rbar * np.tile(ur, N) - D.T @ (sbar * d0)
        H = 0.5 * (H + H.T)
        l, u = [self._lo], [self._hi]
        if self._rate is not None:
            rate = np.tile(self._rate, N)
            l.append(d0 - rate)
            u.append(d0 + rate)
        lo, hi = np.concatenate(l), np.concatenate(u)
        # Every upper-triangular entry is stored (zeros too), so the pattern never changes and
        # OSQP's update takes the values in the same order each time.
        rows, cols = self._upper
        Px = 2.0 * H[rows, cols]
        if self._solver is None:
            self._solver = self._osqp.OSQP()
            settings = {"eps_abs": self.config.eps, "eps_rel": self.config.eps, "max_iter": self.config.max_iter,
                        "verbose": False, "warm_starting": True, "polishing": False}
            settings.update(self.config.settings)
            P = self._sparse.csc_matrix((Px, (rows, cols)), shape=H.shape)
            if not np.array_equal(P.data, Px):  # pragma: no cover - the order above is CSC's
                raise AssertionError("mpc: P's values are not in CSC order")
            self._solver.setup(P=P, q=2.0 * g, A=self._Aineq, l=lo, u=hi, **settings)
        else:
            self._solver.update(Px=Px, q=2.0 * g, l=lo, u=hi)
            if self._last is not None:  # the previous plan, shifted one step
                self._solver.warm_start(x=np.concatenate([self._last[m:], self._last[-m:]]))
        res = self._solver.solve(raise_error=False)  # status checked below
        self.info = res.info
        if res.x is None or res.info.status_val not in (1, 2):  # solved, solved inaccurate
            raise RuntimeError(f"mpc: OSQP did not solve the QP ({res.info.status})")
        self._last = np.asarray(res.x, dtype=float)
        self.plan = self._last.reshape(N, m)
        # ADMM meets the constraints only to eps (0.014 rad over the box seen at eps 1e-4): the
        # command itself is kept inside them.
        first = np.clip(self.plan[0], self._lo[:m], self._hi[:m])
        if self._rate is not None:
            first = np.clip(first, up - self._rate, up + self._rate)
        return first


@dataclass(frozen=True)
class AutopilotRoles:
    """Where the MPC autopilot finds depth, heading and surge in the state vector."""

    surge: int = 0
    depth: int = 8
    heading: int = 11
    thrust: int | None = None  # the input whose trim follows the speed (set_speed_feedforward)


class MpcAutopilot:
    """LTV MPC as a sampled-data autopilot with the baselines' interface (set_references, reset,
    step): at every update the plant is re-linearised at the current state and the input held
    since the last update (`discretise`), and the QP plans `config.horizon` steps of
    `config.step` towards the depth, heading (shortest turn) and speed references. Inputs not in
    `driven` are held at their trim values and excluded by a zero-width box."""

    def __init__(self, plant: Any, config: MpcConfig, roles: AutopilotRoles = AutopilotRoles(),
                 input_trim: ArrayLike | None = None) -> None:
        self.plant, self.roles = plant, roles
        self.n, self.m = int(plant.n_states), int(plant.n_inputs)
        self.mpc = LtvMpc(config, self.n, self.m)
        self.config = config
        self._trim = np.zeros(self.m) if input_trim is None else np.array(input_trim, dtype=float)  # own copy
        self._refs = (0.0, 0.0, 0.0)
        self._u = self._trim.copy()
        self.updates = 0

    def set_references(self, depth: float, heading: float, speed: float = 0.0) -> None:
        self._refs = (float(depth), float(heading), float(speed))

    def set_speed_feedforward(self, value: float) -> None:
        """The thrust input's trim for the speed reference (its input reference in the cost)."""
        if self.roles.thrust is not None:
            self._trim[self.roles.thrust] = float(value)

    def reset(self, x: ArrayLike) -> None:
        self._u = self._trim.copy()
        self.updates = 0

    def step(self, t: float, x: ArrayLike, u: ArrayLike | None = None) -> Array:
        xx = np.asarray(x, dtype=float)
        held = self._u if u is None else np.asarray(u, dtype=float)
        Ad, Bd, c = discretise(self.plant, xx, held, self.config.step)
        depth, heading, speed = self._refs
        r = xx.copy()  # unweighted states: their own value (no cost whatever the weight)
        r[self.roles.depth] = depth
        r[self.roles.surge] = speed
        psi = xx[self.roles.heading]
        r[self.roles.heading] = psi + ((heading - psi + math.pi) % (2 * math.pi) - math.pi)
        for k in range(self.n):
            if k not in (self.roles.depth, self.roles.surge, self.roles.heading):
                r[k] = 0.0  # rates, sway, heave, roll and pitch regulated to zero where weighted
        self._u = self.mpc.solve(xx, held, Ad, Bd, c, reference=r, input_reference=self._trim)
        self.updates += 1
        return self._u.copy()
