"""The nonlinear MPC (qsscontrol.nmpc, optional: casadi): the RK4 interval's Jacobian against
central differences, configuration errors, the ImportError without casadi, the first move at a
trim point against the linear MPC's (qsscontrol.mpc, re-linearised there: for a small step the
two problems coincide to first order), and a short manoeuvre in the RK4 sampled loop of the
tuning scripts, where every solve converges and the loop follows the linear MPC's."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from qsscontrol.control.nmpc import Nmpc, NmpcConfig, NmpcConfigError, rk4_step

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts" / "tuning"))
import baseline_common as common  # noqa: E402

CASADI_MISSING = "casadi is not installed (pip install 'qsscontrol[nmpc]')"
OSQP_MISSING = "osqp is not installed (pip install 'qsscontrol[mpc]'): the linear MPC to compare with"

# The weights of scripts/tuning/mpc_design.py (10 steps of 0.2 s; surge 10, depth 0.2, heading
# 2, pitch and yaw rates 1; planes 1, n 1e-6), written out so that this file needs no osqp.
WEIGHTS = {"u": 10.0, "z": 0.2, "psi": 2.0, "q": 1.0, "r": 1.0}


def config_kwargs(v: common.Vehicle, u_trim: np.ndarray, n_span: float = 300.0) -> dict:
    Q = np.zeros(12)
    for name, w in WEIGHTS.items():
        Q[common.STATE[name]] = w
    m = v.n_inputs
    R, lo, hi = np.zeros(m), np.zeros(m), np.zeros(m)  # undriven inputs pinned at 0
    for i in (v.rudder, v.stern):
        R[i], lo[i], hi[i] = 1.0, -v.plane_limit, v.plane_limit
    R[v.propeller] = 1e-6
    lo[v.propeller], hi[v.propeller] = u_trim[v.propeller] - n_span, u_trim[v.propeller] + n_span
    return {"horizon": 10, "step": 0.2, "state_weights": Q.tolist(), "input_weights": R.tolist(),
            "lower": lo.tolist(), "upper": hi.tolist()}


@pytest.mark.parametrize("name", ["npsauv", "remus100"])
def test_the_interval_jacobian_is_the_rk4_maps(name: str) -> None:
    v = common.vehicle(name)
    x, u = common.trim(v, 1.5)
    x[[1, 2, 3, 4, 5, 9, 10]] = [0.02, 0.05, 0.01, 0.01, -0.02, 0.03, 0.1]  # off trim in every coupling
    u[v.rudder], u[v.stern] = 0.05, -0.08
    _, D = rk4_step(v.plant, x, u, 0.2, 2, jacobian=True)
    z = np.concatenate([x, u])
    fd = np.zeros_like(D)
    for j in range(z.size):
        h = 1e-6 * max(1.0, abs(z[j]))
        zp, zm = z.copy(), z.copy()
        zp[j] += h
        zm[j] -= h
        fd[:, j] = (rk4_step(v.plant, zp[:12], zp[12:], 0.2, 2)[0] - rk4_step(v.plant, zm[:12], zm[12:], 0.2, 2)[0]) / (2 * h)
    assert np.abs(D - fd).max() <= 1e-7 * np.abs(D).max()
    # And the step itself is two RK4 steps of 0.1 s (baseline_common.rk4, the loop's integrator).
    x_next, _ = rk4_step(v.plant, x, u, 0.2, 2)
    assert np.array_equal(x_next, common.rk4(v.plant, common.rk4(v.plant, x, u, 0.1), u, 0.1))


def test_config_errors_name_the_field() -> None:
    v = common.vehicle("npsauv")
    kw = config_kwargs(v, common.trim(v)[1])
    with pytest.raises(NmpcConfigError, match=r"nmpc\.substeps must be an integer >= 1"):
        NmpcConfig(**kw, substeps=0).check(12, 6)
    with pytest.raises(NmpcConfigError, match=r"nmpc\.hessian must be"):
        NmpcConfig(**kw, hessian="bfgs").check(12, 6)
    with pytest.raises(NmpcConfigError, match=r"nmpc\.horizon must be an integer >= 1"):
        NmpcConfig(**{**kw, "horizon": 0}).check(12, 6)
    with pytest.raises(NmpcConfigError, match=r"nmpc\.input_weights\[1\] must be a finite weight >= 0"):
        NmpcConfig(**{**kw, "input_weights": [1.0, -1.0, 0, 0, 0, 0]}).check(12, 6)
    # A horizon too short for the rudder to cross its box at 0.2 rad/s (3.5 s against 2 s).
    with pytest.raises(NmpcConfigError, match=r"nmpc\.horizon: 10 steps of 0\.2 s"):
        NmpcConfig(**kw, rate_limit=[0.2, 0.4, 1, 1, 1, 1e3]).check(12, 6)


def test_without_casadi_the_error_names_the_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "casadi", None)  # import casadi raises ImportError
    v = common.vehicle("npsauv")
    with pytest.raises(ImportError, match=r"pip install 'qsscontrol\[nmpc\]'"):
        Nmpc(v.plant, NmpcConfig(**config_kwargs(v, common.trim(v)[1])))


def _first_moves(name: str, scale: float) -> tuple[np.ndarray, np.ndarray, list[int]]:
    pytest.importorskip("casadi", reason=CASADI_MISSING)
    pytest.importorskip("osqp", reason=OSQP_MISSING)
    from qsscontrol.control.mpc import MpcAutopilot, MpcConfig
    from qsscontrol.control.nmpc import NmpcAutopilot

    v = common.vehicle(name)
    x0, u0 = common.trim(v, 1.5)
    kw = config_kwargs(v, u0)
    refs = (10.0 + 0.2 * scale, 0.02 * scale, 1.5)
    linear = MpcAutopilot(v.plant, MpcConfig(**kw, eps=1e-12, max_iter=400000), input_trim=u0)
    nonlinear = NmpcAutopilot(v.plant, NmpcConfig(**kw, eps=1e-12), input_trim=u0)
    moves = []
    for law in (linear, nonlinear):
        law.reset(x0)
        law.set_references(*refs)
        moves.append(law.step(0.0, x0, u0) - u0)
    assert nonlinear.nmpc.stats["success"], nonlinear.nmpc.stats["return_status"]
    return moves[0], moves[1], [v.rudder, v.stern, v.propeller]


def test_first_move_at_trim_agrees_with_the_linear_mpc() -> None:
    # At trim the linear MPC's model is the exact linearisation there; for a step of 0.02 m in
    # depth and 0.002 rad in heading the NMPC's first plane moves agree to 5e-5 of the move.
    linear, nonlinear, idx = _first_moves("npsauv", 0.1)
    planes = idx[:2]
    assert np.all(np.abs(linear[planes]) > 1e-4)  # both planes move
    assert np.abs(nonlinear[planes] - linear[planes]).max() <= 5e-5 * np.abs(linear[planes]).max()
    # n weighs 1e-6 per rpm^2: its move of 0.0012 rpm is set by small terms, and agrees to 5 %.
    assert nonlinear[idx[2]] == pytest.approx(linear[idx[2]], rel=0.05)


def test_the_difference_is_second_order_in_the_step() -> None:
    # Ten times the step: ten times the relative difference (the model's nonlinearity, not a
    # mismatch of the two problems, which would stay).
    small_l, small_n, idx = _first_moves("npsauv", 0.1)
    large_l, large_n, _ = _first_moves("npsauv", 1.0)
    for i in idx:
        ratio = (abs(large_n[i] - large_l[i]) / abs(large_l[i])) / (abs(small_n[i] - small_l[i]) / abs(small_l[i]))
        assert 5.0 < ratio < 20.0, (i, ratio)


def test_short_manoeuvre_in_the_sampled_loop() -> None:
    # NPS AUV II at 1.5 m/s: depth +2 m and heading 0.2 rad at t = 0, 20 s, planned every 0.2 s in
    # the 20 Hz RK4 loop (held in between), planes rate-limited to 0.4 rad/s and n boxed to trim
    # +-1 rpm, so that the 2 s horizon can cross every box at its rate (the config's rule).
    pytest.importorskip("casadi", reason=CASADI_MISSING)
    pytest.importorskip("osqp", reason=OSQP_MISSING)
    import mpc_design

    from qsscontrol.control.mpc import MpcAutopilot, MpcConfig
    from qsscontrol.control.nmpc import NmpcAutopilot

    v = dataclasses.replace(common.vehicle("npsauv"), rudder_rate=0.4)
    x0, u0 = common.trim(v, 1.5)
    kw = config_kwargs(v, u0, n_span=1.0)
    rate = np.full(v.n_inputs, 1e3)
    rate[v.rudder], rate[v.stern], rate[v.propeller] = v.rudder_rate, v.stern_rate, v.propeller_rate
    manoeuvre = common.Manoeuvre(depth_step=2.0, heading=0.2, t_end=20.0)
    law = NmpcAutopilot(v.plant, NmpcConfig(**kw, rate_limit=rate.tolist()), input_trim=u0)
    assert law.period == 0.2
    run = common.simulate(v, mpc_design.EveryNth(law, 4), manoeuvre)
    assert law.nmpc.solves == 101 and law.nmpc.failures == 0  # every solve converged
    z, psi = run.x[:, common.STATE["z"]], run.x[:, common.STATE["psi"]]
    late = run.t >= 5.0
    assert np.all(np.diff(z[late]) > 0) and z.max() < 12.0  # diving towards 12 m, no overshoot yet
    assert np.all(np.diff(np.abs(psi[late] - 0.2)) < 0) and abs(psi[-1] - 0.2) < 0.04
    lo, hi = np.asarray(kw["lower"]), np.asarray(kw["upper"])
    assert np.all(run.u >= lo - 1e-9) and np.all(run.u <= hi + 1e-9)
    # The linear MPC, re-linearised at every update, flies nearly the same loop.
    linear = MpcAutopilot(v.plant, MpcConfig(**kw, rate_limit=rate.tolist(), eps=1e-6), input_trim=u0)
    ref = common.simulate(v, mpc_design.EveryNth(linear, 4), manoeuvre)
    assert np.abs(ref.x[:, common.STATE["z"]] - z).max() < 0.01 * 2.0
    assert np.abs(ref.x[:, common.STATE["psi"]] - psi).max() < 0.01 * 0.2
