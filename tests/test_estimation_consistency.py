"""Consistency of the continuous-discrete EKF over 50 seeded runs.

The truth is the NPS AUV II at the paper's operating point (u = 1.1 m/s, z = 10 m, trim rpm,
planes at zero) integrated by RK4 at 0.01 s with a Wiener process noise whose intensity is the
filter's Q; the sensors are the data-sheet suite (depth, AHRS, gyros, DVL, USBL) without bias
walk (the filter does not estimate biases); the DVL loses bottom lock for 20 s. The loops run in
C++ (run_filter); Python draws the chi-square bounds from scipy.

A consistent filter has (Bar-Shalom, Li and Kirubarajan 2001, section 5.4):
- at each output time, the ensemble-average NEES times N ~ chi2(N n): inside the two-sided 95 %
  interval at about 95 % of the times (asserted: at least 90 %, the times being correlated), and
  its average over the times inside the same interval;
- the innovations white and of covariance S: the NIS summed over all updates and runs ~ chi2 of
  the summed dimensions (the innovations of different times are independent), and the per-time
  ensemble NIS inside its 95 % interval at about 95 % of the update times.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from qsscontrol import _core

RUNS = 50
DURATION = 60.0
DROPOUT = (20.0, 40.0)
# Recovery after the DVL returns: sigma_u back within 10 % of its value before the dropout.
RECOVERY_TIME = 1.0  # s (5 DVL samples)
# The least share of the times inside the 95 % bounds: 95 % expected, the times being correlated.
NEES_INSIDE = 0.9
NIS_INSIDE = 0.93


def _config(seed: int) -> "_core.FilterRunConfig":
    plant = _core.NpsAuv()
    n = plant.n_states
    x0 = np.zeros(n)
    x0[0] = 1.1
    x0[8] = 10.0
    u = np.zeros(plant.n_inputs)
    u[5] = 2500.0 * 1.1 / math.pi
    cfg = _core.FilterRunConfig()
    cfg.x0 = x0
    cfg.u = u
    ekf = _core.EkfConfig()
    ekf.x0 = x0
    # u v w (m/s)^2, p q r (rad/s)^2, x y z m^2, phi theta psi rad^2.
    ekf.P0_diagonal = np.array([0.05**2] * 3 + [0.01**2] * 3 + [1.0, 1.0, 0.25] + [0.02**2] * 3)
    # Spectral densities: accelerations of 1e-5 (m/s)^2/s and 1e-7 (rad/s)^2/s, and small
    # kinematic terms (unmodelled motion) so that P stays positive definite.
    ekf.Q_diagonal = np.array([1e-5] * 3 + [1e-7] * 3 + [1e-4] * 3 + [1e-8] * 3)
    ekf.max_step = 0.02
    cfg.ekf = ekf
    sensors = []
    for kind in _core.sensor_kinds():
        s = _core.default_sensor(kind)
        s.bias_walk = [0.0]
        if kind == "dvl":
            s.dropouts = [DROPOUT]
        sensors.append(s)
    cfg.sensors = _core.SensorSuiteConfig(sensors, seed=1000 + seed)
    cfg.duration = DURATION
    cfg.truth_step = 0.01
    cfg.output_step = 0.1
    cfg.seed = seed
    return cfg


@pytest.fixture(scope="module")
def runs() -> list:
    plant = _core.NpsAuv()
    return [_core.run_filter(plant, _config(seed)) for seed in range(RUNS)]


def _inside(values: np.ndarray, dof: np.ndarray) -> np.ndarray:
    lower = stats.chi2.ppf(0.025, RUNS * dof) / RUNS
    upper = stats.chi2.ppf(0.975, RUNS * dof) / RUNS
    return (values >= lower) & (values <= upper)


def test_average_nees_within_chi_square_bounds(runs: list) -> None:
    n = 12
    nees = np.array([r.nees for r in runs])  # (runs, times)
    anees = nees.mean(axis=0)
    inside = _inside(anees, np.full(anees.shape, n))
    print(f"ANEES: mean {anees.mean():.3f} (n = {n}), inside the 95 % bounds at "
          f"{inside.mean():.1%} of {anees.size} times")
    assert inside.mean() >= NEES_INSIDE
    lower = stats.chi2.ppf(0.025, RUNS * n) / RUNS
    upper = stats.chi2.ppf(0.975, RUNS * n) / RUNS
    assert lower <= anees.mean() <= upper


def test_nis_within_chi_square_bounds(runs: list) -> None:
    times = np.array(runs[0].update_times)
    dims = np.array(runs[0].nis_dimension)
    for r in runs:  # the same schedule in every run
        assert np.array_equal(np.array(r.update_times), times)
        assert np.array_equal(np.array(r.nis_dimension), dims)
    nis = np.array([r.nis for r in runs])
    # All updates of all runs: independent innovations, one chi-square of the summed dimensions.
    total, dof = nis.sum(), RUNS * dims.sum()
    lo, hi = stats.chi2.ppf(0.025, dof), stats.chi2.ppf(0.975, dof)
    print(f"NIS: total {total:.0f}, 95 % interval [{lo:.0f}, {hi:.0f}] for {dof} degrees of freedom; "
          f"mean NIS / dimension {total / dof:.4f}")
    assert lo <= total <= hi
    inside = _inside(nis.mean(axis=0), dims)
    print(f"ensemble NIS inside its 95 % bounds at {inside.mean():.1%} of {times.size} update times")
    assert inside.mean() >= NIS_INSIDE


def test_recovers_after_the_dvl_dropout(runs: list) -> None:
    times = np.array(runs[0].times)
    sigma_u = np.array([r.sigmas[:, 0] for r in runs]).mean(axis=0)
    before = sigma_u[np.searchsorted(times, DROPOUT[0]) - 1]
    during = sigma_u[np.searchsorted(times, DROPOUT[1]) - 1]
    assert during > 3.0 * before  # the filter knows it has lost the DVL
    after = times >= DROPOUT[1]
    recovered = times[after & (sigma_u <= 1.1 * before)]
    assert recovered.size > 0
    print(f"sigma_u {before:.4f} m/s before, {during:.4f} during; back within 10 % "
          f"{recovered[0] - DROPOUT[1]:.2f} s after the DVL returns")
    assert recovered[0] - DROPOUT[1] <= RECOVERY_TIME
    # And the errors are consistent with it: after recovery, the ensemble NEES averaged over the
    # remaining times lies within the 95 % bounds of one time (the average of correlated
    # samples varies less than one sample, so this is a valid, conservative 95 % test).
    nees = np.array([r.nees for r in runs]).mean(axis=0)
    late = times >= DROPOUT[1] + RECOVERY_TIME
    lower = stats.chi2.ppf(0.025, RUNS * 12) / RUNS
    upper = stats.chi2.ppf(0.975, RUNS * 12) / RUNS
    print(f"ANEES after recovery: {nees[late].mean():.3f} over {late.sum()} times, bounds [{lower:.2f}, {upper:.2f}]")
    assert lower <= nees[late].mean() <= upper


def test_seeded_runs_are_bit_identical_and_seeds_differ() -> None:
    plant = _core.NpsAuv()
    a = _core.run_filter(plant, _config(3))
    b = _core.run_filter(plant, _config(3))
    c = _core.run_filter(plant, _config(4))
    assert np.array_equal(a.errors, b.errors) and a.nis == b.nis
    assert not np.array_equal(a.errors, c.errors)


# Bias random walks of the run with estimated biases, per sensor kind.
BIAS_WALKS = {
    "depth": 1e-3,  # m/sqrt(s): 5 mm over 30 s
    "gyro": 1e-5,  # rad/s/sqrt(s): 5e-5 rad/s over 30 s, ~ the white noise
}
BIAS_DURATION = 30.0  # s: keeps the module's run time near 20 s


def _bias_config(seed: int) -> "_core.FilterRunConfig":
    """_config with BIAS_WALKS on their sensors and the biases estimated as extra states."""
    cfg = _config(seed)
    sensors = cfg.sensors.sensors
    for s in sensors:
        if s.kind in BIAS_WALKS:
            s.bias_walk = [BIAS_WALKS[s.kind]]
    cfg.sensors = _core.SensorSuiteConfig(sensors, seed=1000 + seed)
    cfg.estimate_biases = True
    cfg.bias_P0 = 1e-8
    cfg.duration = BIAS_DURATION
    return cfg


def test_consistent_with_estimated_sensor_biases() -> None:
    """The same scenario with bias random walks on the depth sensor and the gyros, the biases
    estimated as extra states (their Q the walks' intensities): NEES over 16 states and NIS."""
    plant = _core.NpsAuv()
    results = [_core.run_filter(plant, _bias_config(seed)) for seed in range(RUNS)]
    n = results[0].state_dimension
    assert n == 16 and results[0].state_names[12:] == ["bias.depth.z", "bias.gyro.p", "bias.gyro.q", "bias.gyro.r"]
    anees = np.array([r.nees for r in results]).mean(axis=0)
    inside = _inside(anees, np.full(anees.shape, n))
    dims = np.array(results[0].nis_dimension)
    nis = np.array([r.nis for r in results])
    total, dof = nis.sum(), RUNS * dims.sum()
    lo, hi = stats.chi2.ppf(0.025, dof), stats.chi2.ppf(0.975, dof)
    print(f"with biases: ANEES mean {anees.mean():.3f} (n = {n}), inside at {inside.mean():.1%}; "
          f"NIS total {total:.0f} in [{lo:.0f}, {hi:.0f}]")
    assert inside.mean() >= NEES_INSIDE
    assert lo <= total <= hi
