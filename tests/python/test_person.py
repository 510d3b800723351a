"""Person identification through the module (as the C++ person identification test): the
healthy operator comes back from a noise-free paper_corridor log, and the result simulates."""

import numpy as np
import pytest

import phri

PERSON_COLUMNS = ["t", "u", "x", "y", "psi", "bar_angle", "f_human", "f_h", "theta_err",
                  "u_vifh"]


def relative(value, truth):
    return abs(value - truth) / abs(truth)


def test_healthy_person_recovered_from_a_noise_free_log():
    truth = phri.load_operator("healthy")
    log, summary = phri.simulate(None, "paper_corridor", truth, sensor_noise=False)
    assert summary["reached_goal"]
    start = phri.load_operator("healthy")  # every fitted parameter off by 20-40 %
    start.speed_gain *= 0.7
    start.feedforward *= 1.3
    start.reaction_time *= 1.4
    start.preferred_speed *= 0.8
    start.acceleration_time *= 1.2
    data = phri.Dataset({name: log[name] for name in PERSON_COLUMNS}, source="paper_corridor")
    result = phri.identify_person(data, scenario="paper_corridor", operator=start, name="me")
    p = result.parameters
    assert relative(p["speed_gain"]["value"], truth.speed_gain) < 0.02
    assert relative(p["reaction_time"]["value"], truth.reaction_time) < 0.03
    assert relative(p["acceleration_time"]["value"], truth.acceleration_time) < 0.02
    # No stop in the log: feedforward is held, the wanted push is what comes back.
    assert result.feedforward_held and not p["feedforward"]["estimated"]
    wanted_push = (truth.feedforward + truth.speed_gain) * truth.preferred_speed
    assert relative(result.wanted_push, wanted_push) < 0.01
    assert p["push_strength"]["identifiable"]
    assert relative(p["push_strength"]["value"], truth.push_strength) < 0.02
    assert result.force_fit_percent > 99.0
    # Each 95 % interval is value ± 1.96 σ, as in the --report file.
    gain = p["speed_gain"]
    assert gain["ci95"] == pytest.approx(
        (gain["value"] - 1.96 * gain["std"], gain["value"] + 1.96 * gain["std"]))
    assert result.simulated_force.shape == log["t"].shape
    # The controller's own admittance (f_h cos θ̃ → u_VIFH) is the paper preset's M_h, D_h.
    admittance = result.admittance_output
    assert admittance["mass"] == pytest.approx(0.1, rel=1e-3)
    assert admittance["damping"] == pytest.approx(1.0, rel=1e-3)
    # The fitted profile is an Operator that simulate() takes.
    assert result.profile.name == "me"
    _, again = phri.simulate(None, "paper_corridor", result.profile, sensor_noise=False)
    assert again["reached_goal"]
    assert again["rms_force_n"] == pytest.approx(summary["rms_force_n"], rel=0.05)


def test_missing_force_signal_is_value_error():
    data = phri.Dataset({"t": np.arange(10) * 0.1, "u": np.zeros(10)}, source="bare")
    with pytest.raises(ValueError, match="bare"):
        phri.identify_person(data)
