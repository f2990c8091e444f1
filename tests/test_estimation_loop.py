"""Truth and model apart in the closed loop: the truth is its own plant (perturbed, in a
current, RK4), the sensors sample it and the EKF's estimate is injected into the controller's
QSS2 model at every measurement. The scenario tables and their errors, seeds, and the paper's
manoeuvre under the disturbed scenario with the EKF in the loop."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import qsscontrol
from qsscontrol.scenario.schema import ScenarioError

# The paper's manoeuvre turns to 0.9 rad: a cross current flows at right angles to that.
CROSS = 0.9 + math.pi / 2

DISTURBED = f"""
t_end = 300.0

[truth]
damping_scale = 1.2

[current]
speed = 0.3
direction = {CROSS!r}

[sensors.depth]
[sensors.ahrs]
[sensors.gyro]
[sensors.dvl]
dropouts = [[150.0, 210.0]]

[estimator]
source = "ekf"
seed = 7
"""


def _scenario(text: str) -> qsscontrol.Scenario:
    return qsscontrol.Scenario.from_toml_string(text, "test.toml")


def _last_100_s(result: qsscontrol.RunResult) -> tuple[float, float]:
    """Largest |z - z_r| and |psi - psi_r| (wrapped) over the last 100 s, on the truth."""
    last = result.t >= result.t[-1] - 100.0
    z = np.abs(result.state("z")[last] - result.reference("depth.z")[last])
    psi_error = result.state("psi")[last] - result.reference("heading.psi")[last]
    psi = np.abs(np.angle(np.exp(1j * psi_error)))
    return float(z.max()), float(psi.max())


@pytest.fixture(scope="module")
def disturbed_run() -> qsscontrol.RunResult:
    return qsscontrol.run(_scenario(DISTURBED))


def test_default_is_the_paper_loop() -> None:
    # No estimation table: one QSS2 simulation is plant and model; nothing else is recorded, and
    # the run is the one the README's performance table measured before the estimation loop
    # existed (1842 control calculations, 3683 events).
    result = qsscontrol.run("paper")
    assert result.estimation is None
    assert not qsscontrol.paper_scenario().estimation.enabled()
    assert result.stats["control_calculations"] == 1842
    assert result.stats["events"] == 3683


def test_ekf_in_the_loop_converges_under_the_disturbed_scenario(disturbed_run: qsscontrol.RunResult) -> None:
    r = disturbed_run
    assert r.estimation is not None and r.estimation.source == "ekf"
    depth, heading = _last_100_s(r)
    print(f"disturbed, ekf: max |z - z_r| {depth:.3f} m, max |psi - psi_r| {heading:.4f} rad over the last 100 s")
    assert depth < 0.5
    assert heading < 0.03
    # The truth is apart from the model: the current pushes the truth sideways, the model
    # (no current) only knows it through the estimate.
    e = r.estimation
    assert e.x_model.shape == r.x.shape and e.sigma.shape == r.x.shape
    assert not np.array_equal(e.x_model, r.x)
    # Every update injected the estimate; no DVL sample inside its dropout.
    dvl = e.sensor_names.index("dvl")
    dvl_times = e.measurement_times[e.measurement_sensors == dvl]
    assert not np.any((dvl_times >= 150.0) & (dvl_times < 210.0))
    assert e.injections == len(e.update_times) > 0


def test_dvl_dropout_grows_sigma_u_and_it_recovers(disturbed_run: qsscontrol.RunResult) -> None:
    e, t = disturbed_run.estimation, disturbed_run.t
    assert e is not None
    u = disturbed_run.state_names.index("u")
    before = e.sigma[(t > 140) & (t < 150), u].mean()
    end_of_dropout = e.sigma[(t > 209) & (t < 210), u].mean()
    assert end_of_dropout > 2 * before
    # Back within 10 % of its value before the dropout, and how soon (reported in the README).
    after = (t >= 210.0) & (e.sigma[:, u] <= 1.1 * before)
    recovery = float(t[after][0] - 210.0)
    print(f"sigma_u {before:.4f} m/s before the dropout, {end_of_dropout:.4f} at its end; recovered in {recovery:.2f} s")
    assert recovery < 2.0


def test_seeded_runs_repeat_and_another_seed_differs() -> None:
    short = DISTURBED.replace("t_end = 300.0", "t_end = 20.0")
    a = qsscontrol.run(_scenario(short))
    b = qsscontrol.run(_scenario(short))
    assert a.estimation is not None and b.estimation is not None
    assert np.array_equal(a.x, b.x) and np.array_equal(a.u, b.u)
    assert np.array_equal(a.estimation.measurement_values, b.estimation.measurement_values)
    c = qsscontrol.run(_scenario(short.replace("seed = 7", "seed = 8")))
    assert c.estimation is not None
    assert c.estimation.measurement_times.shape == a.estimation.measurement_times.shape
    assert not np.array_equal(c.estimation.measurement_values, a.estimation.measurement_values)


def test_toml_round_trip_keeps_the_tables() -> None:
    s = _scenario(DISTURBED)
    again = qsscontrol.Scenario.from_toml_string(s.to_toml_string(), "again.toml")
    assert again.estimation == s.estimation
    assert again.estimation.sensors["dvl"]["dropouts"] == [(150.0, 210.0)]


@pytest.mark.parametrize(
    ("change", "key", "message"),
    [
        ("[estimator]\nsource = \"ekf\"\nQ = [-1.0]", "estimator.Q[0]", "variance"),
        ("[sensors.sonar]\n", "sensors.sonar", "unknown sensor"),
        ("[sensors.dvl]\nrate = 0.0", "sensors.dvl.rate", "> 0"),
        ("[sensors.dvl]\nstates = [\"u\", \"v\", \"omega\"]", "sensors.dvl.states", "no state 'omega'"),
        ("[truth]\ndamping_scale = -1.0", "truth.damping_scale", "> 0"),
        ("[truth]\ninput_bias = { rudder = 0.1 }", "truth.input_bias.rudder", "no input 'rudder'"),
        ("[estimator]\nsource = \"oracle\"", "estimator.source", "unknown source"),
        ("[estimator]\nsource = \"ekf\"", "estimator.source", "needs at least one"),
        ("[current]\nspeed = { initial = 0.2, nois_std = 0.1 }", "current.speed.nois_std", "unknown key"),
    ],
)
def test_bad_configuration_names_the_key(change: str, key: str, message: str) -> None:
    with pytest.raises(ScenarioError, match=message) as error:
        _scenario("t_end = 10.0\n" + change).validate()
    assert error.value.key == key


def test_an_unperturbed_truth_follows_the_paper_run() -> None:
    # Truth = the model's plant, by RK4 at 0.01 s, its state injected every 0.05 s over the whole
    # manoeuvre under the default settings: the truth's trajectory is the QSS2 run's to within
    # the loop's quantisation (dQ = 3 cm at 30 m depth), which a wrong input (timing, order, a
    # missed ramp) would not be. The injection moves the states without requantising those it
    # leaves inside their band, so the held Jacobian (and with it the adaptive horizon) stays
    # what the events made it.
    plain = qc_run("")
    truth = qc_run("[truth]\ndamping_scale = 1.0\n")
    assert truth.estimation is not None and truth.estimation.source == "true"
    assert truth.estimation.injections == 5999
    assert np.abs(truth.state("z") - plain.state("z")).max() < 0.1
    assert np.abs(truth.state("psi") - plain.state("psi")).max() < 0.005
    # Most injections leave every state in its band: far fewer requantisations than states
    # injected.
    assert truth.estimation.requantised < 0.05 * 12 * truth.estimation.injections
    # A stern-plane bias of 0.02 rad in the truth moves its depth by more than three times the
    # tolerance above: the comparison tells a faithful loop from a disturbed one.
    biased = qc_run("t_end = 150.0\n[truth]\ninput_bias = { delta_s = 0.02 }\n")
    assert np.abs(biased.state("z") - plain.state("z")[: len(biased.t)]).max() > 0.3


def test_injection_reset_requantises_every_state_at_every_injection() -> None:
    reset = qc_run('t_end = 20.0\n[truth]\ndamping_scale = 1.0\n[estimator]\ninjection = "reset"\n')
    assert reset.estimation is not None
    assert reset.estimation.injections == 399
    assert reset.estimation.requantised == 12 * reset.estimation.injections
    with pytest.raises(ScenarioError, match="unknown injection") as error:
        _scenario('t_end = 10.0\n[estimator]\ninjection = "restart"\n').validate()
    assert error.value.key == "estimator.injection"


def qc_run(text: str) -> qsscontrol.RunResult:
    return qsscontrol.run(_scenario(text))


def test_the_safe_envelope_is_checked_on_the_truth() -> None:
    """With the truth apart, the envelope is the vehicle's: a stern plane biased 0.1 rad up in the
    truth (unknown to the controller's model) breaches the surface from a 0.15 m start. The
    violation is found at one of the truth's own RK4 steps (multiples of 0.01 s), and its state
    is the truth's there: between the last sample above the surface and the first below it."""
    s = qsscontrol.Scenario.from_toml_string(DISTURBED.replace("t_end = 300.0", "t_end = 30.0"))
    names = list(qsscontrol._core.NpsAuv().state_names)
    z = names.index("z")
    x0 = list(s.x0)
    x0[z] = 0.15
    s.x0 = x0
    for objective in s.objectives:
        if "z" in objective.states:
            objective.references[objective.states.index("z")] = 0.15
    s.estimation.truth["input_bias"] = {"delta_s": -0.1}
    result = qsscontrol.run(s)
    surface = [v for v in result.stats["envelope_violations"] if v["state"] == "z"]
    assert len(surface) == 1, result.stats["envelope_violations"]
    v = surface[0]
    assert v["value"] < 0 and v["x"][z] == v["value"]
    steps = v["time"] / 0.01
    assert abs(steps - round(steps)) < 1e-6
    below = np.flatnonzero(result.x[:, z] < 0)
    assert below.size > 0
    first = below[0]
    assert result.t[first - 1] < v["time"] <= result.t[first]
    assert np.all(result.x[: first, z] >= 0)


def test_a_result_file_without_the_requantised_count_loads(tmp_path: Path) -> None:

    r = qc_run("t_end = 5.0\n[truth]\ndamping_scale = 1.0\n")
    npz, meta = r.save(tmp_path / "run")
    data = json.loads(meta.read_text())
    assert data["estimation"]["requantised"] == r.estimation.requantised
    del data["estimation"]["requantised"]
    meta.write_text(json.dumps(data))
    back = qsscontrol.RunResult.load(tmp_path / "run")
    assert back.estimation is not None and back.estimation.requantised is None
    assert back.estimation.injections == r.estimation.injections
