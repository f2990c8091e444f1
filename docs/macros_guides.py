"""Numbers of the user-guide pages, computed while the site is built (mkdocs-macros).

docs/macros.py registers these macros (`define_env` below) for the pages that set
`render_macros: true`: estimation, performance, controllers, sweeps, scenarios, getting started,
architecture, your own plant and development. A macro runs the package, a repository script or
a test's own setup, and returns a value, a dict of values (`{% set e = estimation_loop() %}`,
then `{{ e.depth_rms }}`) or a Markdown table, so that a figure on those pages is the code's
figure of the day. Each computation is cached for one build.

Times depend on the machine: they are measured here, with short runs, on the machine that builds
the site, and given as ratios against a baseline measured in the same call where the text
compares. Where a sentence of a page rests on a computed figure (one controller tracks best, a
filter is overconfident), `require` checks it and fails the build when it does not hold.
"""

from __future__ import annotations

import functools
import importlib.util
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterable, Sequence
from contextlib import redirect_stdout
from io import StringIO
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

import qsscontrol as qc

REPO = Path(__file__).resolve().parents[1]
SCENARIOS = REPO / "scenarios"


# ---------------------------------------------------------------------------------------- helpers

class ClaimError(RuntimeError):
    """A sentence of the documentation that the computed figures do not support."""


class Figures(dict):  # type: ignore[type-arg]
    """A macro's named figures: a page asking for a name the macro does not give fails the build
    (Jinja would print an undefined name's message into the page and carry on)."""

    def __missing__(self, key: str) -> Any:
        raise RuntimeError(f"no figure {key!r}; the macro gives {', '.join(sorted(self))}")


def require(condition: Any, claim: str) -> None:
    """Fails the build (mkdocs-macros' on_error_fail) when `condition` is false: `claim` names
    the sentence to correct."""
    if not condition:
        raise ClaimError(f"the documentation says {claim!r}, which the computed figures do not support")


def num(x: float, digits: int = 2) -> str:
    """`x` to `digits` significant figures, without a forced exponent ('0.0023', '3.4e-5', '245')."""
    x = float(x)
    if x == 0.0 or not math.isfinite(x):
        return f"{x:g}"
    text = f"{x:.{digits}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        if int(exponent) >= 0:  # 450, not 4.5e2
            return f"{round(x, digits - 1 - int(exponent)):.0f}"
        return f"{mantissa}e{int(exponent)}"
    return text


def sci(x: float, digits: int = 1) -> str:
    """`x` in powers of ten: '1e7', '6.0e6'."""
    mantissa, exponent = f"{float(x):.{digits - 1}e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def fixed(x: float, decimals: int = 1) -> str:
    return f"{float(x):.{decimals}f}"


def count(n: float) -> str:
    """An integer with thousands separators."""
    return f"{int(round(n)):,}"


def spaced(n: float) -> str:
    """An integer with thin-space thousands separators, as the chi-square figures print."""
    return f"{int(round(n)):,}".replace(",", " ")


def span(values: Iterable[float], digits: int = 2, unit: str = "") -> str:
    """'a-b' of the smallest and largest value (one value when they print alike)."""
    values = list(values)
    lo, hi = num(min(values), digits), num(max(values), digits)
    return (lo if lo == hi else f"{lo}-{hi}") + unit


def percent(fraction: float, decimals: int = 0) -> str:
    return f"{100.0 * fraction:.{decimals}f} %"


@functools.cache
def repo_module(relative: str) -> ModuleType:
    """A script or test of the repository (by its path from the root) imported as a module, once."""
    path = REPO / relative
    name = "docs_" + relative.removesuffix(".py").replace("/", "_").replace("-", "_")
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"cannot import {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def quietly(call: Callable[[], Any]) -> Any:
    """`call()` with its printed lines kept out of the build's log (benchmarks print as they go)."""
    with redirect_stdout(StringIO()):
        return call()


@functools.cache
def machine() -> str:
    """The processor and core count of the machine building the site."""
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import platform

    return f"{model or platform.processor() or platform.machine()}, {os.cpu_count()} cores"


def scenario(text: str) -> qc.Scenario:
    return qc.Scenario.from_toml_string(text, "docs.toml")


def table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def wrapped(angle: Any) -> Any:
    return (np.asarray(angle) + np.pi) % (2 * np.pi) - np.pi


@functools.cache
def shipped(name: str) -> Any:
    """A shipped scenario's run (`qsscontrol.run(name)`), once per build."""
    return qc.run(name)


# ------------------------------------------------------------------------------------ estimation

def _core_default(table_name: str, key: str) -> Any:
    from qsscontrol import _core

    config = {"truth": _core.TruthConfig, "current": _core.OceanCurrentConfig, "estimator": _core.EstimatorConfig,
              "ekf": _core.EkfConfig, "sensors": _core.SensorSuiteConfig}[table_name]()
    return getattr(config, key)


def estimation_default(table_name: str, key: str) -> str:
    """The core's default of an estimation table's key, as the pages print it (`sensors`: the
    suite's, e.g. its seed)."""
    value = _core_default(table_name, key)
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(f"{v:g}" for v in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {v:g}" for k, v in value.items()) + "}"
    return str(value)


# What each sensor kind's defaults stand for (docs/estimation.md); the numbers of the middle columns
# are the core's defaults, and `_sensor_checks` ties the derivations written here to them.
SENSOR_CLASSES = {
    "depth": "Paroscientific Digiquartz / Keller 33X: 0.01 % of a 300 m (30 bar) full scale",
    "ahrs": "tactical-grade AHRS (roll/pitch 0.1 deg, heading 0.5 deg RMS)",
    "gyro": "tactical-grade FOG (ARW 0.05 deg/sqrt(h), bias instability 0.5 deg/h)",
    "dvl": "Teledyne RDI Workhorse Navigator / Nortek DVL1000 class (~0.3 % +- 1 mm/s)",
    "usbl": "USBL, 0.5 % of a 100 m slant range",
}


def _sensor_checks(kind: str, sensor: Any) -> tuple[str, str]:
    """The white noise and bias walk cells of one kind, each with the derivation from the class
    above; raises when the core's default is not what the derivation gives."""
    noise, walk = list(sensor.noise_std), list(sensor.bias_walk)
    deg = math.pi / 180.0
    expected = {
        "depth": ([1e-4 * 300.0], [1e-4]),
        "ahrs": ([0.1 * deg, 0.1 * deg, 0.5 * deg], [0.0]),
        "gyro": ([0.05 * deg / 60.0 * math.sqrt(sensor.rate)], [0.5 * deg / 3600.0 / math.sqrt(100.0)]),
        "dvl": ([0.003 * 1.5 + 0.001], [0.0]),
        "usbl": ([0.005 * 100.0], [0.0]),
    }[kind]
    require(np.allclose(noise, expected[0], rtol=1e-9) and np.allclose(walk, expected[1], rtol=1e-9, atol=0),
            f"the {kind} sensor's defaults follow from {SENSOR_CLASSES[kind]}")
    unit = {"depth": "m", "usbl": "m", "dvl": "m/s"}.get(kind, "")
    if kind == "ahrs":
        return ", ".join(f"{v / deg:g}" for v in noise) + " deg", "0"
    if kind == "gyro":
        return (f"0.05 deg/sqrt(h) x sqrt({sensor.rate:g} Hz) = {num(noise[0])} rad/s",
                f"0.5 deg/h over ~100 s ({num(walk[0])} rad/s/sqrt(s))")
    if kind == "dvl":
        return f"0.3 % of 1.5 m/s + 1 mm/s = {1e3 * noise[0]:g} mm/s", "0"
    return f"{num(noise[0])} {unit}", (f"{num(walk[0])} {unit}/sqrt(s)" if walk[0] else "0")


def sensor_defaults_table() -> str:
    """The data-sheet defaults of every sensor kind (`_core.default_sensor`)."""
    from qsscontrol import _core

    rows = []
    for kind in _core.sensor_kinds():
        s = _core.default_sensor(kind)
        noise, walk = _sensor_checks(kind, s)
        rows.append((kind, ", ".join(s.states), f"{s.rate:g} Hz", noise, walk, SENSOR_CLASSES[kind]))
    return table(("kind", "states", "rate", "white noise", "bias walk", "assumed class"), rows)


@functools.cache
def filter_consistency() -> dict[str, str]:
    """The standalone filter's consistency over the seeded runs of
    tests/test_estimation_consistency.py, with that test's own configuration and bounds."""
    from qsscontrol import _core
    from scipy import stats

    t = repo_module("tests/test_estimation_consistency.py")
    plant = _core.NpsAuv()
    started = time.perf_counter()
    runs = [_core.run_filter(plant, t._config(seed)) for seed in range(t.RUNS)]
    seconds = time.perf_counter() - started
    n = plant.n_states
    times = np.asarray(runs[0].times)
    nees = np.array([r.nees for r in runs]).mean(axis=0)
    lower, upper = (stats.chi2.ppf(p, t.RUNS * n) / t.RUNS for p in (0.025, 0.975))
    nees_inside = float(((nees >= lower) & (nees <= upper)).mean())
    dims = np.asarray(runs[0].nis_dimension)
    nis = np.array([r.nis for r in runs])
    total, dof = float(nis.sum()), int(t.RUNS * dims.sum())
    nis_lo, nis_hi = stats.chi2.ppf(0.025, dof), stats.chi2.ppf(0.975, dof)
    per_time = nis.mean(axis=0)
    nis_inside = float(((per_time >= stats.chi2.ppf(0.025, t.RUNS * dims) / t.RUNS)
                        & (per_time <= stats.chi2.ppf(0.975, t.RUNS * dims) / t.RUNS)).mean())
    sigma_u = np.array([r.sigmas[:, 0] for r in runs]).mean(axis=0)
    begin, end = t.DROPOUT
    before = sigma_u[np.searchsorted(times, begin) - 1]
    during = sigma_u[np.searchsorted(times, end) - 1]
    after = times >= end
    recovery = float(times[after & (sigma_u <= 1.1 * before)][0] - end)
    late = times >= end + t.RECOVERY_TIME
    biased = [_core.run_filter(plant, t._bias_config(seed)) for seed in range(t.RUNS)]
    nb = biased[0].state_dimension
    b_nees = np.array([r.nees for r in biased]).mean(axis=0)
    b_lo, b_hi = (stats.chi2.ppf(p, t.RUNS * nb) / t.RUNS for p in (0.025, 0.975))
    b_dims = np.asarray(biased[0].nis_dimension)
    b_total, b_dof = float(np.array([r.nis for r in biased]).sum()), int(t.RUNS * b_dims.sum())
    walks = t.BIAS_WALKS
    return Figures({
        "runs": str(t.RUNS), "duration": f"{t.DURATION:g}", "dropout": f"[{begin:g}, {end:g})",
        "seconds": fixed(seconds, 0), "n": str(n), "truth_step": f"{t._config(0).truth_step:g}", "times": str(times.size), "step": f"{times[1] - times[0]:g}",
        "nees_mean": fixed(nees.mean(), 2), "nees_inside": percent(nees_inside, 1),
        "nees_bounds": f"[{lower:.2f}, {upper:.2f}]", "nees_asserted": percent(t.NEES_INSIDE),
        "updates": str(dims.size), "nis_dof": spaced(dof), "nis_total": spaced(total),
        "nis_per_dim": fixed(total / dof, 4), "nis_bounds": f"[{spaced(nis_lo)}, {spaced(nis_hi)}]",
        "nis_inside": percent(nis_inside, 1), "nis_asserted": percent(t.NIS_INSIDE),
        "sigma_before": fixed(1e3 * before, 1), "sigma_during": fixed(1e3 * during, 1),
        "recovery": f"{recovery:.1f}", "recovery_asserted": f"{t.RECOVERY_TIME:g}",
        "late_times": str(int(late.sum())), "late_nees": fixed(nees[late].mean(), 2),
        "bias_depth": num(walks["depth"]), "bias_gyro": num(walks["gyro"]), "bias_states": str(nb),
        "bias_duration": f"{t.BIAS_DURATION:g}", "bias_nees": fixed(b_nees.mean(), 2),
        "bias_inside": percent(float(((b_nees >= b_lo) & (b_nees <= b_hi)).mean()), 1),
        "bias_times": str(b_nees.size), "bias_nis_total": spaced(b_total),
        "bias_nis_bounds": f"[{spaced(stats.chi2.ppf(0.025, b_dof))}, {spaced(stats.chi2.ppf(0.975, b_dof))}]",
    })


def _with_source(s: qc.Scenario, source: str, **estimator: Any) -> qc.Scenario:
    s = s.copy()
    s.estimation.estimator = {**(s.estimation.estimator or {}), "source": source, **estimator}
    return s


@functools.cache
def estimation_run(name: str, source: str) -> Any:
    """A shipped estimation scenario (paper_disturbed, remus100_current) under one state source."""
    return qc.run(_with_source(qc.Scenario.from_toml(SCENARIOS / f"{name}.toml"), source))


def _tracking(r: Any, window: float = 100.0) -> tuple[float, float, float, float]:
    """RMS and largest depth error and heading error (wrapped) of the truth over the last `window` s."""
    last = r.t >= r.t[-1] - window
    dz = r.state("z")[last] - r.reference("depth.z")[last]
    dpsi = wrapped(r.state("psi")[last] - r.reference("heading.psi")[last])
    rms = lambda e: float(np.sqrt(np.mean(e**2)))  # noqa: E731
    return rms(dz), float(np.abs(dz).max()), rms(dpsi), float(np.abs(dpsi).max())


SOURCES = (("true", "perfect state (`true`)"), ("ekf", "EKF"), ("raw", "raw measurements"))


def estimation_tracking_table() -> str:
    """Tracking of the truth over the last 100 s per scenario and state source."""
    def cells(r: Any) -> tuple[str, str]:
        z_rms, z_max, psi_rms, psi_max = _tracking(r)
        return f"{num(z_rms)} / {num(z_max)}", f"{num(psi_rms)} / {num(psi_max)}"

    rows = [("paper preset (no disturbance, for scale)", "the QSS2 plant itself", *cells(shipped("paper")))]
    for name in ("paper_disturbed", "remus100_current"):
        for source, label in SOURCES:
            rows.append((name, label, *cells(estimation_run(name, source))))
    return table(("scenario", "state source", "depth RMS / max [m]", "heading RMS / max [rad]"), rows)


def _nis_per_dimension(r: Any) -> float:
    e = r.estimation
    return float(e.nis.sum() / e.nis_dimension.sum())


@functools.cache
def estimation_loop() -> dict[str, str]:
    """The closed loop with the truth apart (docs/estimation.md): the scenarios' settings, the
    adaptive horizon under injection, the DVL dropout, the truth's step, the loop's NIS."""
    from qsscontrol import _core

    paper = shipped("paper")
    pd = qc.Scenario.from_toml(SCENARIOS / "paper_disturbed.toml")
    rc = qc.Scenario.from_toml(SCENARIOS / "remus100_current.toml")
    out: dict[str, str] = {}
    # The scenario files' settings.
    heading_ref = pd.objective("heading").reference("psi")
    require(abs(wrapped(pd.estimation.current["direction"]["mean"] - heading_ref - math.pi / 2)) < 1e-12,
            "paper_disturbed's current flows across the final heading")
    dvl = pd.estimation.sensors["dvl"]["dropouts"][0]
    rc_speed, rc_direction = rc.estimation.current["speed"], rc.estimation.current["direction"]
    require(rc_speed["noise_std"] == 0.002 and abs(rc_direction["noise_std"] - math.pi / 180 / 20) < 1e-6,
            "remus100_current has SIMremus100.m's noise")
    require(rc_speed["time_constant"] == rc_direction["time_constant"], "one time constant T for both channels")
    out.update(
        damping=f"{100 * (pd.estimation.truth['damping_scale'] - 1):.0f} %", current=f"{pd.estimation.current['speed']['mean']:g}",
        sensors=" + ".join({"depth": "depth", "ahrs": "AHRS", "gyro": "gyro", "dvl": "DVL"}[k] for k in pd.estimation.sensors),
        dvl_lost=f"[{dvl[0]:g}, {dvl[1]:g})", dvl_seconds=f"{dvl[1] - dvl[0]:g}",
        rc_speed=f"{rc_speed['mean']:g}", rc_direction=f"{rc_direction['mean']:g}",
        rc_T=f"{rc_speed['time_constant']:g}", seed=str(pd.estimation.estimator["seed"]),
    )
    require(rc.estimation.sensors.keys() == pd.estimation.sensors.keys()
            and rc.estimation.sensors["dvl"]["dropouts"] == pd.estimation.sensors["dvl"]["dropouts"]
            and rc.estimation.estimator["seed"] == pd.estimation.estimator["seed"],
            "remus100_current has the same sensors, dropout and seed as paper_disturbed")
    out["calculations"], out["events"] = str(paper.stats["control_calculations"]), str(paper.stats["events"])
    out["events_per_s"] = fixed(paper.stats["events"] / paper.scenario.t_end, 1)
    step = _core_default("truth", "step")
    out["truth_f_per_s"] = f"{4 / step:.0f}-{8 / step:.0f}"
    # The truth's RK4 step halved: the disturbed run with the truth injected.
    halved = pd.copy()
    halved.estimation.truth = {**pd.estimation.truth, "step": pd.estimation.truth["step"] / 2}
    fine, coarse = qc.run(_with_source(halved, "true")), estimation_run("paper_disturbed", "true")
    names = coarse.state_names
    diff = np.abs(fine.x - coarse.x)
    angles_velocities = [names.index(n) for n in ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi")]
    out.update(halved_step=f"{halved.estimation.truth['step']:g}", halved_depth=num(diff[:, names.index("z")].max()),
               halved_position=num(diff[:, [names.index("x"), names.index("y")]].max()),
               halved_rest=num(diff[:, angles_velocities].max(), 1))
    require(diff[:, names.index("z")].max() < 0.01, "the RK4 local error at the truth's step is far below the sensors' noise")
    # The unperturbed truth, its true state injected: corrected (the default) and reset.
    injected = qc.run(scenario("[truth]\ndamping_scale = 1.0\n"))
    reset = qc.run(scenario('[truth]\ndamping_scale = 1.0\n[estimator]\ninjection = "reset"\n'))
    period = _core_default("estimator", "true_period")
    sparse = qc.run(scenario("[truth]\ndamping_scale = 1.0\n[estimator]\ntrue_period = 5.0\n"))
    dz = np.abs(injected.state("z") - paper.state("z"))
    dpsi = np.abs(injected.state("psi") - paper.state("psi"))
    dz_reset = np.abs(reset.state("z") - paper.state("z"))
    shortest = paper.scenario.horizon.length
    dive = (paper.t >= 10.0) & (paper.t <= 20.0)
    stern = np.abs(reset.input("delta_s")[dive])
    stern_limit = float(paper.scenario.upper[paper.input_names.index("delta_s")])
    e = injected.estimation
    share = e.requantised / (len(injected.state_names) * e.injections)
    require(dz.max() < 0.1 and dpsi.max() < 0.005, "the corrected perfect state keeps the preset's path")
    require(np.allclose(reset.horizon[1:], shortest), "with reset injection the adaptive horizon stays at its shortest")
    require(paper.horizon[dive].max() > 1.3 * shortest, "the preset's horizon grows during the dive")
    require(reset.estimation.requantised == len(reset.state_names) * reset.estimation.injections,
            "reset requantises every state at every injection")
    require(dz_reset.max() > 10 * dz.max(), "reset leaves the preset's path by far more than the correction")
    rates = [_core.default_sensor(t.get("kind", name)).rate for name, t in pd.estimation.sensors.items()]
    out["inject_hz"] = f"{min(1.0 / period, max(rates)):g}"
    out.update(
        true_period=f"{period:g}", shortest=f"{shortest:g}", preset_horizon=span(paper.horizon[dive], 2),
        preset_horizon_max=fixed(paper.horizon[dive].max(), 0), reset_stern=span(stern, 2),
        stern_limit=f"{stern_limit:.2f}",
        injected_depth=num(dz.max()), injected_heading=num(dpsi.max()),
        requantised_percent=fixed(100.0 * share, 1),
        reset_depth=num(dz_reset.max()), reset_at=f"{paper.t[np.argmax(dz_reset)]:.0f}",
        sparse_depth=num(np.abs(sparse.state("z") - paper.state("z")).max(), 1),
    )
    require(stern.max() < 0.75 * stern_limit, "with reset injection the stern plane acts less than the preset's")
    # The test's stern-plane bias (tests/test_estimation_loop.py): 150 s.
    plain = qc.run(scenario("t_end = 150.0\n"))
    biased = qc.run(scenario("t_end = 150.0\n[truth]\ninput_bias = { delta_s = 0.02 }\n"))
    out.update(biased_depth=num(np.abs(biased.state("z") - plain.state("z")).max(), 1))
    # The DVL dropout under the EKF: sigma_u before, at the end, and back within 10 %.
    for name, key in (("paper_disturbed", "pd"), ("remus100_current", "rc")):
        r = estimation_run(name, "ekf")
        e, t, u = r.estimation, r.t, r.state_names.index("u")
        before = e.sigma[(t > dvl[0] - 10) & (t < dvl[0]), u].mean()
        end = e.sigma[(t > dvl[1] - 1) & (t < dvl[1]), u].mean()
        back = t[(t >= dvl[1]) & (e.sigma[:, u] <= 1.1 * before)]
        out[f"{key}_sigma_before"], out[f"{key}_sigma_end"] = fixed(1e3 * before, 1), fixed(1e3 * end, 1)
        out[f"{key}_recovery"] = f"{back[0] - dvl[1]:.1f}"
        if key == "pd":
            v = r.state_names.index("v")
            lost = (t >= dvl[0]) & (t < dvl[1])
            out["truth_v"] = num(np.abs(r.x[lost, v]).mean())
            out["estimated_v_end"] = num(abs(e.x_model[np.flatnonzero(lost)[-1], v]), 1)
            require(abs(e.x_model[np.flatnonzero(lost)[-1], v]) < 0.25 * np.abs(r.x[lost, v]).mean(),
                    "the estimated v relaxes to the model's v = 0 during the dropout")
    require(float(out["rc_sigma_end"]) < float(out["pd_sigma_end"]) / 3, "for REMUS 100 sigma_u grows far less")
    # The heading offset of the NPS AUV II with perfect state and with the EKF: the current's yaw moment.
    offsets = {}
    for source in ("true", "ekf"):
        r = estimation_run("paper_disturbed", source)
        last = r.t >= r.t[-1] - 100.0
        offsets[source] = float(np.mean(np.abs(wrapped(r.state("psi")[last] - r.reference("heading.psi")[last]))))
    require(abs(offsets["ekf"] - offsets["true"]) < 0.25 * offsets["true"],
            "the NPS AUV II's heading offset is the same with perfect state")
    out["heading_offset"] = num(offsets["true"])
    # The loop's filter: NIS per dimension without model error, with it, and with a smaller Q.
    quiet = pd.copy()
    quiet.estimation.truth, quiet.estimation.current = None, None
    clean = qc.run(_with_source(quiet, "ekf"))
    disturbed = estimation_run("paper_disturbed", "ekf")
    e, v = disturbed.estimation, disturbed.state_names.index("v")
    nees_v = float(np.mean(((disturbed.x[1:, v] - e.x_model[1:, v]) / e.sigma[1:, v]) ** 2))
    scales = np.array([s["scale"] for s in _core.plant_descriptor("npsauv")["states"]])
    small = {}
    for factor in (0.001, 0.003):
        for seed in (7, 8):
            if factor == 0.003 and seed == 8:
                continue
            r = qc.run(_with_source(quiet, "ekf", Q=list((factor * scales) ** 2), seed=seed))
            small[(factor, seed)] = _nis_per_dimension(r)
    out.update(
        loop_updates=count(clean.estimation.nis.size), nis_clean=num(_nis_per_dimension(clean)),
        nis_disturbed=num(_nis_per_dimension(disturbed), 3), nees_v=num(nees_v),
        nis_small=num(statistics.mean([small[(0.001, 7)], small[(0.001, 8)]])),
        nis_small_seeds=f"{small[(0.001, 7)]:.3f} and {small[(0.001, 8)]:.3f}", nis_mid=num(small[(0.003, 7)]),
    )
    require(_nis_per_dimension(clean) < 0.8, "the default Q is conservative without model error")
    require(_nis_per_dimension(disturbed) > 1.0, "with model error the filter is already overconfident")
    require(nees_v > 10.0, "the unmodelled current makes the filter's v far too confident")
    require(all(0.6 < v < 1.2 for v in small.values()), "a smaller Q brings the NIS near 1 without model error")
    return Figures(out)


@functools.cache
def estimation_cost() -> list[dict[str, Any]]:
    """bench/bench_estimation.py, three alternated runs of each case."""
    return repo_module("bench/bench_estimation.py").measure(3)


def estimation_cost_table() -> str:
    labels = {"preset (no estimator)": "paper preset, no estimator",
              "disturbed, true": "paper_disturbed, `true` (inject every "
                                 f"{estimation_default('estimator', 'true_period')} s)",
              "disturbed, ekf": "paper_disturbed, EKF", "disturbed, raw": "paper_disturbed, raw"}
    rows = [(labels[r["case"]], count(r["real_time_factor"]), fixed(r["events_per_s"], 1),
             fixed(r["wall_ratio"], 1), fixed(r["events_ratio"], 1)) for r in estimation_cost()]
    return table(("run", "real-time factor", "events per simulated s", "wall ratio", "events ratio"), rows)


def estimation_events_ratio() -> str:
    """The range of the disturbed runs' events against the preset's."""
    return span([r["events_ratio"] for r in estimation_cost()[1:]], 2)


@functools.cache
def estimator_default_scale() -> str:
    """The factor of the EKF's default P0 and Q, (factor x the descriptor's state scale)^2: a short
    run with both given so must be the default's run bit for bit."""
    from qsscontrol import _core

    factor = 0.01
    scales = np.array([s["scale"] for s in _core.plant_descriptor("npsauv")["states"]])
    base = qc.Scenario.from_toml(SCENARIOS / "paper_disturbed.toml")
    base.t_end = 20.0
    default = qc.run(_with_source(base, "ekf"))
    given = qc.run(_with_source(base, "ekf", P0=list((factor * scales) ** 2), Q=list((factor * scales) ** 2)))
    require(np.array_equal(default.x, given.x) and np.array_equal(default.estimation.sigma, given.estimation.sigma),
            f"the EKF's default P0 and Q are ({factor:g} scale)^2")
    return f"{factor:g}"


# ----------------------------------------------------------------------------------- performance

@functools.cache
def load_average() -> str:
    """The 1-minute load average when the first figure was measured: other work on the cores
    slows every timing on the page."""
    return f"{os.getloadavg()[0]:.1f}"


def measured_on() -> str:
    """What a page's machine-dependent figures refer to, said once per page."""
    return f"measured on the machine that built this page ({machine()}, load average {load_average()})"


PAPER_BENCH_RUNS = 5


@functools.cache
def paper_bench() -> dict[str, str]:
    """bench/bench_paper.py in a short version (its Python part: the paper's manoeuvre and REMUS 100,
    then the controller configurations), with the figures the performance page prints."""
    bench = repo_module("bench/bench_paper.py")
    paper = quietly(lambda: bench.bench_scenario("paper", "paper", PAPER_BENCH_RUNS))
    remus = quietly(lambda: bench.bench_scenario("REMUS 100", str(SCENARIOS / "remus100.toml"), PAPER_BENCH_RUNS))
    configs = quietly(lambda: bench.configurations(3))
    out: dict[str, str] = {"runs": str(PAPER_BENCH_RUNS), "config_runs": "3"}
    for key, r in (("paper", paper), ("remus", remus)):
        med, lo, hi, s = r["median"], r["min"], r["max"], r["stats"]
        out.update({
            f"{key}_feq": fixed(med["feq_integrator"], 1), f"{key}_feq_cpu": fixed(med["feq_integrator_cpu"], 1),
            f"{key}_feq_cpu_range": f"{lo['feq_integrator_cpu']:.1f}..{hi['feq_integrator_cpu']:.1f}",
            f"{key}_feq_event_cpu": fixed(med["feq_event_cpu"], 1),
            f"{key}_rtf_cpu": count(med["rtf_cpu"]), f"{key}_rtf": count(med["rtf"]),
            f"{key}_rtf_cpu_range": f"{count(lo['rtf_cpu'])}..{count(hi['rtf_cpu'])}",
            f"{key}_cpu_spread": fixed(hi["rtf_cpu"] / lo["rtf_cpu"], 2),
            f"{key}_f_ns": f"{1e9 * med['per_f_cpu']:.0f}",
            f"{key}_py_over_core": fixed(med["python_over_core"], 3), f"{key}_py_over_core_cpu": fixed(med["python_over_core_cpu"], 3),
            f"{key}_py_ms": fixed(1e3 * (med["python_over_core"] - 1.0) * med["wall"], 2),
            f"{key}_split": f"{100 * med['qss2']:.0f} / {100 * med['control']:.0f} / {100 * med['executor']:.0f} %",
            f"{key}_events": count(s["events"]), f"{key}_integrator_events": count(s["integrator_events"]),
            f"{key}_input_events": count(s["input_events"]), f"{key}_calculations": count(s["control_calculations"]),
        })
    out["paper_ms_cpu"] = fixed(1e3 * qc.paper_scenario().t_end / paper["median"]["rtf_cpu"], 1)
    rows = []
    for c in configs:
        s = c["stats"]
        rows.append((c["label"].replace("reference: ", "the paper's series controller: "), count(s["integrator_events"]),
                     fixed(c["feq_integrator"], 1), f"{100 * c['qss2']:.0f} / {100 * c['control']:.0f} %"))
    out["config_table"] = table(("the paper's manoeuvre, controller", "integrator events",
                                 "f-equivalents per integrator event", "QSS2 / control"), rows)
    series, default = configs[-1], configs[0]
    out.update(series_feq=fixed(series["feq_integrator"], 1), series_qss2=f"{100 * series['qss2']:.0f} %",
               series_control=f"{100 * series['control']:.0f} %",
               series_integrator_events=count(series["stats"]["integrator_events"]),
               series_events=count(series["stats"]["events"]), series_f=count(series["stats"]["f_evaluations"]),
               series_qss2_f=fixed(series["feq_integrator"] * series["qss2"], 1),
               default_feq=fixed(default["feq_integrator"], 0))
    require(series["feq_integrator"] < default["feq_integrator"],
            "the paper's series controller costs fewer f-equivalents per integrator event than the default")
    # The ladder reuse: the calculations after an event of x, y or z, whose A is the last one's.
    from qsscontrol import _core

    raw = _core.run_scenario(qc.paper_scenario().to_core())
    names = list(raw["state_names"])
    reuse = int(sum(raw["events_per_state"][names.index(n)] for n in ("x", "y", "z")))
    out.update(reuse=str(reuse), reuse_share=percent(reuse / raw["control_calculations"]))
    return Figures(out)


def _child_env() -> dict[str, str]:
    """The environment of a fresh process that imports the qsscontrol this build imports (the
    installed package, or a source tree put first on PYTHONPATH), wherever that is."""
    here = str(Path(qc.__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (here, os.environ.get("PYTHONPATH", "")) if p)}


@functools.cache
def import_times() -> dict[str, str]:
    """`python -X importtime`: `import qsscontrol` and `import numpy` in fresh processes, 3 each."""
    def cumulative(module: str) -> float:
        env = _child_env()
        err = subprocess.run([sys.executable, "-X", "importtime", "-c", f"import {module}"], env=env,
                             capture_output=True, text=True, check=True).stderr
        line = [row for row in err.splitlines() if row.rstrip().endswith(f"| {module}")][-1]
        return int(line.split("|")[1]) / 1e3

    ours = [cumulative("qsscontrol") for _ in range(3)]
    numpy = [cumulative("numpy") for _ in range(3)]
    return Figures(qsscontrol=span(ours, 2, " ms"), numpy=span(numpy, 2, " ms"))


@functools.cache
def qss2_bench() -> dict[str, str]:
    """bench/bench_qss2.py: Van der Pol and Lotka-Volterra (3 runs), as its main prints them."""
    bench = repo_module("bench/bench_qss2.py")
    v = bench.van_der_pol()
    transitions, median, fastest = quietly(lambda: bench.lotka_volterra(3))
    return Figures({
        "vdp_rate": sci(v["requantizations"] / v["wall_cpp"], 2), "vdp_ms": fixed(1e3 * v["wall_cpp"], 1),
        "vdp_python": fixed(v["wall_python"] / v["wall_cpp"], 0), "vdp_scipy": fixed(v["wall_scipy"] / v["wall_cpp"], 0),
        "vdp_error": num(v["error"]), "lv_transitions": count(transitions), "lv_ns": fixed(1e9 * median, 0),
        "lv_fastest_ns": fixed(1e9 * fastest, 0),
    })


@functools.cache
def npsauv_bench() -> dict[str, str]:
    """bench/bench_npsauv.py's Python part (the C++ native figures need its compiled program):
    ns per point of f and of the Jacobian, the C++ plant from Python against plain numpy."""
    bench = repo_module("bench/bench_npsauv.py")
    numpy_plant = sys.modules["npsauv_numpy"]
    auv = qc.NpsAuv()
    x_all, u_all, _ = bench.load_reference()
    x, u = x_all[: bench.RANDOM_ROWS], u_all[: bench.RANDOM_ROWS]
    samples, big = 3, 10_000
    rows = [(x[i], u[i]) for i in range(len(x))]
    rows2d = [(x[i : i + 1], u[i : i + 1]) for i in range(len(x))]

    def each(fn: Callable[..., Any], pairs: list[Any]) -> Callable[[], None]:
        return lambda: [fn(a, b) for a, b in pairs] and None

    idx = np.arange(big) % len(x)
    xn, un = np.ascontiguousarray(x[idx]), np.ascontiguousarray(u[idx])
    f_one = bench.ns_per_point(each(auv.derivatives, rows), len(rows), samples, 0.02)
    f_vec = bench.ns_per_point(lambda: auv.derivatives(xn, un), big, samples, 0.02)
    j_one = bench.ns_per_point(each(auv.jacobian, rows), len(rows), samples, 0.02)
    np_f_one = bench.ns_per_point(each(numpy_plant.derivatives, rows2d), len(rows), samples, 0.02)
    np_f_vec = bench.ns_per_point(lambda: numpy_plant.derivatives(xn, un), big, samples, 0.02)
    np_j_one = bench.ns_per_point(each(numpy_plant.jacobian, rows2d), len(rows), samples, 0.02)
    return Figures({"f_one": f"{f_one:.0f}", "f_vec": f"{f_vec:.0f}", "j_one": f"{j_one / 1e3:.1f}", "big": count(big),
            "np_f_vec": fixed(np_f_vec / f_vec, 0), "np_f_one": fixed(np_f_one / f_one, 0),
            "np_j_one": fixed(np_j_one / j_one, 0)})


@functools.cache
def python_side() -> dict[str, str]:
    """What the Python run does around the core: a scenario's copy, the plant's sizes (median CPU
    time of 200 calls, bench_paper.py's median_cpu)."""
    from qsscontrol import _core

    median_cpu = repo_module("bench/bench_paper.py").median_cpu
    s = qc.paper_scenario()
    plant = s.to_core().plant
    copy_s = median_cpu(s.copy, 200)
    sizes = median_cpu(lambda: _core.validate_plant_config(plant), 200)
    descriptor = median_cpu(lambda: _core.plant_descriptor(plant.model, plant.variant, dict(plant.parameters)), 200)
    return Figures(copy_us=f"{1e6 * copy_s:.0f}", sizes_us=f"{1e6 * sizes:.0f}", descriptor_us=f"{1e6 * descriptor:.0f}")


# ----------------------------------------------------------------------------------- controllers

@functools.cache
def mpc_tuning() -> dict[str, str]:
    from qsscontrol.control.mpc_loop import MPC_TUNING
    from qsscontrol import _core

    steps, step = int(MPC_TUNING["horizon"]), float(MPC_TUNING["step"])
    period = float(next(r["default"] for r in _core.controller_gain_table("pid") if r["name"] == "period"))
    require(next(r["default"] for r in _core.controller_gain_table("smc") if r["name"] == "period") == period,
            "the PID and the SMC sample at the same rate")
    return Figures({"steps": str(steps), "step": f"{step:g}", "plan": f"{steps * step:g}", "baseline_hz": f"{1 / period:g}",
            "kinds": ", ".join(f'"{k}"' for k in _core.controller_kinds())})


@functools.cache
def callback_overhead() -> str:
    """CPU time per call of the C++ callback controller with a Python law that returns its input:
    what taking the GIL and calling into Python cost, the law itself doing nothing."""
    from qsscontrol import _core
    from qsscontrol.studies.comparison import npsauv_manoeuvre

    class Hold:
        def step(self, t: float, x: Any, u: Any) -> Any:
            return u

    s = npsauv_manoeuvre(100.0)
    _core.run_with_python_law(s, Hold(), 0.05)
    raw = _core.run_with_python_law(s, Hold(), 0.05)
    return fixed(1e6 * float(np.median(np.asarray(raw["update_times"]))), 1)


@functools.cache
def toolbox_pid() -> dict[str, str]:
    """tests/test_baseline_loop_toolbox.py: the toolbox's PID loop under QSS2 against SIMremus100.m."""
    t = repo_module("tests/test_baseline_loop_toolbox.py")
    e = t.max_errors(1e-4)
    data = np.loadtxt(t.DATA / "simremus100_euler.csv", delimiter=",", skiprows=1)
    theta_band = 0.02 * np.abs(data[:, t.COLUMNS.index("theta")]).max()
    bands = {"z": 0.02 * 10.0, "theta": theta_band, "psi": 0.02 * math.radians(60.0)}
    require(all(e[k] <= bands[k] for k in bands), "the PID in the toolbox's settings reproduces SIMremus100.m within 2 %")
    return Figures({"z": num(e["z"]), "theta": num(e["theta"]), "psi": num(e["psi"]), "z_band": num(bands["z"]),
            "theta_band": num(bands["theta"]), "psi_band": num(bands["psi"])})


@functools.cache
def compare_bench() -> dict[str, Any]:
    """bench/bench_compare.py's measurement: the paper-like manoeuvre on both vehicles."""
    return repo_module("bench/bench_compare.py").measure(300.0)


VEHICLES = {"npsauv": "NPS AUV II", "remus100": "REMUS 100"}


def compare_table() -> str:
    rows = []
    for vehicle, result in compare_bench().items():
        for r in result.rows:
            rows.append((
                VEHICLES[vehicle], r["controller"],
                f"{r['depth.z.iae']:.0f} / {num(r['depth.z.overshoot'])} / {fixed(r['depth.z.settling_s'], 1)}",
                f"{num(r['heading.psi.iae'], 3)} / {fixed(r['heading.psi.settling_s'], 1)}",
                f"{num(r['delta_s.travel'])} / {r['delta_s.reversals']}", r["updates"],
                f"{num(r['cpu_median_us'], 3)} / {num(r['cpu_p99_us'], 3)}", num(r["cpu_per_sim_s_us"], 3),
                f"{num(r['ratio_to_odc_per_update'])} / {num(r['ratio_to_odc_per_sim_s'])}"))
    return table(("vehicle", "controller", "depth IAE m s / overshoot m / settles s", "heading IAE rad s / settles s",
                  "stern travel rad / reversals", "updates", "CPU per update median / p99 us",
                  "CPU per simulated s us", "x ODC per update / per s"), rows)


@functools.cache
def compare_claims() -> dict[str, str]:
    """The figures of the sentences under the paper-like manoeuvre's table, and their checks."""
    results = compare_bench()
    by = {v: {r["controller"]: r for r in res.rows} for v, res in results.items()}
    nps, rem = by["npsauv"], by["remus100"]
    base = ("pid", "smc")
    out: dict[str, str] = {}
    require(all(rem["odc"]["depth.z.settling_s"] < rem[k]["depth.z.settling_s"] for k in base)
            and all(rem["odc"]["depth.z.iae"] < rem[k]["depth.z.iae"] for k in base),
            "on REMUS 100 ODC reaches the depth before PID and SMC with a smaller depth IAE")
    require(all(nps["odc"]["heading.psi.iae"] <= r["heading.psi.iae"] for r in nps.values()),
            "ODC turns with the smallest heading IAE on the NPS AUV II")
    out["rem_settle"] = fixed(rem["odc"]["depth.z.settling_s"], 0)
    out["rem_settle_base"] = " and ".join(fixed(rem[k]["depth.z.settling_s"], 0) for k in base)
    others = lambda v: [r for k, r in by[v].items() if k != "odc"]  # noqa: E731
    travel_ratio = [by[v]["odc"]["delta_s.travel"] / r["delta_s.travel"] for v in by for r in others(v)]
    out["stern_ratio"] = span(travel_ratio, 2)
    out["odc_travel"] = span([by[v]["odc"]["delta_s.travel"] for v in by], 2)
    out["odc_reversals"] = span([by[v]["odc"]["delta_s.reversals"] for v in by], 2)
    out["other_travel"] = span([r["delta_s.travel"] for v in by for r in others(v)], 2)
    out["other_reversals"] = span([r["delta_s.reversals"] for v in by for r in others(v)], 2)
    require(min(travel_ratio) > 1.5, "ODC works the stern plane harder than every other controller")
    bow = [k for k in ("delta_bs.travel", "delta_bp.travel")]
    require(all(nps["odc"].get(k, 0.0) > 0 for k in bow) and all(nps[c].get(k) is None for c in base for k in bow),
            "on the NPS AUV II ODC's bow planes move, where the baselines leave them at 0")
    out["nps_overshoot"] = num(nps["odc"]["depth.z.overshoot"])
    deg = lambda r, s: math.degrees(r[f"max_abs_{s}_rad"])  # noqa: E731
    out["nps_pitch"], out["nps_roll"] = fixed(deg(nps["odc"], "theta"), 0), fixed(deg(nps["odc"], "phi"), 0)
    out["base_pitch"] = span([deg(nps[k], "theta") for k in base], 2)
    out["base_roll"] = span([deg(nps[k], "phi") for k in base], 2)
    per_update = [by[v][k]["cpu_median_us"] / by[v]["odc"]["cpu_median_us"] for v in by for k in base]
    out["odc_vs_baseline_update"] = fixed(1 / statistics.median(per_update), 0)
    mpc = {v: by[v].get("mpc") for v in by}
    if all(mpc.values()):
        require(all(min(by[v].values(), key=lambda r: r["depth.z.iae"])["controller"] == "mpc" for v in by),
                "the MPC has the smallest depth IAE on both vehicles")
        require(all(min(by[v].values(), key=lambda r: r["depth.z.settling_s"])["controller"] == "mpc" for v in by),
                "the MPC reaches depth first on both vehicles")
        require(all(mpc[v]["depth.z.overshoot"] < 0.01 for v in by), "the MPC overshoots by millimetres")
        require(all(mpc[v]["delta_s.travel"] <= 1.5 * by[v]["pid"]["delta_s.travel"] for v in by),
                "the MPC moves its plane about as little as the PID")
        out["mpc_settle"] = " and ".join(f"{fixed(mpc[v]['depth.z.settling_s'], 0)} s" for v in by)
        out["mpc_per_update"] = span([mpc[v]["ratio_to_odc_per_update"] for v in by], 2)
        out["mpc_per_s"] = span([mpc[v]["ratio_to_odc_per_sim_s"] for v in by], 2)
        out["odc_rate"] = span([by[v]["odc"]["update_rate_hz"] for v in by], 2)
        out["mpc_rate"] = span([mpc[v]["update_rate_hz"] for v in by], 2)
        out["mpc_slower"] = span([by[v]["odc"]["real_time_factor"] / mpc[v]["real_time_factor"] for v in by], 2)
        out["mpc_rtf"] = " and ".join(f"{count(mpc[v]['real_time_factor'])}x" for v in by)
        out["odc_rtf"] = " and ".join(f"{count(by[v]['odc']['real_time_factor'])}x" for v in by)
        python_share = [results[v].runs["mpc"].stats["update_time_total_s"] / results[v].runs["mpc"].stats["wall_time_s"]
                        for v in by]
        require(min(python_share) > 0.5, "the MPC's Python and OSQP are most of its cost")
        out["mpc_share"] = span([100 * x for x in python_share], 2, " %")
    base_rtf = [by[v][k]["real_time_factor"] / by[v]["odc"]["real_time_factor"] for v in by for k in base]
    out["base_rtf"] = span(base_rtf, 2)
    return Figures(out)


# The envelope cases and the harness of scripts/compare_matrix.py, each kind timed on its own.

@functools.cache
def matrix() -> dict[str, Any]:
    cm = repo_module("scripts/compare_matrix.py")
    from qsscontrol.studies.comparison import compare

    kinds = cm.default_controllers()
    rows: list[dict[str, Any]] = []
    runs: dict[tuple[str, str], Any] = {}
    seconds = {k: 0.0 for k in kinds}
    cases = cm.cases()
    for case in cases:
        for kind in kinds:
            started = time.perf_counter()
            result = compare(case.scenario(), controllers=[kind])
            seconds[kind] += time.perf_counter() - started
            result.scenario = case.name
            rows += cm.matrix_rows(case, result)
            if kind in result.runs:
                runs[(case.name, kind)] = result.runs[kind]
    return {"kinds": kinds, "rows": rows, "runs": runs, "seconds": seconds, "cases": cases, "module": cm}


def _matrix_row(case: str, kind: str) -> dict[str, Any]:
    return next(r for r in matrix()["rows"] if r["case"] == case and r["controller"] == kind)


MATRIX_LABELS = {"paper": "paper", "box": "box", "remus100": "remus100", "paper_stuck_stern": "stern stuck at 0"}


def matrix_table() -> str:
    """The matrix's rows of the paper's manoeuvre, the box, REMUS 100 and the stuck stern plane."""
    cm = matrix()["module"]
    c = lambda v, d=3: "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else num(v, d)  # noqa: E731
    rows = []
    for r in matrix()["rows"]:
        if r["group"] == "envelope":
            continue
        flies = "yes" if r["flies"] else f"no: {r['failed']}"
        if r.get("waypoints"):
            flies += f" ({r['waypoints']})"
        if not r["flies"] and "depth" in r["failed"]:
            flies = f"no: depth ({r['depth_error_m']:.1f} m off)"
        rows.append((MATRIX_LABELS[r["case"]], r["controller"], flies,
                     f"{c(r['depth_settling_s'])} / {c(r['depth_iae_ms'])} / {c(r['depth_overshoot_m'], 2)}",
                     f"{c(r['heading_settling_s'])} / {c(r['heading_iae_rads'])}",
                     f"{r['max_pitch_deg']:.1f} / {r['max_roll_deg']:.1f}", c(cm._plane_travel(r)), r["updates"],
                     c(r["cpu_median_us"], 2)))
    return table(("case", "controller", "flies", "depth settles s / IAE m s / overshoot m", "heading settles s / IAE rad s",
                  "max pitch / roll deg", "plane travel rad", "updates", "CPU us/update"), rows)


def _envelope_cases() -> list[Any]:
    return [case for case in matrix()["cases"] if case.group == "envelope"]


def _start_and_reference(case: Any) -> dict[str, float]:
    s = qc.Scenario.from_toml(case.file)
    x0 = dict(zip(qc.NpsAuv().state_names, s.x0))
    return {"z0": x0["z"], "z_r": s.objective("depth").reference("z"), "psi0": x0["psi"],
            "psi_r": s.objective("heading").reference("psi"), "u_r": s.objective("speed").reference("u"),
            "t_end": s.t_end}


@functools.cache
def matrix_claims() -> dict[str, str]:
    """The envelope summary and the sentences under the matrix, with their checks."""
    from qsscontrol import _core
    from qsscontrol.studies.comparison_metrics import ENVELOPE_CRITERIA

    m = matrix()
    kinds = m["kinds"]
    cases = _envelope_cases()
    names = [c.name for c in cases]
    env = {(r["case"], r["controller"]): r for r in m["rows"] if r["group"] == "envelope"}
    out: dict[str, str] = {"envelope_cases": str(len(cases)), "stuck_time": f"{m['module'].STUCK_TIME:g}",
                           "pitch_limit": f"{math.degrees(ENVELOPE_CRITERIA.max_pitch):g}",
                           "roll_limit": f"{math.degrees(ENVELOPE_CRITERIA.max_roll):g}",
                           "seconds_without_mpc": fixed(sum(v for k, v in m["seconds"].items() if k != "mpc"), 0),
                           "seconds": fixed(sum(m["seconds"].values()), 0)}
    flies = {k: [n for n in names if env[(n, k)]["flies"]] for k in kinds}
    out["summary"] = ", ".join(f"{k} {len(flies[k])}/{len(names)}" for k in kinds)
    failures = {k: sorted(set(names) - set(flies[k])) for k in kinds}
    expected = {"odc": [], "pid": [], "smc": ["speed_0.6"], "mpc": ["speed_0.6"]}
    require(failures == {k: v for k, v in expected.items() if k in kinds},
            "the envelope cases' failures are speed_0.6 under the MPC and under the sliding mode")
    slow = next(c for c in cases if c.name == "speed_0.6")
    info = _start_and_reference(slow)
    window = info["t_end"] - 100.0
    for kind in ("smc", "mpc"):
        if kind not in kinds:
            continue
        run = m["runs"][("speed_0.6", kind)]
        z, t = run.state("z"), run.t
        k = int(np.searchsorted(t, window))
        out[f"{kind}_short"] = num(info["z_r"] - z[k])
        out[f"{kind}_pitch"] = fixed(env[("speed_0.6", kind)]["max_pitch_deg"], 1)
        if kind == "smc":
            out["smc_end"] = num(info["z_r"] - z[-1])
            require(np.all(np.diff(z[k:]) >= -1e-9) and z[-1] < info["z_r"], "the sliding mode closes its depth error monotonically")
    out["smc_clamp"] = f"{_core.controller_default_gains('smc', 'npsauv')['diving.error_limit3']:g}"
    out["slow_authority"] = percent((info["u_r"] / 1.5) ** 2)
    out["slow_speed"] = f"{info['u_r']:g}"
    out["slow_end"] = f"{info['t_end']:g}"
    three = [k for k in ("odc", "pid", "smc") if k in kinds]
    med = lambda key, k: statistics.median(env[(n, k)][key] for n in names)  # noqa: E731
    cm = m["module"]
    out["median_iae"] = " / ".join(f"{med('depth_iae_ms', k):.0f}" for k in three)
    out["median_travel"] = " / ".join(num(statistics.median(cm._plane_travel(env[(n, k)]) for n in names)) for k in three)
    out["median_pitch"] = " / ".join(f"{med('max_pitch_deg', k):.0f}" for k in three)
    out["median_cpu"] = " / ".join(num(med("cpu_median_us", k)) for k in three)
    rates = [m["runs"][(n, "odc")].stats["control_calculations"] / _start_and_reference(c)["t_end"]
             for n, c in zip(names, cases)]
    out["odc_rate"], out["odc_rate_median"] = span(rates, 1), fixed(statistics.median(rates), 1)
    # Wins against PID and SMC.
    facts = {c.name: _start_and_reference(c) for c in cases}
    depth_cases = [n for n in names if facts[n]["z_r"] != facts[n]["z0"]]
    turning = [n for n in names if abs(wrapped(facts[n]["psi_r"] - facts[n]["psi0"])) > 1e-9]
    best = lambda n, key: min(three, key=lambda k: env[(n, k)][key])  # noqa: E731
    depth_best = {n: best(n, "depth_iae_ms") for n in depth_cases}
    heading_best = {n: best(n, "heading_iae_rads") for n in turning}
    out["depth_wins"] = f"{sum(v == 'odc' for v in depth_best.values())} of the {len(depth_cases)}"
    out["depth_others"] = "; ".join(f"{k.upper()} in " + ", ".join(f"`{n}`" for n, v in depth_best.items() if v == k)
                                    for k in three if k != "odc" and k in depth_best.values()) or "none"
    out["heading_wins"] = f"{sum(v == 'odc' for v in heading_best.values())} of {len(turning)}"
    require(sum(v == "odc" for v in depth_best.values()) > len(depth_cases) / 2,
            "ODC has the smallest depth IAE in most envelope cases with a depth change")
    remus = {k: _matrix_row("remus100", k) for k in three}
    require(all(remus["odc"]["depth_settling_s"] < remus[k]["depth_settling_s"] for k in three if k != "odc"),
            "on REMUS 100 ODC reaches depth first")
    out["rem_settle"] = fixed(remus["odc"]["depth_settling_s"], 0)
    out["rem_settle_base"] = " and ".join(fixed(remus[k]["depth_settling_s"], 0) for k in three if k != "odc")
    box = {k: _matrix_row("box", k) for k in three}
    require(box["odc"]["heading_iae_rads"] < 0.5 * box["pid"]["heading_iae_rads"],
            "in the box ODC follows the guided heading with a fraction of the PID's heading IAE")
    out["box_odc"], out["box_pid"] = fixed(box["odc"]["heading_iae_rads"], 0), fixed(box["pid"]["heading_iae_rads"], 0)
    out["box_pid_last"] = num(box["pid"]["heading_error_rad"], 1)
    stuck = {k: _matrix_row("paper_stuck_stern", k) for k in three}
    bows = ("delta_bs_travel_rad", "delta_bp_travel_rad")
    require(all(stuck["odc"][b] > 0 for b in bows) and all(stuck[k][b] == 0 for k in three if k != "odc" for b in bows),
            "with the stern plane stuck only ODC uses the bow planes")
    stuck_run = m["runs"][("paper_stuck_stern", "odc")]
    limits = [qc.paper_scenario().upper[stuck_run.input_names.index(b.removesuffix("_travel_rad"))] for b in bows]
    require(all(np.abs(stuck_run.input(b.removesuffix("_travel_rad"))).max() >= lim - 1e-9 for b, lim in zip(bows, limits)),
            "with the stern plane stuck ODC drives both bow planes to their limits")
    out["stuck_deeper"] = fixed(min(stuck[k]["depth_error_m"] for k in three if k != "odc") - stuck["odc"]["depth_error_m"], 1)
    out["stuck_short"] = fixed(stuck["odc"]["depth_error_m"], 0)
    dives = [n for n in names if facts[n]["z_r"] > facts[n]["z0"]]
    over = {n: env[(n, "odc")]["depth_overshoot_m"] for n in dives}
    flat = [n for n, v in over.items() if v == 0.0]
    require(len(flat) < len(dives) / 4, "ODC overshoots depth in nearly every dive")
    out["overshoot_dives"] = (f"in every dive but {', '.join(f'`{n}`' for n in flat)}" if flat else "in every dive")
    worst = max(over, key=over.get)
    out["odc_overshoot_median"] = num(statistics.median(over.values()), 1)
    out["odc_overshoot_max"], out["odc_overshoot_case"] = num(over[worst]), f"`{worst}`"
    for k in ("pid", "smc"):
        theirs = {n: env[(n, k)]["depth_overshoot_m"] for n in dives}
        top = max(theirs, key=theirs.get)
        out[f"{k}_overshoot_median"] = f"{1e3 * statistics.median(theirs.values()):.0f} mm"
        out[f"{k}_overshoot_max"], out[f"{k}_overshoot_case"] = num(theirs[top]), f"`{top}`"
        require(statistics.median(theirs.values()) < 0.25 * statistics.median(over.values()),
                "the baselines overshoot far less than ODC")
    fast = [n for n in names if facts[n]["u_r"] >= 1.5]
    peak = lambda k, key: max(env[(n, k)][key] for n in fast)  # noqa: E731
    require(peak("odc", "max_pitch_deg") >= max(peak("pid", "max_pitch_deg"), peak("smc", "max_pitch_deg"))
            and peak("odc", "max_pitch_deg") <= float(out["pitch_limit"]) and peak("odc", "max_roll_deg") <= float(out["roll_limit"]),
            "ODC pitches hardest at 1.5-1.8 m/s, within the limits the guard holds")
    out["fast_odc"] = f"{peak('odc', 'max_pitch_deg'):.0f} / {peak('odc', 'max_roll_deg'):.0f}"
    out["fast_pid"] = f"{peak('pid', 'max_pitch_deg'):.0f} / {peak('pid', 'max_roll_deg'):.0f}"
    out["fast_smc"] = f"{peak('smc', 'max_pitch_deg'):.0f} / {peak('smc', 'max_roll_deg'):.0f}"
    travel = {k: statistics.median(cm._plane_travel(env[(n, k)]) for n in names) for k in three}
    out["travel_ratio"] = " and ".join(num(travel["odc"] / travel[k]) for k in ("pid", "smc"))
    turns = ["heading_+3.0", "heading_-3.0"]
    out["turn_iae_odc"] = span([env[(n, "odc")]["depth_iae_ms"] for n in turns], 2)
    out["turn_iae_base"] = span([env[(n, k)]["depth_iae_ms"] for n in turns for k in ("pid", "smc")], 2)
    cost = [env[(n, "odc")]["cpu_median_us"] / env[(n, k)]["cpu_median_us"] for n in names for k in ("pid", "smc")]
    out["cost_ratio"], out["cost_median"] = span(cost, 2), fixed(statistics.median(cost), 0)
    least = sum(min(three, key=lambda k: cm._plane_travel(env[(n, k)])) == "smc" for n in names)
    out["smc_least"] = f"{least} of {len(names)}"
    out["smc_pitch_all"] = fixed(max(env[(n, "smc")]["max_pitch_deg"] for n in names), 0)
    settles = lambda n, k: env[(n, k)]["depth_settling_s"] or math.inf  # noqa: E731
    slowest = sum(max(three, key=lambda k: settles(n, k)) == "smc" for n in dives)
    require(least > len(names) / 2 and slowest > len(dives) / 2,
            "the sliding mode is the gentlest and the slowest diver")
    out["smc_slowest"] = f"{slowest} of the {len(dives)} dives"
    return Figures(out)


@functools.cache
def mpc_design_runs() -> dict[str, str]:
    """The MPC's design choices checked in the QSS2 loop: a 2 s plan on the paper's start and on
    a slow dive, and the 5 s plan without the weight on the planes' change per step."""
    from qsscontrol.control.mpc_loop import MPC_TUNING
    from qsscontrol.studies.comparison import compare, run_outcome

    cm = matrix()["module"]
    short = {"horizon": 10, "step": 0.2}
    out: dict[str, str] = {"short_plan": f"{short['horizon'] * short['step']:g}", "short_steps": str(short["horizon"]),
                           "short_step": f"{short['step']:g}"}
    for name, criteria in (("paper", cm.PAPER_CRITERIA), ("slow_dive_30", cm.ENVELOPE_CRITERIA)):
        path = SCENARIOS / ("paper.toml" if name == "paper" else f"envelope/{name}.toml")
        result = compare(path, controllers=["mpc"], gains={"mpc": short})
        outcome = run_outcome(result.runs["mpc"], criteria)
        require(not outcome.ok, f"a {out['short_plan']} s plan fails {name}")
        out[f"short_{name}"] = fixed(outcome.depth_error, 1)
    zero = compare(SCENARIOS / "paper.toml", controllers=["mpc"], gains={"mpc": {"rate_weights": [0.0] * 6}})
    tuned = _matrix_row("paper", "mpc")
    chatter = zero.rows[0]["delta_s.travel"]
    require(chatter > 10 * tuned["delta_s_travel_rad"], "the 5 s plan without the change weight chatters")
    out["chatter"] = fixed(chatter, 0)
    out["tuned_travel"] = num(tuned["delta_s_travel_rad"])
    out["rate_weight"] = f"{MPC_TUNING['plane_rate_weight']:g}"
    return Figures(out)


@functools.cache
def scenario_controllers() -> dict[str, str]:
    """scenarios/paper_pid.toml and remus100_smc.toml against the paper-like criteria."""
    from qsscontrol.studies.comparison_metrics import PAPER_CRITERIA as c

    out: dict[str, str] = {"depth_from": f"{c.depth_from:g}", "heading_from": f"{c.heading_from:g}"}
    depth, heading, updates, walls = [], [], [], []
    for name in ("paper_pid", "remus100_smc"):
        r = qc.run(name)
        dz = np.abs(r.state("z") - r.reference("depth.z"))[r.t >= c.depth_from].max()
        dpsi = np.abs(wrapped(r.state("psi") - r.reference("heading.psi")))[r.t >= c.heading_from].max()
        require(dz <= c.depth_band and dpsi <= c.heading_band, f"{name} meets the acceptance criteria")
        depth.append(num(dz))
        heading.append(num(dpsi))
        updates.append(r.stats["control_calculations"])
        walls.append(r.stats["wall_time_s"])
    out.update(depth=" m and ".join(depth), heading=" and ".join(heading),
               updates=str(updates[0]) if updates[0] == updates[1] else " and ".join(map(str, updates)),
               wall=span(walls, 2), t_end=f"{qc.Scenario.from_toml(SCENARIOS / 'paper_pid.toml').t_end:g}")
    return Figures(out)



# ---------------------------------------------------------------------------------------- sweeps

SWEEPS = REPO / "sweeps"


def _range(values: Sequence[float]) -> str:
    return f"{min(values):g} .. {max(values):g}"


@functools.cache
def sweep_specs() -> dict[str, str]:
    """What the example specs in sweeps/ vary, read from the specs themselves."""
    from qsscontrol.studies.sweep_spec import SweepSpec

    qh = SweepSpec.from_toml(SWEEPS / "quantum_horizon.toml")
    env = SweepSpec.from_toml(SWEEPS / "envelope_map.toml")
    mc = SweepSpec.from_toml(SWEEPS / "monte_carlo_paper.toml")
    t_end = lambda spec: spec.set.get("t_end", spec.base_scenario()[0].t_end)  # noqa: E731
    speeds, rpms = env.zip["states.u.initial"], env.zip["inputs.n.initial"]
    require(all(abs(n - qc.NpsAuv.trim_rpm(u)) < 1e-6 * n for u, n in zip(speeds, rpms)),
            "envelope_map.toml starts the propeller at its trim rpm")
    dist = mc.random
    dq, T, z = dist["quantum.dq_rel"], dist["horizon.length"], dist["states.z.initial"]
    require((dq.kind, T.kind, z.kind) == ("log_uniform", "uniform", "normal"),
            "monte_carlo_paper.toml draws dQrel log-uniform, T uniform and the start depth normal")
    return Figures(
        qh_dq=_range(qh.grid["quantum.dq_rel"]), qh_T=_range(qh.grid["horizon.length"]), qh_runs=str(qh.total_runs),
        qh_t_end=f"{t_end(qh):g}", env_u=_range(speeds), env_psi=_range(env.grid["objectives[1].references[0]"]),
        env_runs=str(env.total_runs), env_t_end=f"{t_end(env):g}", mc_runs=str(mc.total_runs),
        mc_dq=f"{dq.params['low']:g} .. {dq.params['high']:g}", mc_T=f"{T.params['low']:g} .. {T.params['high']:g}",
        mc_z=f"{z.params['mean']:g} m, {z.params['std']:g} m",
        scenario_kb=f"{len(qc.paper_scenario().to_toml_string().encode()) / 1e3:.0f}")


SWEEP_BENCH_RUNS = 24


@functools.cache
def sweep_throughput() -> dict[str, str]:
    """bench/bench_sweep.py in a short version: one round of each backend on the same spec
    (SWEEP_BENCH_RUNS runs of the paper's manoeuvre), the tables compared bit for bit."""
    import logging

    from distributed import Client, LocalCluster

    from qsscontrol.studies import sweeps as sweep_module
    from qsscontrol.studies.sweep_spec import SweepSpec, plan

    bench = repo_module("bench/bench_sweep.py")
    n = SWEEP_BENCH_RUNS
    spec = SweepSpec.from_toml_string(bench.PAPER_SPEC.format(runs=n), "bench")
    short = SweepSpec.from_toml_string(bench.SHORT_SPEC.format(runs=4), "bench-short")
    shipped("paper")
    out: dict[str, str] = {"runs": str(n)}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        started = time.perf_counter()
        with sweep_module._process_pool(2) as pool:
            pool.submit(int).result()
        out["pool_start"] = fixed(time.perf_counter() - started, 1)
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            client.run(lambda: __import__("qsscontrol.studies.sweeps"))
            bench.timed(short, root / "warm-up")  # imports pyarrow and pandas, which the first sweep would pay for
            sweeps = {
                "serial": bench.timed(spec, root / "serial"),
                "processes": bench.timed(spec, root / "processes", workers=2),
                "threads": bench.timed(spec, root / "threads", workers=2, backend="threads"),
                "dask": bench.timed(spec, root / "dask", client=client),
            }
        for name in ("processes", "threads", "dask"):
            expected, got = bench.numeric_bits(sweeps["serial"].frame), bench.numeric_bits(sweeps[name].frame)
            require(expected.keys() == got.keys() and all(np.array_equal(a, got[c]) for c, a in expected.items()),
                    f"the {name} table equals the serial one bit for bit")
        batches = len(list((root / "dask" / "runs").glob("part-*.parquet")))
        started = time.perf_counter()
        plan(spec)
        plan_s = time.perf_counter() - started
    serial = sweeps["serial"]
    rows = []
    labels = {"serial": "serial", "processes": "2 processes (`--workers 2`, pool start included)",
              "threads": "2 threads (`--backend threads --workers 2`)",
              "dask": "Dask LocalCluster, 2 workers (started before)"}
    for name, x in sweeps.items():
        rows.append((labels[name], f"{x.wall_s:.2f} s", fixed(n / x.wall_s, 1), fixed(serial.wall_s / x.wall_s, 2),
                     percent(x.others)))
    out["table"] = table(("backend", f"{n} runs", "runs/s", "x serial", "others' share of the cores meanwhile"), rows)
    out.update({f"{k}_x": fixed(serial.wall_s / x.wall_s, 2) for k, x in sweeps.items()})
    core = {k: float(x.frame["timing.wall_time_s"].sum()) for k, x in sweeps.items()}
    out.update(plan_ms=fixed(1e3 * plan_s / n, 1), plan_share=percent(plan_s / serial.wall_s),
               core_serial=fixed(core["serial"], 2), core_processes=fixed(core["processes"], 2),
               core_dask=fixed(core["dask"], 2), core_share=percent(core["serial"] / serial.wall_s),
               core_ms=fixed(1e3 * core["serial"] / n, 1), batch=str(math.ceil(n / batches)))
    return Figures(out)


# ------------------------------------------------------------------------------------- scenarios

# A mistake each, as a file would make it; scenario_errors() shows what the reader says of each.
BAD_FILES = (
    '[[objectives]]\nname = "speed"\nstates = ["u"]\nreferences = [1.5]\nactuators = ["n"]\n'
    '[[objectives]]\nname = "heading"\nstates = ["psi"]\nreferences = [0.9]\nactuators = ["delta_r"]\n'
    '[[objectives]]\nname = "depth"\nstates = ["z"]\nreferences = [30.0]\nactuators = ["delta_x"]\n',
    '[horizon]\nlenght = 2.0\n',
    't_end = "300"\n',
    '[[objectives]]\nname = "speed"\nstates = ["u"]\nreferences = [1.5]\nactuators = ["n", "delta_s"]\n'
    '[[objectives]]\nname = "depth"\nstates = ["z"]\nreferences = [30.0]\nactuators = ["delta_s"]\n',
    '[states]\nz = { dq_min = -0.003 }\n',
    '[[waypoints]]\nx = 100.0\ny = 0.0\nz = -2.0\n',
    '[[objectives]]\nname = "speed"\nstates = ["u"]\nreferences = [2.5]\nactuators = ["n"]\n',
)


def result_format() -> str:
    """The format version RunResult.save writes."""
    from qsscontrol.results.run_result import FORMAT_VERSION

    return str(FORMAT_VERSION)


def scenario_errors() -> str:
    """The reader's own message for each of BAD_FILES, one line each."""
    lines = []
    for text in BAD_FILES:
        try:
            qc.Scenario.from_toml_string(text, "mine.toml")
        except qc.ScenarioError as error:
            lines.append(str(error))
        else:
            raise ClaimError(f"the scenario reader accepts a file the page shows as refused:\n{text}")
    return "\n".join(lines)


@functools.cache
def scenario_bounds() -> dict[str, str]:
    """The bounds every run keeps (the core's scenario_limits)."""
    from qsscontrol import _core

    b = _core.scenario_limits()
    return Figures(longest_run=sci(b["longest_run"]), most_samples=sci(b["most_samples"]),
                   guidance_ms=f"{1e3 * b['shortest_guidance_period']:g}")


@functools.cache
def gamma_figures() -> dict[str, str]:
    """Gamma_z,delta_s at trim: its sign change, the series' valid range, the series and the exact
    value at 30 s (qsscontrol.results.analysis, as gamma_z_stern.png draws them)."""
    from qsscontrol.results import analysis

    from qsscontrol import _core

    per_deg = math.pi / 180.0  # m/rad to m/deg
    taus = np.linspace(0.05, 30.0, 600)
    exact, crossing = analysis.gamma_z_stern(taus)
    require(crossing is not None, "Gamma_z,delta_s changes sign")
    near = np.abs(analysis.gamma_z_stern_exact(np.array([crossing - 0.3, crossing + 0.3]))) * per_deg
    A, B = _core.NpsAuv().jacobian(*analysis.trim_point())
    series30 = analysis.gamma(A, B, 30.0, A.shape[0])[8, 1] * per_deg
    exact30 = analysis.gamma_z_stern_exact(np.array([30.0]))[0] * per_deg
    require(abs(series30) > 100 * abs(exact30), "beyond its range the series grows far past the exact value")
    return Figures(crossing=f"{crossing:.3f}", near=num(near.max(), 1), limit=fixed(analysis.gamma_series_limit(), 1),
                   terms=str(A.shape[0]), series30=f"{abs(series30):.0f}", exact30=num(abs(exact30), 1))


@functools.cache
def box_figures() -> dict[str, str]:
    """scenarios/box.toml: its legs, the turns at the rudder's limit, and the switching circle's
    trade of overshoot against corner cutting."""
    from qsscontrol.results import analysis

    r = shipped("box")
    s = r.scenario
    g = s.guidance
    points = [(0.0, 0.0)] + [(w.x, w.y) for w in g.waypoints]
    legs = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:])]
    speeds = {w.speed for w in g.waypoints}
    require(len(set(round(v, 9) for v in legs)) == 1 and len(speeds) == 1, "the box's legs are alike")
    out: dict[str, str] = {"legs": str(len(legs)), "leg": f"{legs[0]:g}", "depths": ", ".join(f"{w.z:g}" for w in g.waypoints),
                           "speed": f"{speeds.pop():g}", "radius": f"{g.acceptance_radius:g}",
                           "lookahead": f"{g.lookahead:g}", "gain": f"{g.crab_gain:g}"}
    limit = s.upper[r.input_names.index("delta_r")]
    at = np.abs(r.input("delta_r")) >= 0.9 * limit
    rates, slowest, radii = [], [], []
    k = 0
    while k < len(at):
        if not at[k]:
            k += 1
            continue
        end = k
        while end < len(at) and at[end]:
            end += 1
        if r.t[end - 1] - r.t[k] > 2.0:  # a turn, not a passing touch of the limit
            yaw = np.abs(r.state("r")[k:end])
            u = r.state("u")[k:end]
            peak = int(np.argmax(yaw))
            rates.append(math.degrees(yaw[peak]))
            slowest.append(u.min())
            radii.append(u[peak] / yaw[peak])
        k = end
    out.update(turn_rate=span(rates, 2), turn_speed=span(slowest, 3), turn_radius=span(radii, 2))
    trade = []
    for radius in (8.0, 15.0, 20.0, 25.0, 30.0):
        v = s.copy()
        v.guidance.acceptance_radius = radius
        run = qc.run(v)
        reached = [w["time_s"] for w in analysis.waypoint_report(run) if w["reached"]]
        require(len(reached) == len(g.waypoints), f"the box reaches every waypoint with a {radius:g} m circle")
        largest = max(leg["max_m"] for leg in analysis.cross_track_report(run))
        x, y = run.state("x"), run.state("y")
        window = (run.t >= reached[0]) & (run.t <= reached[-1])
        inside = np.minimum.reduce([150.0 - x, x, 150.0 - y, y])[window].max()
        trade.append(f"{radius:g} m: {fixed(largest, 1)} m " + ("cut" if inside >= 0.99 * largest else "out"))
    out["trade"] = "; ".join(trade)
    return Figures(out)


@functools.cache
def envelope_figures() -> dict[str, str]:
    """The NPS AUV II's safe envelope, and who leaves it: the paper's run, the envelope cases,
    the literal horizon."""
    plant = qc.NpsAuv()
    rules = {rule[0]: rule for rule in plant.safe_envelope()}
    u_min = rules["u"][1]
    out: dict[str, str] = {"rules": str(len(rules)), "z_min": f"{rules['z'][1]:g}",
                           "pitch": f"{math.degrees(rules['theta'][2]):.0f}", "roll": f"{math.degrees(rules['phi'][2]):.0f}",
                           "u_min": f"{u_min:g}", "authority": percent((u_min / 1.5) ** 2)}
    require(not shipped("paper").stats["envelope_violations"], "the paper's run stays inside the envelope")
    m = matrix()
    require(all(not m["runs"][(c.name, "odc")].stats["envelope_violations"] for c in _envelope_cases()),
            "every envelope case stays inside the envelope")
    literal = qc.paper_scenario()
    literal.horizon.policy = "literal"
    r = qc.run(literal)
    first = {v["state"]: v for v in r.stats["envelope_violations"]}
    require("z" in first and "theta" in first, "the literal horizon breaches the surface and the pitch limit")
    out.update(surface_at=fixed(first["z"]["time"], 1), pitch_at=fixed(first["theta"]["time"], 1),
               final_z=f"{r.state('z')[-1]:.0f}")
    psi0 = next(c for c in _envelope_cases() if c.name == "psi0_6.0")
    require(_matrix_row(psi0.name, "odc")["flies"], "a start at psi = 6.0 rad turns the short way and holds depth")
    return Figures(out)


# ----------------------------------------------------------------- getting started, architecture

@functools.cache
def remus100_toolbox() -> dict[str, str]:
    """REMUS 100 against the MSS toolbox's remus100.m (tests/test_remus100.py's data and measure):
    the 216 points, and QSS2 on the toolbox's 60 s open loop in a current at three quanta."""
    t = repo_module("tests/test_remus100.py")
    x, u, current, ref = t._xdot_rows()
    got = np.array([qc.Remus100(*c).derivatives(xi, ui) for xi, ui, c in zip(x, u, current)])
    worst = float((np.abs(got - ref) / np.maximum(np.abs(ref), t.FLOOR)).max())
    data = np.loadtxt(t.DATA / "remus100_openloop.csv", delimiter=",", skiprows=1)
    times, x_ref = data[:, 0], data[:, 1:13]
    inputs = np.deg2rad([5.0, 3.0, 0.0]) + np.array([0.0, 0.0, 1300.0])  # the test's open loop
    plant = qc.Remus100(current_speed=0.5, current_direction=np.deg2rad(30.0))
    quanta = (1e-3, 1e-4, 1e-5)
    errors, z_error, where = [], 0.0, ""
    names = list(plant.state_names)
    for dq in quanta:
        r = qc.simulate(plant, x_ref[0], times[-1], dq_rel=dq, dq_min=1e-3 * dq * t.STATE_SCALES, u0=inputs,
                        sample_times=times)
        e = np.abs(r.x - x_ref)
        errors.append(float(e.max()))
        where = names[int(np.unravel_index(e.argmax(), e.shape)[1])]
        z_error = float(e[:, names.index("z")].max())
    return Figures(points=str(len(x)), worst=num(worst), errors=", ".join(sci(v, 2) for v in errors),
                   quanta=", ".join(f"{q:g}" for q in quanta), worst_state=where,
                   worst_state_end=f"{abs(x_ref[-1, names.index(where)]):.0f}", z_error=sci(z_error, 2),
                   t_end=f"{times[-1]:g}")


@functools.cache
def memory_figures() -> dict[str, str]:
    """The default memory budget on the building machine, a preset sample's size, and a 1 MB
    budget stopping an endless run (as tests/test_memory_budget.py makes it)."""
    import re

    from qsscontrol import _core

    physical = _core.physical_memory()
    try:
        _core.run_scenario(qc.paper_scenario().to_core(), 1000)
    except qc.MemoryBudgetError as error:
        sample = int(re.search(r"samples of (\d+) bytes", str(error)).group(1))  # type: ignore[union-attr]
    else:
        raise ClaimError("a 1 kB budget does not refuse the preset")
    started = time.perf_counter()
    try:
        qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 1e12, dq_rel=1e-3, dq_min=1e-6, memory_budget=10**6)
    except qc.MemoryBudgetError as error:
        seconds = time.perf_counter() - started
        found = re.search(r"\(([\d.]+) kB recorded\): a sample of (\d+) bytes", str(error))
        stopped = float(found.group(1)) * 1e3 / int(found.group(2))  # type: ignore[union-attr]
    else:
        raise ClaimError("a 1 MB budget does not stop an endless run")
    return Figures(budget=f"{physical / 4 / 1e9:.2f} GB", physical=f"{physical / 1e9:.0f} GB", sample=str(sample),
                   stopped=count(stopped), stop_ms=fixed(1e3 * seconds, 0))


@functools.cache
def record_once() -> dict[str, str]:
    """A run's record handed to numpy without a copy: the peak resident memory of a fresh process
    that records 600,001 samples of the paper's manoeuvre, against the record's size."""
    # VmHWM, the peak of this process's own memory: getrusage's ru_maxrss would start from the
    # forking parent's peak (Linux keeps it across exec), and the docs build is a large parent.
    code = (
        "import qsscontrol as qc\n"
        "def peak():\n"
        "    line = next(l for l in open('/proc/self/status') if l.startswith('VmHWM:'))\n"
        "    return 1024 * int(line.split()[1])\n"
        "s = qc.paper_scenario(); s.t_end = 1.0; qc.run(s)\n"
        "before = peak()\n"
        "s = qc.paper_scenario(); s.sample_period = s.t_end / 600000\n"
        "r = qc.run(s, memory_budget=2**31)\n"
        "size = sum(a.nbytes for a in (r.t, r.x, r.u, r.u_dot, r.horizon, r.objective_values, r.references))\n"
        "print(len(r.t), size, peak() - before)\n")
    env = _child_env()
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    samples, size, grew = (int(v) for v in out.split())
    require(grew < 1.5 * size, "the record is held once, not copied")
    return Figures(samples=count(samples), size=f"{size / 1e6:.1f} MB", grew=f"{grew / 1e6:.0f} MB",
                   ratio=fixed(grew / size, 1))


@functools.cache
def lotka_volterra_qss_solver() -> dict[str, str]:
    """Lotka-Volterra against qss-solver's published counts and errors (tests/test_qss2.py's
    data), with the curvature from the current point and from the held Jacobian."""
    from scipy.integrate import solve_ivp

    t = repo_module("tests/test_qss2.py")

    def f(_t: float, x: Any) -> list[float]:
        return [0.1 * x[0] - 0.1 * x[0] * x[1], 0.1 * x[0] * x[1] - 0.1 * x[1]]

    ref = solve_ivp(f, [0, 300], [0.5, 0.5], method="DOP853", rtol=1e-13, atol=1e-15, dense_output=True).sol
    counts, theirs, held_ratio, solver_ratio, error_ratio = [], [], [], [], []
    for dq, (count_, e1, e2) in sorted(t.QSS_SOLVER_LV.items(), reverse=True):
        runs = {}
        for mode in ("directional", "held_jacobian"):
            extra = {"second_derivative": "held_jacobian"} if mode == "held_jacobian" else {}
            r = qc.simulate(qc.LotkaVolterra(), [0.5, 0.5], 300.0, dq_rel=dq, dq_min=1e-6, **extra)
            runs[mode] = (r.requantizations, np.abs(r.x - ref(r.t).T).max(axis=0))
        counts.append(runs["directional"][0])
        theirs.append(count_)
        held_ratio += list(runs["held_jacobian"][1] / runs["directional"][1])
        error_ratio += list(runs["directional"][1] / np.array([e1, e2]))
        if dq == 1e-4:
            solver_ratio = list(runs["held_jacobian"][1] / np.array([e1, e2]))
    worst_count = max(abs(a - b) / b for a, b in zip(counts, theirs))
    low, high = t.ERROR_RATIO_RANGE
    require(worst_count <= t.COUNT_TOLERANCE and all(low <= r <= high for r in error_ratio),
            "with the directional form the event counts and errors match qss-solver's")
    require(min(solver_ratio) > 1.5, "the held-Jacobian scheme's error at dQrel = 1e-4 is more than 1.5x qss-solver's")
    return Figures(held=span(held_ratio, 2), solver=span(solver_ratio, 2), ours=" / ".join(map(str, counts)),
                   theirs=" / ".join(map(str, theirs)), within=percent(t.COUNT_TOLERANCE, 1),
                   worst_count=percent(worst_count, 2), errors=span(error_ratio, 3))


# -------------------------------------------------------------------------- own plant, development

@functools.cache
def python_plant_cost() -> dict[str, str]:
    """tests/test_python_plant_loop.py's mass-spring-damper as the C++ LinearPlant and as a
    PythonPlant under ODC for 400 s: the same events, and each run's wall time."""
    t = repo_module("tests/test_python_plant_loop.py")
    from qsscontrol import _core

    t._register("docs_linear_cpp", lambda variant, parameters: qc.LinearPlant(t.A, t.B), t.LINEAR)
    t._register("docs_linear_py", lambda variant, parameters: qc.PythonPlant(
        t.linear_f, 2, 1, jacobian=t.linear_jacobian, state_names=["p", "v"], input_names=["F"]), t.LINEAR)
    walls, events = {}, {}
    for model in ("docs_linear_cpp", "docs_linear_py"):
        scenario = t.odc_scenario(model, [0.0, 0.0], t.POSITION, t_end=400.0)
        _core.run_scenario(scenario)
        raw = _core.run_scenario(scenario)
        walls[model], events[model] = float(raw["wall_time"]), int(raw["integrator_events"])
    require(events["docs_linear_cpp"] == events["docs_linear_py"], "the Python plant's loop has the C++ plant's events")
    cpp, py = walls["docs_linear_cpp"], walls["docs_linear_py"]
    n = events["docs_linear_cpp"]
    return Figures(ratio=fixed(py / cpp, 0), events=count(n), py_s=num(py), cpp_s=num(cpp),
                   per_event_us=fixed(1e6 * (py - cpp) / n, 0))


@functools.cache
def test_suite() -> dict[str, str]:
    """The GoogleTest definitions and the cases of the tests the reliability table names, read
    from the test files (pytest's parametrisations, the fuzz tests and their examples)."""
    import re

    definitions = sum(len(re.findall(r"^TEST(?:_F|_P)?\(", p.read_text(), re.M)) for p in (REPO / "tests" / "cpp").glob("*.cpp"))
    results = repo_module("tests/test_results.py")
    cases = lambda test: len(next(m for m in test.pytestmark if m.name == "parametrize").args[1])  # noqa: E731
    fuzz = repo_module("tests/test_fuzz_scenarios.py")
    tests = (REPO / "tests" / "test_fuzz_scenarios.py").read_text().count("@FUZZ\n")
    return Figures(gtest=str(definitions), npz_damages=str(cases(results.test_load_refuses_damaged_arrays)),
                   json_damages=str(cases(results.test_load_refuses_a_damaged_json_that_still_parses)),
                   fuzz_tests=str(tests), fuzz_examples=str(fuzz.EXAMPLES), fuzz_3000=count(tests * 3000))

# The macros the pages call.
# ------------------------------------------------------------------------------------ outcome, guard

def outcome_default(key: str) -> str:
    """A default of the [outcome] table, as the schema has it."""
    return f"{getattr(qc.paper_scenario().outcome, key):g}"


@functools.cache
def run_verdict(name: str) -> str:
    """The verdict lines `qsscontrol run` prints for a shipped scenario (RunResult.outcome)."""
    return "\n".join(shipped(name).outcome().lines())


@functools.cache
def guard_climbs() -> dict[str, str]:
    """The guard's test matrix (tests/test_safe_envelope.py): climbs to 1 m below the surface and
    fast dives on both vehicles, under the defaults and with a guard that looks one horizon ahead."""
    cases_module = repo_module("tests/test_safe_envelope.py")
    lowest, breaches, one_ahead = math.inf, 0, 0
    for vehicle, z0, z_r, speed in cases_module.GUARD_CASES:
        make = cases_module._nps_manoeuvre if vehicle == "npsauv" else cases_module._remus_manoeuvre
        s = make(z0, z_r, speed)
        r = qc.run(s)
        breaches += bool(r.stats["envelope_violations"])
        if z_r < z0:
            lowest = min(lowest, float(r.state("z").min()))
        s.controller.guard_lookahead = 1.0
        one_ahead += bool(qc.run(s).stats["envelope_violations"])
    require(breaches == 0, "no case of the guard's matrix leaves the envelope under the defaults")
    require(one_ahead > 0, "a guard that looks one horizon ahead lets some case leave the envelope")
    return {"cases": str(len(cases_module.GUARD_CASES)), "breaches": str(breaches), "one_ahead": str(one_ahead),
            "lowest": f"{lowest:.2f}", "lookahead": f"{qc.paper_scenario().controller.guard_lookahead:g}"}


MACROS: tuple[Callable[..., Any], ...] = (
    machine, measured_on, require, run_verdict, guard_climbs, outcome_default,
    estimation_default, estimator_default_scale, sensor_defaults_table, filter_consistency, estimation_loop,
    estimation_tracking_table, estimation_cost_table, estimation_events_ratio,
    paper_bench, import_times, qss2_bench, npsauv_bench, python_side,
    mpc_tuning, callback_overhead, toolbox_pid, compare_table, compare_claims, matrix_table, matrix_claims,
    mpc_design_runs, scenario_controllers, sweep_specs, sweep_throughput,
    result_format, scenario_errors, scenario_bounds, gamma_figures, box_figures, envelope_figures,
    remus100_toolbox, memory_figures, record_once, lotka_volterra_qss_solver, python_plant_cost, test_suite,
)


def define_env(env: Any) -> None:
    """Registers the macros of the guide pages (called from docs/macros.py's define_env)."""
    for macro in MACROS:
        env.macro(macro)
