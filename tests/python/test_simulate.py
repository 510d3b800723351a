"""Closed-loop simulation through the module: the paper's claims on paper_corridor (as the C++
simulator test), zero-copy logs, scenarios and operators from dicts, errors."""

import numpy as np
import pytest

import phri


@pytest.fixture(scope="module")
def paper_run():
    return phri.simulate(phri.preset("paper_literal"), "paper_corridor", "healthy", seed=1)


def test_paper_corridor_reaches_the_goal(paper_run):
    log, summary = paper_run
    assert summary["termination"] == "goal_reached"
    assert summary["reached_goal"] and summary["collisions"] == 0
    assert summary["min_clearance_m"] > 0.05
    assert summary["controller_faults"] == 0
    assert 40.0 < summary["duration_s"] < 75.0
    assert summary["give_ups"] == 1  # the person gave up pushing into the second obstacle
    assert 10.0 < summary["rms_force_n"] < 60.0
    assert summary["path_length_m"] > 18.0
    assert summary["samples"] == len(log["t"])
    assert summary["max_speed"] <= 0.7 + 1e-9
    # Fig. 14-15: the control errors stay bounded.
    assert np.max(np.abs(log["u_err"])) < 0.35
    assert np.max(np.abs(log["theta_err"])) < 1.25
    assert np.sqrt(np.mean(log["u_err"] ** 2)) < 0.06
    # The summary's integrals agree with the log (rectangle rule over the applied samples: the
    # last row's command is never applied).
    assert summary["ise_u"] == pytest.approx(np.sum(log["u_err"][:-1] ** 2) * 0.1, abs=1e-12)


def test_log_columns_view_the_cpp_log_without_a_copy(paper_run):
    log, _ = paper_run
    assert list(log)[:3] == ["t", "x", "y"]
    bases = {id(a.base) for a in log.values()}
    assert len(bases) == 1  # every column views the one C++ log
    for column in log.values():
        assert column.dtype == np.float64 and not column.flags.owndata
        assert column.shape == log["t"].shape


def test_same_seed_same_run_other_seed_other_noise():
    a, sa = phri.simulate(None, "door", "healthy", seed=3, duration=8.0)
    b, sb = phri.simulate(None, "door", "healthy", seed=3, duration=8.0)
    c, _ = phri.simulate(None, "door", "healthy", seed=4, duration=8.0)
    assert sa == sb
    for name in a:
        np.testing.assert_array_equal(a[name], b[name])
    assert not np.array_equal(a["f_h"], c["f_h"])


def test_method_chooses_the_integrator():
    cvodes, sc = phri.simulate(None, "door", "healthy", sensor_noise=False, method="adams")
    runge_kutta, sr = phri.simulate(None, "door", "healthy", sensor_noise=False)
    default, _ = phri.simulate(None, "door", "healthy", sensor_noise=False,
                               method="dormand-prince")
    np.testing.assert_array_equal(default["x"], runge_kutta["x"])  # the default
    assert sc["termination"] == sr["termination"] == "goal_reached"
    assert sr["integrator_steps"] < sc["integrator_steps"]
    # The same closed loop integrated otherwise: close, not identical.
    n = min(len(cvodes["x"]), len(runge_kutta["x"]))
    assert np.max(np.abs(cvodes["x"][:50] - runge_kutta["x"][:50])) < 1e-4
    assert not np.array_equal(cvodes["x"][:n], runge_kutta["x"][:n])
    with pytest.raises(ValueError, match="method"):
        phri.simulate(None, "door", "healthy", method="rk4")


def test_operator_and_scenario_from_dicts():
    profile = phri.load_operator("healthy").to_dict()
    profile["preferred_speed"] = 0.3
    slow, _ = phri.simulate(None, "door", profile, duration=10.0, sensor_noise=False)
    fast, _ = phri.simulate(None, "door", "healthy", duration=10.0, sensor_noise=False)
    assert slow["u_wanted"].max() == pytest.approx(0.3, abs=1e-3)
    assert fast["u_wanted"].max() > 0.4
    scenario = {
        "name": "straight",
        "duration": 20.0,
        "start": {"x": 0.0, "y": 0.0, "heading_deg": 0.0},
        "goal": {"x": 4.0, "y": 0.0, "radius": 0.4},
        "map": {"walls": [[[-1.0, -1.5], [6.0, -1.5]], [[-1.0, 1.5], [6.0, 1.5]]]},
        "route": [[4.0, 0.0]],
    }
    s = phri.load_scenario(scenario)
    assert s.name == "straight" and s.route == [(4.0, 0.0)]
    _, summary = phri.simulate(None, s, "healthy")
    assert summary["reached_goal"]


def test_bad_input_raises_value_error_with_the_message():
    with pytest.raises(ValueError, match="preferred_speeed"):
        phri.load_operator({"name": "typo", "preferred_speeed": 0.3})
    with pytest.raises(ValueError, match="no_such_scenario"):
        phri.simulate(None, "no_such_scenario")
    bad = phri.preset("paper")
    bad["human.damping"] = -1.0
    with pytest.raises(ValueError, match="human.damping"):
        phri.simulate(bad, "door")
    with pytest.raises(ValueError, match="tolerance"):
        phri.simulate(None, "door", rtol=-1.0)
    with pytest.raises(TypeError):
        phri.simulate(None, 42)


def test_integrator_failure_is_runtime_error():
    # A tolerance no double can meet: CVODES gives up ("too much accuracy requested").
    with pytest.raises(RuntimeError, match="integrator failed"):
        phri.simulate(None, "door", duration=1.0, rtol=1e-300, atol=1e-300)
