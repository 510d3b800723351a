"""Robot identification through the module: the recovery checks and the Wall3 comparison of the
C++ tests, the golden values of datasets/p3at_synthetic, arrays in and out, errors."""

import json

import numpy as np
import pytest

import phri
from conftest import SOURCE_DIR, WALL3_MAP

P3AT = np.array([0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865])  # the paper's Pioneer 3AT
MAIN = [0, 1, 3, 5]  # φ1, φ2, φ4, φ6: determined by any log that excites u and ω


def synthetic(seed, noise_u=0.0, noise_omega=0.0, delay=0.0, duration=60.0,
              excitation="steps"):
    return phri.generate_robot_log(excitation=excitation, seed=seed, noise_u=noise_u,
                                   noise_omega=noise_omega, delay=delay, duration=duration,
                                   u_mean=0.35, u_amplitude=0.35)


def test_generated_log_is_the_paper_robot():
    ds = synthetic(1, duration=5.0)
    assert {"t", "u_ref", "omega_ref", "u", "omega", "x", "y", "psi"} <= set(ds.keys())
    assert len(ds) == 51 and ds["t"][1] == pytest.approx(0.1)


def test_noise_free_log_recovers_all_six_parameters():
    result = phri.identify(synthetic(1), start=[1.0, 1.0, 0.0, 1.0, 0.0, 1.0])
    assert result.success and result.termination == "CONVERGENCE"
    np.testing.assert_allclose(result.phi, P3AT, rtol=0.005)
    assert result.fit_percent["u"] > 99.9 and result.fit_percent["omega"] > 99.9
    assert result.fit_percent["u"] > result.equation_error["fit_percent"]["u"]


def test_noisy_log_main_parameters_inside_three_sigma():
    result = phri.identify(synthetic(7, 0.005, 0.01),
                           validate=[synthetic(8, 0.005, 0.01, duration=40.0,
                                               excitation="chirp")])
    assert result.success
    for i in MAIN:
        assert abs(result.phi[i] - P3AT[i]) / P3AT[i] < 0.02, f"phi{i + 1}"
        assert abs(result.phi[i] - P3AT[i]) < 3.0 * result.sigma[i], f"phi{i + 1}"
        lower, upper = result.ci95[i]
        assert lower < result.phi[i] < upper
    assert result.validation_fit_percent["u"] > 95.0
    assert result.validation_fit_percent["omega"] > 95.0
    assert result.output_sigma[0] == pytest.approx(0.005, abs=0.001)
    assert result.output_sigma[1] == pytest.approx(0.01, abs=0.002)
    assert result.not_identifiable == []
    assert result.correlation.shape == (6, 6)
    np.testing.assert_allclose(np.diag(result.correlation), 1.0, atol=1e-12)


def test_known_delay_is_recovered():
    result = phri.identify(synthetic(3, 0.005, 0.01, delay=0.2, duration=40.0), delay="auto")
    assert result.delay_estimated
    assert result.delay == pytest.approx(0.2, abs=0.02)  # a fifth of a sample
    assert result.delay_scan.shape[1] == 2 and len(result.delay_scan) > 3


def test_fixed_parameters_stay_fixed():
    result = phri.identify(synthetic(5, 0.005, 0.01, duration=30.0), fix=["phi3", "phi5"],
                           start=[0.3, 0.3, 0.01, 1.0, 0.02, 1.0])
    assert result.phi[2] == 0.01 and result.phi[4] == 0.02
    assert result.fixed == [False, False, True, False, True, False]
    assert np.isnan(result.sigma[2]) and np.isnan(result.ci95[4]).all()


def test_omega_never_excited_is_reported_not_identifiable():
    ds = phri.generate_robot_log(duration=30.0, noise_u=0.005, omega_mean=0.0,
                                 omega_amplitude=0.0)
    result = phri.identify(ds)
    assert {"phi2", "phi3", "phi5", "phi6"} <= set(result.not_identifiable)
    assert "phi1" not in result.not_identifiable
    assert np.isnan(result.sigma[1]) and np.isfinite(result.sigma[0])
    assert np.isinf(result.condition_number)
    assert "NOT IDENTIFIABLE" in result.report()
    assert result.to_dict()["phi_std"][1] is None


def test_golden_values_of_the_bundled_synthetic_logs():
    """docs/identification.md, "Example with known answers": the documented estimate."""
    folder = SOURCE_DIR / "datasets/p3at_synthetic"
    result = phri.identify(str(folder / "estimation.csv"),
                           validate=str(folder / "validation.csv"), delay="auto")
    np.testing.assert_allclose(result.phi, [0.4074, 0.2955, -0.0297, 0.9972, 0.0049, 0.9841],
                               atol=6e-4)
    assert result.delay == pytest.approx(0.148, abs=0.0015)
    assert result.fit_percent["u"] == pytest.approx(96.4, abs=0.06)
    assert result.fit_percent["omega"] == pytest.approx(97.9, abs=0.06)
    assert result.validation_fit_percent["u"] == pytest.approx(97.1, abs=0.06)


def test_arrays_files_and_datasets_give_the_same_fit(tmp_path):
    ds = synthetic(11, 0.005, 0.01, duration=20.0)
    path = tmp_path / "log.csv"
    ds.to_csv(str(path))
    arrays = {name: np.array(ds[name]) for name in ["t", "u_ref", "omega_ref", "u", "omega"]}
    from_dataset = phri.identify(ds)
    from_file = phri.identify(path)  # os.PathLike
    from_arrays = phri.identify(arrays)
    np.testing.assert_array_equal(from_dataset.phi, from_file.phi)
    np.testing.assert_array_equal(from_dataset.phi, from_arrays.phi)
    # The simulated velocities view the result (no copy) and match the measured ones closely.
    simulated = from_dataset.experiments[0].simulated
    assert simulated.shape == (len(ds), 2) and not simulated.flags.owndata
    assert np.sqrt(np.mean((simulated[:, 0] - ds["u"]) ** 2)) < 0.01


def test_dataset_views_share_memory_and_round_trip_exactly(tmp_path):
    ds = synthetic(2, 0.005, 0.01, duration=10.0)
    u1, u2 = ds["u"], ds["u"]
    assert np.shares_memory(u1, u2) and not u1.flags.owndata  # views of the C++ Dataset
    path = tmp_path / "round.csv"
    ds.to_csv(str(path))
    back = phri.load_dataset(str(path))
    for name in ds.keys():
        np.testing.assert_array_equal(back[name], ds[name])  # bit-identical doubles
    del ds
    assert u1.sum() == pytest.approx(back["u"].sum())  # the view kept the data alive


def test_to_config_puts_phi_into_a_configuration():
    result = phri.identify(synthetic(4, 0.005, 0.01, duration=20.0))
    config = result.to_config()
    np.testing.assert_array_equal(config.phi, result.phi)
    assert config["human.mass"] == phri.preset("paper")["human.mass"]
    base = phri.preset("paper")
    base["human.mass"] = 0.3
    assert result.to_config(base)["human.mass"] == 0.3
    assert json.loads(result.to_json())["phi"] == pytest.approx(list(result.phi))


def test_wall3_beats_the_published_parameters(wall3_path):
    ds = phri.load_dataset(wall3_path, map=WALL3_MAP)
    assert len(ds) == 502
    result = phri.identify(ds, baselines={
        "author": [0.2048, 0.1495, 0.00056, 0.9991, 0.4137, 0.9704],
        "readme_ls": [0.189, 0.160, -0.0003, 1.033, 0.406, 1.089]})
    assert result.success
    for name, baseline in result.baselines.items():
        assert baseline["ok"], name
        for output in ("u", "omega"):
            assert result.fit_percent[output] >= baseline["fit_percent"][output], name
    for output in ("u", "omega"):
        assert result.fit_percent[output] >= result.equation_error["fit_percent"][output]
    report = result.to_dict()
    for key in ("phi", "phi_std", "ci95", "correlation", "fit_percent",
                "validation_fit_percent", "delay_s", "termination", "baselines"):
        assert key in report
    assert any("padded" in note or "command" in note for note in ds.notes)


def test_bad_input_raises_value_error_with_the_cpp_message(tmp_path):
    with pytest.raises(ValueError, match="phi7"):
        phri.identify(synthetic(1, duration=5.0), fix="phi7")
    with pytest.raises(ValueError, match="missing.csv"):
        phri.identify(str(tmp_path / "missing.csv"))
    bad = tmp_path / "bad.csv"
    bad.write_text("t,u_ref,omega_ref,u,omega\n0,0,0,0,0\n0.1,0,0,abc,0\n")
    with pytest.raises(ValueError, match="bad.csv"):
        phri.identify(str(bad))
    with pytest.raises(ValueError, match="increasing"):
        phri.Dataset({"t": [0.0, 0.2, 0.1], "u": [0.0, 0.0, 0.0]})
    too_short = {"t": [0.0, 0.1], "u_ref": [0.1, 0.1], "omega_ref": [0.0, 0.0],
                 "u": [0.0, 0.0], "omega": [0.0, 0.0]}
    with pytest.raises(ValueError):
        phri.identify(too_short)
    with pytest.raises(ValueError, match="auto"):
        phri.identify(synthetic(1, duration=5.0), delay="soon")
    with pytest.raises(ValueError, match="delay"):
        phri.identify(synthetic(1, duration=5.0), delay=[0.1])
    with pytest.raises(ValueError, match="uref_x"):
        phri.load_dataset(str(bad), map="u_ref=uref_x")


def test_solver_failure_is_runtime_error():
    # A start whose free run is stiff and unstable, with tolerances CVODES cannot hold there:
    # every evaluation fails and Ceres ends with FAILURE.
    with pytest.raises(RuntimeError, match="FAILURE"):
        phri.identify(synthetic(1, duration=10.0), start=[1e-3, 1e-3, 5.0, 1e-3, 5.0, 1e-3],
                      rtol=1e-14, atol=1e-16)


def test_ctrl_c_stops_a_running_fit_with_keyboard_interrupt():
    import os
    import signal
    import threading
    import time

    data = [synthetic(seed, 0.005, 0.01, duration=60.0) for seed in (21, 22)]

    def fit():
        return phri.identify(data, delay="auto", start=[1.0, 1.0, 0.0, 1.0, 0.0, 1.0])

    started = time.perf_counter()
    full = fit()
    whole = time.perf_counter() - started
    assert full.success
    # As Ctrl-C in a terminal, a quarter of the way into the same fit: it stops within an
    # iteration, long before the fit would have ended, and the next call runs normally.
    timer = threading.Timer(whole / 4, os.kill, (os.getpid(), signal.SIGINT))
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        fit()
    stopped_after = time.perf_counter() - started
    timer.join()
    assert stopped_after < 0.75 * whole, (stopped_after, whole)
    assert list(fit().phi) == list(full.phi)


def test_ros2_bags_identify_as_their_csv_export():
    from conftest import shared_data_file

    csv = shared_data_file("datasets/rosbag2/robot/robot.csv")
    from_csv = phri.identify(str(csv))
    for bag in ("robot_sqlite3", "robot_mcap"):
        dataset = phri.load_dataset(str(csv.parent / bag))
        assert {"t", "u_ref", "omega_ref", "u", "omega"} <= set(dataset.keys())
        # Every sample is in the bag (header stamps align /odom with /cmd_vel): the same fit.
        assert list(phri.identify(str(csv.parent / bag)).phi) == list(from_csv.phi)
