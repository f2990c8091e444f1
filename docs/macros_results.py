"""The figures that the result pages quote in their sentences, computed while the site is built.

`docs/macros.py` loads this module and calls `define_env`. A page that sets `render_macros: true`
writes `{{ result("group.field", ".2f") }}`: the group is a computation below (a run, a set of
runs, a model evaluation), done once per build, and the field one of the figures it returns,
formatted with the given format spec. Tables come from the `*_table` macros. Where a sentence
draws a conclusion from the figures (one rule rolls less than another, every case holds), the
computation checks it with `claim`, so that the strict build fails on the day the code stops
supporting the sentence instead of the page going on saying it.

Inputs of the runs (scenario settings, model parameters) come from the shipped scenario files,
the package's presets and the test modules that define a test's runs, so that a page and its
test measure the same run.
"""

from __future__ import annotations

import functools
import math
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np

import qsscontrol as qc
from qsscontrol import _core
from qsscontrol.results import analysis

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
ENVELOPE = ROOT / "scenarios" / "envelope"

GROUPS: dict[str, Callable[[], dict[str, Any]]] = {}


def group(fn: Callable[[], dict[str, Any]]) -> Callable[[], dict[str, Any]]:
    """Registers a computation under its function name; its figures are cached for the build."""
    cached = functools.cache(fn)
    GROUPS[fn.__name__] = cached
    return cached


def claim(holds: Any, sentence: str) -> None:
    """Fails the build when a page's sentence is no longer true of the figures it rests on."""
    if not holds:
        raise AssertionError(f"the documentation says {sentence!r}, which the code no longer supports")


def result(key: str, spec: str = "") -> str:
    """One figure of a group, `{{ result("paper_gamma.series_20", ".1f") }}`."""
    name, _, field = key.partition(".")
    figures = GROUPS[name]()
    if field not in figures:
        raise KeyError(f"{name} has no figure {field!r}; it has {sorted(figures)}")
    return format(figures[field], spec)


def _span(values: Iterable[float], spec: str, unit: str = "") -> str:
    """'a-b unit' for the smallest and largest of some figures ('a unit' when they agree)."""
    low, high = format(min(values), spec), format(max(values), spec)
    text = low if low == high else f"{low}-{high}"
    return f"{text} {unit}".strip()


def _test_module(name: str) -> Any:
    """A module of tests/ whose runs a page quotes (the page and the test then measure one run)."""
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        return __import__(name)
    finally:
        sys.path.remove(str(ROOT / "tests"))


def _tuning_module(name: str) -> Any:
    """A module of scripts/tuning/ (the baselines' designs and their RK4 loop)."""
    folder = str(ROOT / "scripts" / "tuning")
    if folder not in sys.path:
        sys.path.insert(0, folder)
    return __import__(name)


def _sci(value: float) -> str:
    """1e-3 rather than 0.001: how the pages write a quantum."""
    return f"{value:.0e}".replace("e-0", "e-")


def _wrap(angle: Any) -> Any:
    return np.angle(np.exp(1j * np.asarray(angle)))


# ------------------------------------------------------------------------------ the paper's manoeuvre

def _paper(t_end: float = 300.0, rule: str = "default", policy: str | None = None, **changes: Any) -> qc.Scenario:
    """The paper's preset; rule "paper" is eqs. 15-17 as written (bang-bang, E at x_bar)."""
    s = qc.paper_scenario()
    s.t_end = t_end
    if rule == "paper":
        s.controller.boundary_layer, s.controller.gradient = 0.0, "current"
    if policy is not None:
        s.horizon.policy = policy
    for path, value in changes.items():
        owner, _, attr = path.rpartition("__")
        setattr(getattr(s, owner) if owner else s, attr, value)
    return s


@functools.cache
def _run(t_end: float = 300.0, rule: str = "default", policy: str | None = None, **changes: Any) -> qc.RunResult:
    return qc.run(_paper(t_end, rule, policy, **changes))


def _depth_reference(r: qc.RunResult) -> float:
    return float(r.scenario.objective("depth").reference("z"))


def _degrees_max(r: qc.RunResult, state: str, late: float = 0.0) -> float:
    return float(np.degrees(np.abs(r.state(state)[r.t >= late]).max()))


STERN, Z, Q = 1, 8, 4  # the NPS AUV's stern plane input, its depth and pitch-rate states


def _stern_gamma(u: float, tau: float, terms: int | None = None) -> float:
    A, B = _core.NpsAuv().jacobian(*analysis.trim_point(u))
    return float(analysis.gamma(A, B, tau, terms)[Z, STERN])


def _sign_change(u: float, lo: float = 0.05, hi: float = 10.0) -> float:
    """The horizon at which Gamma[z, delta_s] at trim takes its long-run (diving) sign."""
    sign = math.copysign(1.0, _stern_gamma(u, hi))
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if math.copysign(1.0, _stern_gamma(u, mid)) == sign else (mid, hi)
    return 0.5 * (lo + hi)


@group
def paper_gamma() -> dict[str, Any]:
    s = qc.paper_scenario()
    out: dict[str, Any] = {}
    for tau in (20, 30):
        out[f"series_{tau}"], out[f"exact_{tau}"] = _stern_gamma(1.1, tau, 12), _stern_gamma(1.1, tau)
        claim(abs(out[f"series_{tau}"]) > 3 * abs(out[f"exact_{tau}"]), "the 12-term series is far off at 20 and 30 s")
    for u in (0.5, 0.9, 1.1, 1.5):
        out[f"sign_{round(u * 10):02d}"] = _sign_change(u)
    # The speed below which a fixed horizon T has the wrong sign: the crossing falls with speed.
    length = s.horizon.length
    lo, hi = 0.5, 1.5
    claim(_sign_change(lo) > length > _sign_change(hi), "a fixed T has the wrong sign at slow speeds only")
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _sign_change(mid) > length else (lo, mid)
    out["wrong_sign_below"] = 0.5 * (lo + hi)
    # Where the response has moved as far the right way as it first went the wrong way.
    taus = np.arange(0.01, 6.0, 0.01)
    ratios = {}
    for u in (0.5, 0.9, 1.1, 1.5, 1.8):
        A, B = _core.NpsAuv().jacobian(*analysis.trim_point(u))
        g = np.array([analysis.gamma(A, B, float(t))[Z, STERN] for t in taus])
        recovered = float(taus[np.argmax(g >= -g.min())])
        ratios[u] = recovered / _sign_change(u)
        if u == 1.1:
            out["recovered_11"] = recovered
    out["recovery_ratios"] = _span(ratios.values(), ".2f")
    claim(all(abs(r - 1.125) < 0.03 for r in ratios.values()), "the factor 1.125 is where the response recovers")
    out["length"], out["cap"] = length, s.horizon.max_length
    out["grid_top"] = length * 2 ** math.floor(math.log2(s.horizon.max_length / length))
    # The stern plane's horizon over the paper's run: the depth objective's (the bow planes keep T).
    raw = _core.run_scenario(s.to_core())
    depth = [o.name for o in s.objectives].index("depth")
    tau = np.asarray(raw["objective_horizons"])[1:, depth]
    out["stern_tau_low"], out["stern_tau_high"] = float(tau.min()), float(tau.max())
    for name in ("speed", "heading"):
        k = [o.name for o in s.objectives].index(name)
        claim(np.allclose(np.asarray(raw["objective_horizons"])[1:, k], length), f"the {name} objective keeps T")
    return out


def _slow_start_series_run() -> qc.RunResult:
    s = qc.Scenario.from_toml(ENVELOPE / "slow_dive_turn.toml")
    s.horizon.policy, s.controller.series_terms = "at_least", 12
    s.controller.boundary_layer, s.controller.gradient = 0.0, "current"
    return qc.run(s)


@group
def paper_slow_climb() -> dict[str, Any]:
    r = _slow_start_series_run()
    return {"start_speed": float(r.state("u")[0]), "min_z": float(r.state("z").min())}


QUANTUM_FLOORS = (1.0, 0.5, 0.3, 0.2)  # times 1e-3 x the state scales


@group
def paper_quantum() -> dict[str, Any]:
    s = qc.paper_scenario()
    scales = np.asarray(qc.NpsAuv.state_scales())
    preset_factor = 0.3
    claim(np.allclose(s.dq_min, preset_factor * s.quantum.dq_rel * scales), "dq_min is 0.3 dq_rel x the state scales")
    out: dict[str, Any] = {"dq_rel": s.quantum.dq_rel}
    for k in QUANTUM_FLOORS:
        scenario = _paper(rule="paper", policy="at_least")
        scenario.dq_min = scenario.dq_min * (k / preset_factor)
        out[f"rate_{round(k * 10):02d}"] = qc.run(scenario).stats["mean_update_rate_hz"]
    rates = [out[f"rate_{round(k * 10):02d}"] for k in QUANTUM_FLOORS]
    claim(all(a < b for a, b in zip(rates, rates[1:])), "a finer floor gives a higher update rate")
    out["paper_rate"] = qc.PAPER_STATS["mean_update_rate_hz"]
    return out


def _envelope_cases() -> list[str]:
    return sorted(p.stem for p in ENVELOPE.glob("*.toml"))


@functools.cache
def _envelope_run(case: str, variant: str = "default") -> tuple[qc.RunResult, Any]:
    """A case of scenarios/envelope/ flown with the defaults or a variant, and test_envelope's verdict."""
    envelope = _test_module("test_envelope")
    s = qc.Scenario.from_toml(ENVELOPE / f"{case}.toml")
    if variant == "no_guard":
        s.controller.envelope_guard = False
    elif variant == "paper":  # eqs. 15-17 with the adaptive horizon
        s.controller.boundary_layer, s.controller.gradient = 0.0, "current"
    elif variant == "paper_series":  # eqs. 15-17, the 12-term series, at_least T
        s.controller.boundary_layer, s.controller.gradient = 0.0, "current"
        s.horizon.policy, s.controller.series_terms = "at_least", 12
    r = qc.run(s)
    z_ref = r.references[-1, r.reference_labels.index("depth.z")]
    psi_ref = r.references[-1, r.reference_labels.index("heading.psi")]
    last = r.t >= r.t[-1] - envelope.HOLD
    outcome = envelope.Outcome(
        depth_error=float(np.abs(r.state("z")[last] - z_ref).max()),
        heading_error=float(np.abs(envelope.wrapped(r.state("psi")[last] - psi_ref)).max()),
        shallowest=float(r.state("z").min()),
        pitch=float(np.abs(r.state("theta")).max()),
        roll=float(np.abs(r.state("phi")).max()),
    )
    return r, outcome


def _same_run(a: qc.RunResult, b: qc.RunResult) -> bool:
    return (a.stats["control_calculations"] == b.stats["control_calculations"]
            and a.x.shape == b.x.shape and bool(np.array_equal(a.x, b.x)))


@group
def paper_guard() -> dict[str, Any]:
    cases = _envelope_cases()
    untouched = [c for c in cases if _same_run(_envelope_run(c)[0], _envelope_run(c, "no_guard")[0])]
    out: dict[str, Any] = {"cases": len(cases), "untouched": len(untouched)}
    claim(_same_run(_run(), _run(controller__envelope_guard=False)), "the guard never fires in the paper's run")
    claim(_same_run(_run(3600.0), _run(3600.0, controller__envelope_guard=False)),
          "the guard never fires in the hour-long run")
    for case in ("speed_1.5", "speed_1.8"):
        key = case.replace("speed_", "").replace(".", "")
        with_guard, without = _envelope_run(case)[1], _envelope_run(case, "no_guard")[1]
        out[f"pitch_{key}"], out[f"pitch_{key}_off"] = np.degrees(with_guard.pitch), np.degrees(without.pitch)
        out[f"roll_{key}"], out[f"roll_{key}_off"] = np.degrees(with_guard.roll), np.degrees(without.roll)
    envelope = _test_module("test_envelope")
    out["guard_off_fails"] = sum(1 for c in cases if _envelope_run(c, "no_guard")[1].failed())
    claim(out["pitch_18"] <= np.degrees(envelope.MAX_PITCH) < out["pitch_18_off"], "the guard holds the pitch at 40 deg")
    return out


@group
def paper_rates() -> dict[str, Any]:
    default, default_al = _run(), _run(policy="at_least")
    paper, paper_al = _run(rule="paper"), _run(rule="paper", policy="at_least")
    out = {"calculations": default.stats["control_calculations"],
           "calculations_paper_al": paper_al.stats["control_calculations"],
           "rate_default": default.stats["mean_update_rate_hz"], "rate_default_al": default_al.stats["mean_update_rate_hz"],
           "rate_paper": paper.stats["mean_update_rate_hz"], "rate_paper_al": paper_al.stats["mean_update_rate_hz"]}
    claim(max(out["rate_default"], out["rate_default_al"]) < min(out["rate_paper"], out["rate_paper_al"]),
          "the boundary layer's slopes cross fewer quanta than bang-bang")
    return out


@group
def paper_run() -> dict[str, Any]:
    r = _run()
    s = r.scenario
    n = r.input_names.index("n")
    ramp = float((s.u_f[n] - s.u0[n]) / s.rate_limit[n])  # from the start's trim to the 1.5 m/s trim
    claim(np.abs(r.input("delta_b")).max() == 0.0, "the top-bottom bow plane never moves")
    out = {"u_end": float(r.state("u")[-1]), "t_end": s.t_end, "ramp": ramp,
           "n_rate": float(s.rate_limit[n])}
    scenario = _paper()  # tests/test_steady_state.py's: the stern plane stuck, the bow planes given the depth
    scenario.faults = [qc.InputFault(time=100.0, input="delta_s", value=0.0)]
    scenario.reallocations = [qc.Reallocation(time=100.0, objective="depth", actuators=["delta_bs", "delta_bp"])]
    rs = qc.run(scenario)
    error = np.abs(rs.state("z") - _depth_reference(rs))
    out["stuck_time"] = 100.0
    out["stuck_last_100"] = float(error[rs.t >= rs.t[-1] - 100.0].max())
    out["stuck_end"] = float(error[-1])
    return out


@group
def paper_roll() -> dict[str, Any]:
    s = _paper(sample_period=0.02)
    r = qc.run(s)
    phi, theta, p, q, rr = (r.state(k) for k in ("phi", "theta", "p", "q", "r"))
    peak = int(np.argmax(np.abs(phi)))
    turn = (q * np.sin(phi) + rr * np.cos(phi)) * np.tan(theta)

    def integral(y: Any) -> float:
        return float(np.degrees(np.sum(0.5 * (y[1:peak + 1] + y[:peak]) * np.diff(r.t[:peak + 1]))))

    out: dict[str, Any] = {"default": _degrees_max(_run(), "phi"), "peak_t": float(r.t[peak]),
                           "peak_r": float(rr[peak]), "peak_theta": float(np.degrees(theta[peak])),
                           "turn": integral(turn), "p": integral(p)}
    at_least = [_degrees_max(_run(policy="at_least"), "phi"), _degrees_max(_run(rule="paper", policy="at_least"), "phi")]
    out["at_least"] = _span(at_least, ".2f", "deg")
    out["paper_al"] = _degrees_max(_run(rule="paper", policy="at_least"), "phi")
    pa = _run(rule="paper", policy="at_least", sample_period=0.02)
    k = int(np.argmax(np.abs(pa.state("phi"))))
    out["paper_al_pitch"], out["paper_al_pitch_t"] = float(np.degrees(pa.state("theta")[k])), float(pa.t[k])

    def dive_stern(run: qc.RunResult) -> float:  # the stern plane in the dive and turn, 10-30 s
        return float(np.degrees(np.abs(run.input("delta_s")[(run.t >= 10.0) & (run.t <= 30.0)]).max()))

    out["stern_paper_al"], out["stern_default"] = dive_stern(pa), dive_stern(r)
    claim(out["stern_paper_al"] < 0.5 * out["stern_default"], "with at_least the stern plane eases off in the dive")
    out["fixed_24"] = _degrees_max(_run(policy="fixed", horizon__length=2.4), "phi")
    out["fixed_30"] = _degrees_max(_run(policy="fixed", horizon__length=3.0), "phi")
    layers = [_degrees_max(_run(controller__boundary_layer=b), "phi") for b in BOUNDARY_LAYERS]
    out["layers"] = _span(layers, ".2f", "deg")
    out["layer_low"], out["layer_high"] = BOUNDARY_LAYERS[0], BOUNDARY_LAYERS[-1]
    bound = 2.1
    claim(max(at_least) < bound < min([out["default"], out["fixed_24"], out["fixed_30"], *layers]),
          "the at_least runs roll less than 2.1 deg, any horizon with the long-run sign more")
    claim(abs(out["turn"] + out["p"] + out["default"]) < 0.2 or abs(out["turn"] + out["p"] - out["default"]) < 0.2,
          "the roll is the turn's kinematic roll and the righting roll rate")
    return out


BOUNDARY_LAYERS = (0.05, 0.1, 0.2, 0.5, 1.0)


# ------------------------------------------------------------------------------ steady state

SETTLED, HOUR = 600.0, 3600.0
PLANES = ("delta_r", "delta_s", "delta_bs", "delta_bp")  # delta_b never moves (it only adds drag)


def _hour(rule: str = "default", policy: str | None = None, fine: bool = True, **changes: Any) -> qc.RunResult:
    """The paper's run over the hour; fine samples (0.02 s), so that the sampled travel misses no reversal."""
    return _run(HOUR, rule, policy, **({"sample_period": 0.02} if fine else {}), **changes)


def _settled(r: qc.RunResult, start: float = SETTLED) -> dict[str, Any]:
    late = r.t >= start
    planes = {name: r.input(name)[late] for name in PLANES}
    span = r.t[-1] - r.t[late][0]
    return {
        "depth": float(np.abs(r.state("z")[late] - _depth_reference(r)).max()),
        "heading": float(np.abs(_wrap(r.state("psi")[late] - r.scenario.objective("heading").reference("psi"))).max()),
        "deviation": {k: float(np.degrees(np.abs(u - u.mean()).max())) for k, u in planes.items()},
        "travel": {k: float(np.degrees(np.sum(np.abs(np.diff(u))) / span)) for k, u in planes.items()},
    }


@group
def steady_cycle() -> dict[str, Any]:
    """The paper's rule with at_least T over the hour: the limit cycle."""
    r = _hour("paper", "at_least", fine=False)
    z_error = r.state("z") - _depth_reference(r)
    windows = [np.abs(z_error[(r.t >= a) & (r.t < a + 300.0)]).max() for a in np.arange(300.0, HOUR, 300.0)]
    finer = _paper(HOUR, "paper", "at_least")
    finer.quantum.dq_rel *= 0.1
    finer.dq_min = finer.dq_min * 0.1
    rf = qc.run(finer)
    late = z_error[r.t >= SETTLED]
    spectrum = np.abs(np.fft.rfft(late - late.mean()))[1:]
    frequency = np.fft.rfftfreq(len(late), r.scenario.sample_period)[1:]
    out: dict[str, Any] = {
        "windows": _span(windows, ".2f", "m"),
        "finer": float(np.abs(rf.state("z")[rf.t >= 300.0] - _depth_reference(rf)).max()),
        "period": float(1.0 / frequency[np.argmax(spectrum)]),
        "pitch": _degrees_max(r, "theta", 300.0),
    }
    claim(out["finer"] < min(windows), "finer quanta shrink the cycle without removing it")
    for a in (200.0, 500.0, 800.0):
        w = (r.t >= a) & (r.t <= a + 100.0)
        stern, bow = (float(np.degrees(np.ptp(r.input(k)[w]) / 2)) for k in ("delta_s", "delta_bs"))
        out[f"half_{int(a)}"] = f"{stern:.1f} / {bow:.1f} deg"
        claim(np.corrcoef(r.input("delta_s")[w], r.input("delta_bs")[w])[0, 1] < 0, "stern and bow planes swing in antiphase")
    # The planes' effect at the settled point's trim: the stern plane and a side bow plane.
    s = r.scenario
    A, B = _core.NpsAuv().jacobian(*analysis.trim_point(s.objective("speed").reference("u"), _depth_reference(r)))
    G = analysis.gamma(A, B, s.horizon.length)
    bow = r.input_names.index("delta_bs")
    out.update(trim_speed=s.objective("speed").reference("u"), gamma_stern=float(G[Z, STERN]), gamma_bow=float(G[Z, bow]),
               b_stern=float(B[Q, STERN]), b_bow=float(B[Q, bow]))
    claim(out["gamma_stern"] * out["gamma_bow"] < 0 and out["b_stern"] * out["b_bow"] < 0,
          "the stern and bow planes act on depth and pitch with opposite signs")
    # The chatter, in samples every 0.1 s and every 0.02 s.
    coarse, fine = _settled(r), _settled(_hour("paper", "at_least"))
    depth_planes = ("delta_s", "delta_bs", "delta_bp")
    out["rudder_travel"] = coarse["travel"]["delta_r"]
    out["depth_travel"] = _span([coarse["travel"][k] for k in depth_planes], ".1f")
    out["depth_travel_fine"] = _span([fine["travel"][k] for k in depth_planes], ".1f")
    out["depth_deviation"] = max(coarse["deviation"][k] for k in depth_planes)
    return out


def _loop_eigenvalues(predicted: bool, boundary_layer: float = 0.5) -> complex:
    """The least damped oscillatory pair of the loop linearised at the settled point, u_dot = -c / kappa.

    c_i = (H_k e)^T Gamma[:, i] + tau P_ii u_i with the gradient at x_bar (e = x - x_eq) or at
    the free response after tau (e -> Phi e + Gamma u), kappa_i = b tau^2 P_ii, tau = T.
    """
    from scipy.linalg import expm

    r = _hour(fine=False)
    s = r.scenario
    settled = r.t >= HOUR - 600.0
    A, B = _core.NpsAuv().jacobian(r.x[settled].mean(axis=0), r.u[settled].mean(axis=0))
    n, m = B.shape
    tau = s.horizon.length
    augmented = np.zeros((n + m, n + m))
    augmented[:n, :n], augmented[:n, n:] = A, B
    Gamma, Phi = expm(augmented * tau)[:n, n:], expm(A * tau)
    K, D = np.zeros((m, n)), np.zeros((m, m))
    for objective in s.objectives:
        H = np.zeros((n, n))
        for state, weight in zip(objective.states, objective.weights):
            H[r.state_names.index(state), r.state_names.index(state)] = 2.0 * weight
        for name in objective.actuators:
            i = r.input_names.index(name)
            gain = 1.0 / (boundary_layer * tau * tau * s.P[i, i])
            row = Gamma[:, i] @ H
            K[i] = -gain * (row @ Phi if predicted else row)
            if predicted:
                D[i] = -gain * (row @ Gamma)
            D[i, i] -= gain * tau * s.P[i, i]
    eigenvalues = np.linalg.eigvals(np.block([[A, B], [K, D]]))
    pairs = eigenvalues[eigenvalues.imag > 1e-9]  # the oscillatory modes, one of each pair
    least = pairs[np.argmax(pairs.real)]
    return complex(least.real, least.imag)


@group
def steady_rules() -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, predicted in (("current", False), ("predicted", True)):
        e = _loop_eigenvalues(predicted)
        out[f"eig_{key}"] = f"{e.real:+.3f} +- {e.imag:.3f}j"
    claim(_loop_eigenvalues(False).real > 0 > _loop_eigenvalues(True).real,
          "the loop is unstable with E at x_bar and stable with the predicted E")
    layer_alone = _settled(_hour(controller__boundary_layer=0.5, controller__gradient="current", fine=False))
    out["layer_alone_depth"] = layer_alone["depth"]
    out["layer_alone_planes"] = max(layer_alone["deviation"].values())
    out["depth_quantum"] = qc.paper_scenario().quantum.dq_rel * _depth_reference(_run())
    claim(layer_alone["depth"] > _settled(_hour("paper", fine=False))["depth"], "a boundary layer alone makes it worse")
    return out


# tests/test_steady_state.py's criteria over 600-3600 s: depth 0.1 m, heading 0.005 rad, every plane
# within 1 deg of its mean and travelling less than 0.5 deg/s.
DEPTH_HOLD, HEADING_HOLD, PLANE_DEVIATION, PLANE_TRAVEL = 0.1, 0.005, 1.0, 0.5


def _meets(r: qc.RunResult) -> dict[str, Any]:
    """The steady-state criteria of tests/test_steady_state.py over 600-3600 s, and the heading from 60 s."""
    f = _settled(r)
    heading = _settled(r, 60.0)["heading"]
    ok = (f["depth"] < DEPTH_HOLD and heading < HEADING_HOLD and max(f["deviation"].values()) < PLANE_DEVIATION
          and max(f["travel"].values()) < PLANE_TRAVEL)
    return {**f, "heading_60": heading, "ok": ok}


@group
def steady_layers() -> dict[str, Any]:
    b_default = qc.paper_scenario().controller.boundary_layer
    out: dict[str, Any] = {"b": b_default}
    adaptive = {b: _meets(_hour(controller__boundary_layer=b)) for b in (0.05, 0.2, 0.5, 1.0)}
    at_least = {b: _meets(_hour(policy="at_least", controller__boundary_layer=b)) for b in (0.05, 0.5, 0.85)}
    claim(not adaptive[0.05]["ok"] and all(adaptive[b]["ok"] for b in (0.2, 0.5, 1.0)) and at_least[0.5]["ok"],
          "b = 0.05 fails with the adaptive horizon, 0.2 to 1.0 meet every criterion")
    out["b005_stern_travel"] = adaptive[0.05]["travel"]["delta_s"]
    out["heading_ok"] = _span([adaptive[b]["heading_60"] for b in (0.2, 0.5, 1.0)], ".4f", "rad")
    out["planes_ok"] = max(max(adaptive[b]["deviation"].values()) for b in (0.2, 0.5, 1.0))
    out["al005_stern_travel"] = at_least[0.05]["travel"]["delta_s"]
    out["travel_limit"] = PLANE_TRAVEL
    out["al085_heading"] = at_least[0.85]["heading_60"]
    claim(at_least[0.85]["ok"], "with at_least, b = 0.85 still meets every criterion")
    out["al085_heading_limit"] = HEADING_HOLD
    bang = _meets(_hour(controller__boundary_layer=0.0))
    out["bang_predicted_depth"] = bang["depth"]
    out["bang_predicted_planes"] = max(bang["deviation"].values())
    out["bang_predicted_travel"] = max(bang["travel"].values())
    claim(not bang["ok"], "prediction with bang-bang fails")
    return out


@group
def steady_hour() -> dict[str, Any]:
    """The two rules over the hour (adaptive horizon, 600-3600 s, samples every 0.02 s)."""
    paper, default = _hour("paper"), _hour()
    out: dict[str, Any] = {}
    for key, r in (("paper", paper), ("default", default)):
        f = _settled(r)
        out[f"{key}_depth"], out[f"{key}_heading"] = f["depth"], f["heading"]
        out[f"{key}_rate"] = r.stats["mean_update_rate_hz"]
        for name, label in (("delta_r", "rudder"), ("delta_s", "stern"), ("delta_bs", "bow")):
            out[f"{key}_{label}_dev"], out[f"{key}_{label}_travel"] = f["deviation"][name], f["travel"][name]
    claim(out["default_rate"] < out["paper_rate"], "the default rule updates less often over the hour")
    return out


def steady_hour_table() -> str:
    f = steady_hour()

    def row(label: str, field: str, spec: str, unit: str) -> str:
        return f"| {label} | " + " | ".join(
            ", ".join(format(f[f"{k}_{p}_{field}"], spec) for p in ("rudder", "stern", "bow")) + f" {unit}"
            for k in ("paper", "default")) + " |"

    return "\n".join([
        "| | paper's rule | default |", "| --- | --- | --- |",
        f"| max \\|z - z_r\\| | {f['paper_depth']:.3f} m | {f['default_depth']:.3f} m |",
        f"| max \\|psi - psi_r\\| | {f['paper_heading']:.2g} rad | {f['default_heading']:.1g} rad |",
        row("planes: max \\|u - mean\\| (rudder, stern, side bow)", "dev", ".3g", "deg"),
        row("travel (rudder, stern, side bow)", "travel", ".2g", "deg/s"),
        f"| update rate (3600 s) | {f['paper_rate']:.1f} Hz | {f['default_rate']:.1f} Hz |",
    ])


QUANTUM_SCALES = (10.0 / 3.0, 1.0, 1.0 / 3.0, 0.1)  # dq_rel and dq_min together: dQ_z at 30 m 0.1 ... 0.003 m


@group
def steady_quantum() -> dict[str, Any]:
    out: dict[str, Any] = {}
    for rule in ("paper", "default"):
        amplitudes = []
        for k in QUANTUM_SCALES:
            s = _paper(HOUR, rule)
            s.quantum.dq_rel *= k
            s.dq_min = s.dq_min * k
            amplitudes.append(_settled(qc.run(s))["depth"])
        out[rule] = ", ".join(f"{a:.2g}" for a in amplitudes) + " m"
        out[f"{rule}_finest"] = amplitudes[-1]
    dq = qc.paper_scenario().quantum.dq_rel * _depth_reference(_run())
    out["quanta"] = ", ".join(f"{dq * k:.2g}" for k in QUANTUM_SCALES) + " m"
    out["finest_in_quanta"] = out["default_finest"] / (dq * QUANTUM_SCALES[-1])
    return out


# ------------------------------------------------------------------------------ the operating envelope

def _settled_time(r: qc.RunResult) -> float | None:
    """From when both bands of tests/test_envelope.py hold to the end (None: never)."""
    envelope = _test_module("test_envelope")
    z_ref = r.references[-1, r.reference_labels.index("depth.z")]
    psi_ref = r.references[-1, r.reference_labels.index("heading.psi")]
    inside = ((np.abs(r.state("z") - z_ref) <= envelope.DEPTH_BAND)
              & (np.abs(envelope.wrapped(r.state("psi") - psi_ref)) <= envelope.HEADING_BAND))
    outside = np.nonzero(~inside)[0]
    if len(outside) == 0:
        return 0.0
    return float(r.t[outside[-1] + 1]) if outside[-1] + 1 < len(r.t) else None


def envelope_table() -> str:
    """Every case of scenarios/envelope/ with the defaults: when it settles, its attitude, its verdict."""
    lines = ["| case | settled | run | max pitch / roll | min z | outcome |", "| --- | --- | --- | --- | --- | --- |"]
    for case in _envelope_cases():
        r, o = _envelope_run(case)
        settled = _settled_time(r)
        failed = o.failed()
        lines.append(f"| `{case}` | {'never' if settled is None else f'{settled:.0f} s'} | {r.t[-1]:.0f} s | "
                     f"{np.degrees(o.pitch):.0f} / {np.degrees(o.roll):.1f} deg | {o.shallowest:.1f} m | "
                     f"{'limit: ' + ', '.join(sorted(failed)) if failed else 'holds'} |")
    return "\n".join(lines)


def _names(cases: Iterable[str]) -> str:
    return ", ".join(f"`{c}`" for c in cases) or "none"


@group
def envelope() -> dict[str, Any]:
    cases = _envelope_cases()
    default = {c: _envelope_run(c) for c in cases}
    paper = {c: _envelope_run(c, "paper") for c in cases}
    series = {c: _envelope_run(c, "paper_series") for c in cases}
    out: dict[str, Any] = {"cases": len(cases), "holding": sum(not o.failed() for _, o in default.values()),
                           "paper_holding": sum(not o.failed() for _, o in paper.values()),
                           "paper_failing": _names(c for c in cases if paper[c][1].failed())}
    slowest = min(cases, key=lambda c: default[c][0].state("u")[0])
    out["slowest"], out["slowest_speed"] = slowest, float(default[slowest][0].state("u")[0])
    out["slowest_settles"] = _settled_time(default[slowest][0])
    for case in ("speed_1.8", "fast_turn_climb"):
        key = "fast" if case == "speed_1.8" else "climb"
        r, o = paper[case]
        z_error = r.state("z")[r.t >= r.t[-1] - 100.0] - r.references[-1, r.reference_labels.index("depth.z")]
        out[f"paper_{key}_swing"] = float(np.ptp(z_error) / 2)
        out[f"paper_{key}_min_z"] = o.shallowest
        out[f"default_{key}_error"] = default[case][1].depth_error
        out[f"default_{key}_min_z"] = default[case][1].shallowest
    claim(0.0 <= out["paper_climb_min_z"] and 0.0 <= out["default_climb_min_z"],
          "the envelope guard keeps the paper's rule below the surface in fast_turn_climb")
    claim(out["paper_climb_swing"] > 2.0 * out["default_climb_error"],
          "the paper's rule swings in fast_turn_climb where the default settles")
    failing = [c for c in cases if series[c][1].failed()]
    out["series_failing"] = len(failing)
    out["series_climbing"] = _names(c for c in failing if series[c][1].shallowest < 0.0)
    others = [c for c in failing if series[c][1].shallowest >= 0.0]
    claim(all(series[c][1].failed() == {"depth"} for c in others), "the other failing cases miss the depth band only")
    out["series_other"] = " and ".join(f"`{c}` ({series[c][1].depth_error:.2f} m)" for c in others) or "none other"
    out["series_min_z"] = min(series[c][1].shallowest for c in cases)
    out["series_15_pitch"] = float(np.degrees(series["speed_1.5"][1].pitch))
    claim(not series["speed_1.5"][1].failed(), "the 12-term series with at_least holds speed_1.5")
    out["min_speed"] = next(e["lower"] for e in _core.plant_descriptor("npsauv")["safe_envelope"] if e["state"] == "u")
    return out



# ------------------------------------------------------------------------------ the baselines

VEHICLES = ("npsauv", "remus100")
DEADBAND = 1e-4  # rad: reversals below it are the settled loops' sampled-data wobble (comparison.REVERSAL_DEADBAND)


@group
def baseline_toolbox_rk4() -> dict[str, Any]:
    """tests/test_baseline_pid.py's run: the compiled PID in SIMremus100.m's loop against the file."""
    test = _test_module("test_baseline_pid")
    toolbox, ours = test._toolbox(), test._closed_loop()
    keep = slice(None, None, test.KEEP_EVERY) if len(toolbox["t"]) > len(ours["z"]) else slice(None)
    out: dict[str, Any] = {"samples": len(toolbox["t"]), "t_end": float(toolbox["t"][-1])}
    for name in ("z", "theta", "psi", "delta_s", "delta_r", "n", "z_d", "psi_d"):
        error = ours[name] - toolbox[name][keep]
        out[name] = float(np.abs(_wrap(error) if name in ("psi", "psi_d") else error).max())
    return out


@group
def baseline_design() -> dict[str, Any]:
    pid = _tuning_module("pid_design")
    out: dict[str, Any] = {}
    for name in VEHICLES:
        d = pid.design(name)
        out[f"{name}_n_trim"], out[f"{name}_K"], out[f"{name}_T"] = d.n_trim, d.nomoto_gain, d.nomoto_time
        out[f"{name}_Kd"], out[f"{name}_a_qq"] = d.heading_kd, d.pitch_model[0]
    omega, zeta = pid.PITCH_OMEGA["npsauv"], pid.PITCH_ZETA
    claim(-out["remus100_a_qq"] > 2 * zeta * omega + omega / 10, "REMUS's pitch damping exceeds 2 zeta w + w/10 at 0.8 rad/s")
    return out


@functools.cache
def _rk4_run(kind: str, vehicle: str, depth_integral: bool = False) -> Any:
    common = _tuning_module("baseline_common")
    manoeuvre = _test_module("test_baseline_manoeuvre").MANOEUVRE
    if kind == "mpc":
        law = _tuning_module("mpc_design").autopilot(vehicle)
    elif kind == "pid":
        pid = _tuning_module("pid_design")
        config = pid.config(pid.design(vehicle))
        if depth_integral:
            config.depth_integral_time = 100.0  # the toolbox's T_z
        law = _core.PidAutopilot(config)
    else:
        smc = _tuning_module("smc_design")
        law = _core.SmcAutopilot(smc.config(smc.design(vehicle)))
    v = common.vehicle(vehicle)
    return v, manoeuvre, common.simulate(v, law, manoeuvre)


def _rk4_metrics(kind: str, vehicle: str, depth_integral: bool = False) -> dict[str, Any]:
    from qsscontrol.studies import comparison_metrics as cm

    v, m, run = _rk4_run(kind, vehicle, depth_integral)
    t, z, psi = run.t, run.x[:, 8], run.x[:, 11]
    depth = cm.tracking_metrics(t, z, m.depth0 + m.depth_step, band=0.5)
    heading = cm.tracking_metrics(t, np.unwrap(psi), m.heading, band=0.02)
    planes = {k: cm.actuator_metrics(t, run.u[:, i], -v.plane_limit, v.plane_limit, deadband=DEADBAND)
              for k, i in (("rudder", v.rudder), ("stern", v.stern))}
    n = run.u[:, v.propeller]
    return {"depth": depth, "heading": heading, "planes": planes, "energy": cm.energy_proxy(t, n),
            "pitch": float(np.abs(run.x[:, 10]).max()), "n_low": float(n.min()), "n_high": float(n.max()),
            "reversals_raw": [cm.rate_reversals(run.u[:, i]) for i in (v.rudder, v.stern)]}


def rk4_baseline_table() -> str:
    """The paper-like manoeuvre in the RK4 loop (tests/test_baseline_manoeuvre.py), each law on each vehicle."""
    lines = ["| law | vehicle | depth settles (0.5 m) s | depth overshoot m | depth IAE m s | heading settles (0.02 rad) s "
             "| heading overshoot rad | heading IAE rad s | rudder travel rad / at limit s / reversals "
             "| stern travel / at limit / reversals | energy proxy s | max abs pitch rad |",
             "| --- |" + " --- |" * 11]
    for kind in ("pid", "smc", "mpc"):
        for vehicle in VEHICLES:
            f = _rk4_metrics(kind, vehicle)
            d, h = f["depth"], f["heading"]
            planes = [f"{p.travel:.3f} / {p.time_at_limits:.1f} / {p.rate_reversals}" for p in f["planes"].values()]
            lines.append(f"| {kind} | {vehicle} | {d.settling_time:.2f} | {d.overshoot:.3f} | {d.iae:.1f} | "
                         f"{h.settling_time:.2f} | {h.overshoot:.4f} | {h.iae:.2f} | {planes[0]} | {planes[1]} | "
                         f"{f['energy']:.1f} | {f['pitch']:.3f} |")
    return "\n".join(lines)


@group
def baseline_rk4() -> dict[str, Any]:
    f = {(k, v): _rk4_metrics(k, v) for k in ("pid", "smc", "mpc") for v in VEHICLES}
    raw = [r for (k, _), m in f.items() if k != "mpc" for r in m["reversals_raw"]]
    out: dict[str, Any] = {"reversals_raw": f"{min(raw)} to {max(raw)}"}
    out["pid_pitch"] = max(np.degrees(f["pid", v]["pitch"]) for v in VEHICLES)
    out["smc_pitch"] = max(np.degrees(f["smc", v]["pitch"]) for v in VEHICLES)
    claim(all(f["pid", v]["depth"].settling_time < f["smc", v]["depth"].settling_time for v in VEHICLES),
          "the PID reaches depth sooner than the SMC")
    claim(all(f["smc", v]["heading"].settling_time < f["pid", v]["heading"].settling_time for v in VEHICLES),
          "the SMC turns faster")
    smc_r = f["smc", "remus100"]["heading"]
    out["smc_remus_heading_overshoot"], out["smc_remus_heading_settles"] = smc_r.overshoot, smc_r.settling_time
    mpc_r, mpc_n = f["mpc", "remus100"], f["mpc", "npsauv"]
    out["mpc_remus_settles"] = mpc_r["depth"].settling_time
    stern = mpc_r["planes"]["stern"]
    out.update(mpc_stern_travel=stern.travel, mpc_stern_reversals=stern.rate_reversals, mpc_stern_at_limit=stern.time_at_limits,
               mpc_nps_overshoot=mpc_n["depth"].overshoot)
    claim(all(mpc_r["depth"].settling_time < f[k, "remus100"]["depth"].settling_time for k in ("pid", "smc"))
          and all(stern.travel > f[k, "remus100"]["planes"]["stern"].travel for k in ("pid", "smc")),
          "the MPC reaches depth fastest on REMUS 100 and works its stern plane hardest")
    for v in VEHICLES:
        out[f"mpc_{v}_n"] = f"{f['mpc', v]['n_low']:.0f}-{f['mpc', v]['n_high']:.0f} rpm"
    for v in VEHICLES:  # the toolbox's depth integral (T_z = 100 s) against none
        on, off = _rk4_metrics("pid", v, True)["depth"], f["pid", v]["depth"]
        out[f"integral_{v}_overshoot"], out[f"integral_{v}_settles"] = on.overshoot, on.settling_time
        out[f"no_integral_{v}_settles"] = off.settling_time
        claim(on.overshoot > off.overshoot and on.settling_time > off.settling_time, "the depth integral winds up")
    out["no_integral_settles"] = _span([f["pid", v]["depth"].settling_time for v in VEHICLES], ".0f")
    out["no_integral_overshoot"] = max(f["pid", v]["depth"].overshoot for v in VEHICLES)
    return out


TOOLBOX_QUANTA = (1e-2, 1e-3, 1e-4, 1e-5)


@functools.cache
def _toolbox_qss2(dq_rel: float) -> dict[str, float]:
    test = _test_module("test_baseline_loop_toolbox")
    start = time.perf_counter()
    errors = test.max_errors(dq_rel)
    return {**errors, "wall": time.perf_counter() - start}


def toolbox_qss2_table() -> str:
    """SIMremus100.m's loop under QSS2 (tests/test_baseline_loop_toolbox.py) against the quantum."""
    lines = ["| dq_rel | depth m | pitch rad | heading rad | wall s (1400 s, this build's machine) |", "| --- | --- | --- | --- | --- |"]
    for dq in TOOLBOX_QUANTA:
        e = _toolbox_qss2(dq)
        label = _sci(dq) + (" (the test)" if dq == 1e-4 else "")
        lines.append(f"| {label} | {e['z']:.1e} | {e['theta']:.1e} | {e['psi']:.1e} | {e['wall']:.2f} |")
    return "\n".join(lines)


@group
def baseline_toolbox_qss2() -> dict[str, Any]:
    test = _test_module("test_baseline_loop_toolbox")
    data = np.loadtxt(DATA / "simremus100_euler.csv", delimiter=",", skiprows=1)
    theta_span = float(np.abs(data[:, test.COLUMNS.index("theta")]).max())
    bands = {"z": 0.02 * 10.0, "psi": 0.02 * math.radians(60.0), "theta": 0.02 * theta_span}
    e = _toolbox_qss2(1e-4)
    out: dict[str, Any] = {"updates": e["updates"], "band_z": bands["z"], "band_psi": bands["psi"],
                           "band_theta": bands["theta"], "theta_span": math.degrees(theta_span),
                           "inside": min(bands[k] / e[k] for k in bands)}
    fine = [_toolbox_qss2(dq) for dq in TOOLBOX_QUANTA]
    claim(all(a["z"] > b["z"] and a["theta"] > b["theta"] for a, b in zip(fine, fine[1:])),
          "depth and pitch errors shrink with the quantum")
    out["heading_floor"] = fine[-1]["psi"]
    # The toolbox file's own RK4 error: the same law under RK4 at a step of 0.05 s / 8.
    rk4 = _test_module("test_baseline_pid")
    plant, law = _core.Remus100(*rk4.CURRENT), _core.PidAutopilot(_core.PidAutopilotConfig.simremus100())
    x = np.zeros(12)
    x[0], x[11] = 1.0, math.atan2(200.0, -20.0)
    law.reset(x)
    substeps = 8
    log = np.empty((len(range(0, rk4.STEPS, rk4.KEEP_EVERY)), 3))
    for k in range(rk4.STEPS):
        t = k * rk4.H
        law.set_references(*((30.0, math.radians(-60.0)) if t > 200.0 else (10.0, 0.0)))
        u = law.step(t, x)
        if k % rk4.KEEP_EVERY == 0:
            log[k // rk4.KEEP_EVERY] = x[[8, 10, 11]]
        for _ in range(substeps):
            x = rk4._rk4(plant, x, u, rk4.H / substeps)
    reference = data[:, [test.COLUMNS.index(c) for c in ("z", "theta", "psi")]]
    file_error = np.abs(reference - log)
    file_error[:, 2] = np.abs(_wrap(reference[:, 2] - log[:, 2]))
    out["file_z"], out["file_theta"], out["file_psi"] = (float(v) for v in file_error.max(axis=0))
    claim(out["file_psi"] > 0.5 * out["heading_floor"], "the heading floor is the toolbox's own RK4 error")
    return out



@functools.cache
def _compare(vehicle: str) -> Any:
    """The manoeuvre in the QSS2 loop under every kind (qsscontrol.studies.comparison)."""
    from qsscontrol.studies import comparison

    manoeuvre = comparison.npsauv_manoeuvre() if vehicle == "npsauv" else comparison.remus100_manoeuvre()
    return qc.compare(manoeuvre, controllers=["odc", "pid", "smc", "mpc"]).table()


def qss2_baseline_table() -> str:
    lines = ["| vehicle | controller | depth IAE m s | overshoot m | settles s | heading IAE rad s | overshoot rad | settles s "
             "| rudder travel rad | stern travel rad / at limit s / reversals | updates |", "| --- |" + " --- |" * 10]
    for vehicle in VEHICLES:
        t = _compare(vehicle)
        for kind in ("odc", "pid", "smc"):
            r = t.loc[kind]
            lines.append(f"| {vehicle} | {kind} | {r['depth.z.iae']:.1f} | {r['depth.z.overshoot']:.2g} | {r['depth.z.settling_s']:.1f} | "
                         f"{r['heading.psi.iae']:.2f} | {r['heading.psi.overshoot']:.2g} | {r['heading.psi.settling_s']:.1f} | "
                         f"{r['delta_r.travel']:.2f} | {r['delta_s.travel']:.2f} / {r['delta_s.at_limits_s']:.1f} / "
                         f"{int(r['delta_s.reversals'])} | {int(r['updates'])} |")
    return "\n".join(lines)


def mpc_qss2_table() -> str:
    lines = ["| vehicle | depth IAE m s / overshoot m / settles s | heading IAE rad s / overshoot rad / settles s "
             "| stern travel rad / at limit s / reversals | updates |", "| --- | --- | --- | --- | --- |"]
    for vehicle in VEHICLES:
        r = _compare(vehicle).loc["mpc"]
        lines.append(f"| {vehicle} | {r['depth.z.iae']:.1f} / {r['depth.z.overshoot']:.2g} / {r['depth.z.settling_s']:.1f} | "
                     f"{r['heading.psi.iae']:.2f} / {r['heading.psi.overshoot']:.2g} / {r['heading.psi.settling_s']:.1f} | "
                     f"{r['delta_s.travel']:.2f} / {r['delta_s.at_limits_s']:.1f} / {int(r['delta_s.reversals'])} | "
                     f"{int(r['updates'])} |")
    return "\n".join(lines)


@group
def baseline_qss2() -> dict[str, Any]:
    out: dict[str, Any] = {}
    for vehicle in VEHICLES:
        t = _compare(vehicle)
        energy = t["energy_proxy_s"]
        out[f"{vehicle}_energy"] = float(energy[["odc", "pid", "smc"]].mean())
        claim(np.ptp(energy[["odc", "pid", "smc"]]) < 0.01 * energy["pid"], "the energy proxy is the same for all")
        for kind in ("pid", "smc"):  # the two loops agree on the baselines' figures
            rk4 = _rk4_metrics(kind, vehicle)
            claim(abs(t.loc[kind, "depth.z.iae"] - rk4["depth"].iae) < 0.02 * rk4["depth"].iae,
                  "the baselines' figures agree with the RK4 loop's")
    paper = qc.compare("paper", controllers=["odc", "pid", "smc"]).table()
    for kind in ("odc", "pid", "smc"):
        out[f"paper_{kind}_depth"] = float(paper.loc[kind, "depth.z.settling_s"])
        out[f"paper_{kind}_heading"] = float(paper.loc[kind, "heading.psi.settling_s"])
    out["paper_odc_overshoot"] = float(paper.loc["odc", "depth.z.overshoot"])
    out["paper_pid_stern_limit"] = float(paper.loc["pid", "delta_s.at_limits_s"])
    # The stern plane stuck at 0 from 5 s (tests/test_baseline_loop.py's runs).
    stuck = _test_module("test_baseline_loop").stuck.__wrapped__()
    for kind, run in stuck.items():
        out[f"stuck_{kind}"] = float(run.state("z")[-1])
    claim(out["stuck_odc"] > max(out["stuck_pid"], out["stuck_smc"]), "ODC gets deepest with the stern plane stuck")
    claim(np.abs(stuck["odc"].input("delta_bs")[stuck["odc"].t >= 10.0]).min() > 0.3, "|delta_bs| > 0.3 rad from 10 s")
    return out


@group
def baseline_mpc() -> dict[str, Any]:
    """What each part of the MPC design buys, in the QSS2 loop (scripts/tuning/mpc_design.py's reasons)."""
    from dataclasses import replace

    from qsscontrol.control.mpc_loop import MPC_TUNING, mpc_config, run_mpc
    from qsscontrol.studies import comparison

    out: dict[str, Any] = {"horizon": MPC_TUNING["horizon"], "step": MPC_TUNING["step"],
                           "pitch_weight": MPC_TUNING["state_weights"]["theta"], "change_weight": MPC_TUNING["plane_rate_weight"]}
    remus = comparison.remus100_manoeuvre()
    tuned = mpc_config(remus)
    theta = [s["name"] for s in _core.plant_descriptor("remus100")["states"]].index("theta")
    weights = list(tuned.state_weights)
    weights[theta] = 0.0
    out["remus_pitch_unweighted"] = float(np.degrees(np.abs(run_mpc(remus, replace(tuned, state_weights=weights)).state("theta")).max()))
    out["remus_pitch"] = float(np.degrees(_compare("remus100").loc["mpc", "max_abs_theta_rad"]))
    paper, _ = comparison.core_scenario("paper")
    chatter = run_mpc(paper, replace(mpc_config(paper), rate_weights=[0.0] * len(mpc_config(paper).rate_weights)))
    out["paper_travel_unweighted"] = float(np.sum(np.abs(np.diff(chatter.input("delta_s")))))
    short = replace(mpc_config(paper), step=0.2)
    run = run_mpc(paper, short)
    out["short_paper_error"] = float(np.abs(run.state("z")[run.t >= 150.0] - 30.0).max())
    claim(out["remus_pitch_unweighted"] > 40.0 > out["remus_pitch"], "without the pitch weight REMUS 100 pitches past 40 deg")
    return out



# ------------------------------------------------------------------------------ the vehicles

TOOLBOX_TO_PAPER = [0, 1, 2, 4, 3, 5]  # npsauv.m's inputs r, s, b, bp, bs, n -> the paper's order
STATE_SCALES = np.array([1, 1, 1, 0.1, 0.1, 0.1, 10, 10, 10, 1, 1, 1])  # NpsAuv.state_scales(), the tests' floors


def _slope(x: Iterable[float], y: Iterable[float]) -> float:
    return float(np.polyfit(np.log(list(x)), np.log(list(y)), 1)[0])


@group
def npsauv_reference() -> dict[str, Any]:
    data = np.loadtxt(DATA / "npsauv_xdot.csv", delimiter=",", skiprows=1)
    x, u, xdot = data[:, :12], data[:, 12:18][:, TOOLBOX_TO_PAPER], data[:, 18:30]
    plant = qc.NpsAuv()
    out: dict[str, Any] = {"points": len(data),
                           "xdot": float((np.abs(plant.derivatives(x, u) - xdot) / np.maximum(1.0, np.abs(xdot))).max())}
    # The open-loop run under RK4 at 1e-3 s (tests/cpp/test_npsauv.cpp) against the toolbox's ode45.
    run = np.loadtxt(DATA / "npsauv_openloop.csv", delimiter=",", skiprows=1)
    t, reference, inputs = run[:, 0], run[:, 1:13], run[0, 13:19][TOOLBOX_TO_PAPER]
    h, state, worst = 1e-3, reference[0].copy(), 0.0
    for k in range(1, len(t)):
        for _ in range(int(round((t[k] - t[k - 1]) / h))):
            k1 = plant.derivatives(state, inputs)
            k2 = plant.derivatives(state + 0.5 * h * k1, inputs)
            k3 = plant.derivatives(state + 0.5 * h * k2, inputs)
            state = state + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + plant.derivatives(state + h * k3, inputs))
        worst = max(worst, float((np.abs(state - reference[k]) / np.maximum(1.0, np.abs(reference[k]))).max()))
    out["rk4"] = worst
    # The gate: no cross-flow at all when v = w = 0 exactly, even with r turning.
    gate = np.zeros(12)
    gate[0], gate[5] = 1.1, 0.1
    trim = analysis.trim_point(1.1)[1]
    out["gate_rdot"] = float(plant.derivatives(gate, trim)[5])
    gate[1] = 1e-12
    out["gate_rdot_v"] = float(plant.derivatives(gate, trim)[5])
    return out


NPS_QUANTA = (1e-3, 3e-4, 1e-4, 3e-5, 1e-5)


@functools.cache
def _npsauv_open_loop() -> list[dict[str, Any]]:
    """tests/test_npsauv.py's runs: the open-loop reference run under QSS2 per quantum."""
    run = np.loadtxt(DATA / "npsauv_openloop.csv", delimiter=",", skiprows=1)
    t, reference, inputs = run[:, 0], run[:, 1:13], run[0, 13:19][TOOLBOX_TO_PAPER]
    rows = []
    for dq in NPS_QUANTA:
        r = qc.simulate(qc.NpsAuv(), reference[0], t[-1], dq_rel=dq, dq_min=dq * 1e-3 * STATE_SCALES, u0=inputs, sample_times=t)
        errors = np.abs(r.x - reference).max(axis=0)
        rows.append({"dq": dq, "count": r.requantizations, "rate": r.requantizations / t[-1], "errors": errors})
    return rows


def npsauv_quanta_table() -> str:
    names = qc.NpsAuv().state_names
    lines = ["| dq_rel | requantisations | per simulated second | max error (any state) | error z [m] | error psi [rad] |",
             "| --- | --- | --- | --- | --- | --- |"]
    for row in _npsauv_open_loop():
        e = row["errors"]
        lines.append(f"| {_sci(row['dq'])} | {row['count']} | {row['rate']:.0f} | {e.max():.1e} ({names[int(e.argmax())]}) | "
                     f"{e[Z]:.1e} | {e[11]:.1e} |")
    return "\n".join(lines)


@group
def npsauv_quanta() -> dict[str, Any]:
    rows = _npsauv_open_loop()
    return {"error_slope": _slope(NPS_QUANTA, [r["errors"].max() for r in rows]),
            "count_slope": _slope(NPS_QUANTA, [r["count"] for r in rows])}


@group
def remus100_model() -> dict[str, Any]:
    data = np.loadtxt(DATA / "remus100_xdot.csv", delimiter=",", skiprows=1)
    x, u, current, xdot = data[:, :12], data[:, 12:15], data[:, 15:18], data[:, 18:30]
    got = np.array([qc.Remus100(*c).derivatives(xi, ui) for xi, ui, c in zip(x, u, current)])
    out: dict[str, Any] = {"points": len(data), "with_current": int(np.any(current != 0.0, axis=1).sum()),
                           "xdot": float((np.abs(got - xdot) / np.maximum(np.abs(xdot), 1e-9)).max())}
    M = np.asarray(qc.Remus100().mass_matrix)
    out["M15"], out["M24"] = float(M[0, 4]), float(M[1, 3])
    out["M_diagonal"] = ", ".join(f"{v:.6g}" for v in np.diag(M))
    descriptor = _core.plant_descriptor("remus100")
    out["top_speed"] = next(r["upper"] for r in descriptor["reference_ranges"] if r["state"] == "u")
    top = np.zeros(12)
    top[0] = out["top_speed"]
    claim(abs(qc.Remus100().derivatives(top, [0.0, 0.0, qc.Remus100.SHAFT_SPEED_LIMIT])[0]) < 1e-9,
          "the top speed is where 1525 rpm holds the surge speed")
    out["trim_15"] = _remus_trim(1.5)
    return out


def _remus_trim(speed: float) -> float:
    x = np.zeros(12)
    x[0] = speed
    return float(_core.plant_trim("remus100", x.tolist())[2])


def remus100_trim_table() -> str:
    speeds = (0.5, 1.0, 1.5, 2.0, 2.5)
    return "\n".join(["| u (m/s) | " + " | ".join(f"{u:g}" for u in speeds) + " |", "| --- |" + " --- |" * len(speeds),
                      "| trim n (rpm) | " + " | ".join(f"{_remus_trim(u):.1f}" for u in speeds) + " |"])


REMUS_QUANTA = (1e-3, 1e-4, 1e-5)


@functools.cache
def _remus100_open_loop() -> list[dict[str, Any]]:
    """tests/test_remus100.py's runs: the toolbox's open-loop run with current under QSS2 per quantum."""
    run = np.loadtxt(DATA / "remus100_openloop.csv", delimiter=",", skiprows=1)
    t, reference = run[:, 0], run[:, 1:13]
    inputs = np.deg2rad([5.0, 3.0, 0.0]) + np.array([0.0, 0.0, 1300.0])
    plant = qc.Remus100(current_speed=0.5, current_direction=np.deg2rad(30.0))
    rows = []
    for dq in REMUS_QUANTA:
        r = qc.simulate(plant, reference[0], t[-1], dq_rel=dq, dq_min=1e-3 * dq * STATE_SCALES, u0=inputs, sample_times=t)
        rows.append({"dq": dq, "count": r.requantizations, "errors": np.abs(r.x - reference).max(axis=0),
                     "x_end": float(reference[-1, 6])})
    return rows


def remus100_open_loop_table() -> str:
    names = qc.Remus100().state_names
    lines = ["| dq_rel | requantisations | worst error (state) | z (m) | psi (rad) | u (m/s) |", "| --- | --- | --- | --- | --- | --- |"]
    for row in _remus100_open_loop():
        e = row["errors"]
        lines.append(f"| {_sci(row['dq'])} | {row['count']} | {e.max():.2e} ({names[int(e.argmax())]}) | {e[Z]:.1e} | "
                     f"{e[11]:.1e} | {e[0]:.1e} |")
    return "\n".join(lines)


@group
def remus100_open_loop() -> dict[str, Any]:
    rows = _remus100_open_loop()
    names = qc.Remus100().state_names
    worst = {names[int(r["errors"].argmax())] for r in rows}
    claim(worst == {"x"}, "the worst state is the north position x")
    return {"slope": _slope(REMUS_QUANTA, [r["errors"].max() for r in rows]), "x_end": rows[0]["x_end"]}


def define_env(env: Any) -> None:
    """Registers `result` and the tables (called from docs/macros.py's define_env)."""
    env.macro(result)
    for table in (envelope_table, steady_hour_table, rk4_baseline_table, toolbox_qss2_table,
                  qss2_baseline_table, mpc_qss2_table, npsauv_quanta_table, remus100_trim_table,
                  remus100_open_loop_table):
        env.macro(table)
