"""The runtime controller stepped from Python (for testing a robot driver against it)."""

import numpy as np
import pytest

import phri


@pytest.fixture
def config():
    return phri.preset("paper")


def free_scan(config):
    return np.full(config["laser.num_beams"], np.inf)


def test_a_push_drives_the_robot_forward(config):
    controller = phri.Controller(config)
    ranges = free_scan(config)
    out = controller.update(stamp=0.0, ranges=ranges)
    assert out.ok and out.u_d == 0.0
    T = config["sample_time"]
    for k in range(1, 30):
        out = controller.update(stamp=k * T, f_push=30.0, ranges=ranges)
    assert out.status == "ok" and out.u_d > 0.05 and abs(out.omega_d) < 1e-9
    assert out.u_vifh > 0.0 and out.f_h > 0.0
    controller.reset()
    assert controller.update(stamp=100.0, ranges=ranges).u_d == 0.0


def test_bad_frames_command_a_stop_and_say_why(config):
    controller = phri.Controller(config)
    assert controller.update(stamp=0.0, ranges=np.ones(3)).status == "scan_size_mismatch"
    assert controller.update(stamp=0.1, f_push=float("nan"),
                             ranges=free_scan(config)).status == "invalid_force"
    out = controller.update_without_frame(0.2)
    assert out.status == "missing_frame" and out.u_d == 0.0


def test_float32_and_list_ranges_are_converted(config):
    a = phri.Controller(config)
    b = phri.Controller(config)
    wall = np.full(config["laser.num_beams"], 0.75)  # exact in float32
    for k in range(10):
        x = a.update(stamp=0.1 * k, f_push=40.0, ranges=wall)
        y = b.update(stamp=0.1 * k, f_push=40.0, ranges=list(wall.astype(np.float32)))
    assert (x.u_d, x.f_n) == (y.u_d, y.f_n)
    assert x.f_n > 0.0  # the wall ahead pushes back


def test_invalid_configuration_is_refused(config):
    config["laser.min_range"] = 9.0  # above max_range
    with pytest.raises(ValueError, match="laser.min_range"):
        phri.Controller(config)
