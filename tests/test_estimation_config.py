"""The estimation's configuration errors name the key, and the NPS AUV II in a current is npsauv.m
when the current is zero (through the Python binding; the plain model is checked against the
toolbox's values in tests/test_npsauv.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from qsscontrol import _core

DATA = Path(__file__).parent / "data"


def _nps() -> tuple[list[str], list[bool]]:
    names = list(_core.NpsAuv().state_names)
    return names, [name in ("phi", "theta", "psi") for name in names]


def _suite(sensor: "_core.SensorConfig", names: list[str] | None = None, angles: list[bool] | None = None) -> None:
    n, a = _nps()
    _core.SensorSuite(_core.SensorSuiteConfig([sensor], 0), names or n, angles or a)


def test_sensor_rate_zero_names_the_key() -> None:
    s = _core.default_sensor("dvl")
    s.rate = 0.0
    with pytest.raises(ValueError, match=r"sensors\.dvl\.rate must be finite and > 0"):
        _suite(s)


def test_negative_noise_names_the_key_and_the_channel() -> None:
    s = _core.default_sensor("ahrs")
    s.noise_std = [0.001, 0.001, -0.01]
    with pytest.raises(ValueError, match=r"sensors\.ahrs\.noise_std\[2\] must be finite and >= 0"):
        _suite(s)
    s = _core.default_sensor("depth")
    s.bias_walk = [-1e-3]
    with pytest.raises(ValueError, match=r"sensors\.depth\.bias_walk must be finite and >= 0"):
        _suite(s)


def test_unknown_sensor_lists_the_known_ones() -> None:
    s = _core.SensorConfig()
    s.kind = "lidar"
    with pytest.raises(ValueError, match=r"sensors\.lidar: unknown sensor 'lidar'; known sensors: depth, ahrs, gyro, dvl, usbl"):
        _suite(s)
    with pytest.raises(ValueError, match=r"sensors\.lidar: unknown sensor"):
        _core.default_sensor("lidar")


def test_sensor_of_a_state_the_plant_does_not_have() -> None:
    vdp = _core.VanDerPol()
    names = list(vdp.state_names)
    with pytest.raises(ValueError, match=r"sensors\.usbl\.states: the plant has no state 'x'"):
        _suite(_core.default_sensor("usbl"), names, [False] * len(names))
    s = _core.default_sensor("dvl")
    s.states = ["u", "v", "omega"]
    with pytest.raises(ValueError, match=r"sensors\.dvl\.states: the plant has no state 'omega'"):
        _suite(s)


def test_current_and_filter_errors_name_the_key() -> None:
    c = _core.OceanCurrentConfig()
    c.mode = _core.OceanCurrentConfig.Mode.GAUSS_MARKOV
    c.speed = _core.GaussMarkovConfig(initial=0.3, mean=0.3, time_constant=10.0, noise_std=-0.002)
    with pytest.raises(ValueError, match=r"current\.speed\.noise_std must be finite and >= 0"):
        _core.OceanCurrent(c)
    plant = _core.NpsAuv()
    cfg = _core.EkfConfig()
    cfg.x0 = np.zeros(12)
    cfg.P0_diagonal = np.ones(12)
    q = np.ones(12)
    q[7] = -1e-3
    cfg.Q_diagonal = q
    with pytest.raises(ValueError, match=r"estimator\.Q\[7\] is a variance and must be >= 0"):
        _core.Ekf(plant, cfg)


def test_zero_current_is_npsauv_bit_for_bit_at_the_reference_points() -> None:
    rows = np.loadtxt(DATA / "npsauv_xdot.csv", delimiter=",", skiprows=1)
    assert rows.shape == (216, 31)
    plain = _core.NpsAuv()
    zero = _core.npsauv_in_current(0.0, 0.7, 0.0)
    compared = 0
    for row in rows:
        x = row[:12]
        u = row[12:18].copy()
        u[[3, 4]] = u[[4, 3]]  # the CSV's toolbox order (bp before bs) to the paper's
        try:
            a = plain.derivatives(x, u)
        except ValueError:
            with pytest.raises(ValueError):
                zero.derivatives(x, u)
            continue
        assert np.array_equal(a, zero.derivatives(x, u))
        for pa, pz in zip(plain.jacobian(x, u), zero.jacobian(x, u)):
            assert np.array_equal(pa, pz)
        compared += 1
    assert compared > 200


def test_a_cross_current_turns_into_sway_relative_to_the_water() -> None:
    # Heading north in a 0.3 m/s current towards the east, at rest relative to the water in
    # sway: v = 0.3 m/s is the water's sway, so the cross-flow sway force vanishes and the
    # accelerations equal those of still water with v = 0.
    still = _core.NpsAuv()
    cross = _core.npsauv_in_current(0.3, math.pi / 2)
    x = np.zeros(12)
    x[0], x[8] = 1.1, 10.0
    u = np.zeros(6)
    u[5] = 2500 * 1.1 / math.pi
    xc = x.copy()
    xc[1] = 0.3
    np.testing.assert_array_equal(cross.derivatives(xc, u)[:6], still.derivatives(x, u)[:6])
    assert cross.derivatives(xc, u)[7] == pytest.approx(0.3, abs=1e-15)  # carried east
