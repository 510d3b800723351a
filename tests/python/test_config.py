"""Configurations through the module: presets, keys, files, validation messages."""

import subprocess

import numpy as np
import pytest

import phri
from conftest import SOURCE_DIR, phri_binary

BAD_CONFIGS = sorted((SOURCE_DIR / "tests/data/bad/config").glob("*.yaml"))


def test_presets_and_keys():
    assert "paper" in phri.preset_names()
    paper = phri.preset("paper")
    assert paper.is_valid() and paper.problems() == []
    keys = phri.Config.keys()
    assert keys == [f["key"] for f in phri.Config.fields()]
    assert len(paper) == len(keys) and "human.mass" in paper and "nope" not in paper
    # The paper's Pioneer 3AT (section 4.2).
    np.testing.assert_array_equal(
        paper.phi, [paper[f"robot.phi{i}"] for i in range(1, 7)])
    assert paper.phi[0] == pytest.approx(0.4072)
    with pytest.raises(ValueError, match="paper"):
        phri.preset("no_such_preset")


def test_get_set_by_declared_key_is_type_strict():
    c = phri.preset("paper")
    c["human.mass"] = 0.25
    c["laser.num_beams"] = 361
    c["dynamic.k_d"] = [3.0, 2.0]
    c["monitor.enabled"] = False
    assert (c["human.mass"], c["laser.num_beams"]) == (0.25, 361)
    assert list(c["dynamic.k_d"]) == [3.0, 2.0] and c["monitor.enabled"] is False
    with pytest.raises(KeyError, match="human.mas"):
        c["human.mas"] = 1.0
    with pytest.raises(ValueError, match="integer"):
        c["laser.num_beams"] = 3.5
    with pytest.raises(ValueError, match="True/False"):
        c["monitor.enabled"] = 1
    with pytest.raises(ValueError, match="number"):
        c["human.mass"] = True
    before = c.to_dict()
    with pytest.raises(ValueError):
        c.update({"human.damping": 2.0, "laser.num_beams": "many"})
    assert c.to_dict() == before  # all or nothing


def test_validation_names_key_value_and_bound():
    c = phri.preset("paper")
    c["human.damping"] = -1.5
    assert not c.is_valid()
    assert any("human.damping = -1.5 is out of bounds" in p for p in c.problems())
    with pytest.raises(ValueError, match="human.damping"):
        c.validate()
    with pytest.raises(ValueError, match="human.damping"):
        phri.Controller(c)


@pytest.mark.parametrize("fmt", ["yaml", "json"])
def test_save_load_round_trip(tmp_path, fmt):
    c = phri.preset("paper")
    c["human.mass"] = 0.123456789012345
    c["dynamic.q_d"] = [0.7, 0.9]
    path = tmp_path / f"c.{fmt}"
    c.save(str(path), header="from the tests") if fmt == "yaml" else c.save(str(path))
    assert phri.load_config(str(path)) == c
    text = c.to_yaml() if fmt == "yaml" else c.to_json()
    assert phri.parse_config(text, format=fmt) == c
    bad = c.copy()
    bad["human.mass"] = 1e9
    with pytest.raises(ValueError, match="human.mass"):
        bad.save(str(tmp_path / "bad.yaml"))
    assert not (tmp_path / "bad.yaml").exists()


def test_overlay(tmp_path):
    overlay = tmp_path / "o.yaml"
    overlay.write_text("phri_controller:\n  ros__parameters:\n    human:\n      mass: 0.3\n")
    c = phri.preset("paper")
    assert c.apply_overlay(str(overlay)) == ["human.mass"]
    assert c["human.mass"] == 0.3
    assert phri.validate_config(str(overlay), partial=True) == []
    assert phri.validate_config(str(overlay))  # incomplete as a whole file


def test_node_key_as_ros2_matches_it(tmp_path):
    c = phri.preset("paper")
    path = tmp_path / "robot1.yaml"
    c.save(str(path), node="/robot1/phri_controller")
    assert path.read_text().count("/robot1/phri_controller:") == 1
    assert phri.load_config(str(path), node="/robot1/phri_controller") == c
    # Read for another node, the file holds none of its values: refused, not silently empty.
    with pytest.raises(ValueError, match="robot1"):
        phri.load_config(str(path))
    assert phri.validate_config(str(path))
    assert phri.validate_config(str(path), node="/robot1/phri_controller") == []
    assert phri.parse_config(c.to_json(node="/**"), format="json", node="/robot2/phri_controller") == c
    with pytest.raises(ValueError, match="node"):
        c.to_yaml(node="not a node name")


def test_missing_file_is_value_error(tmp_path):
    with pytest.raises(ValueError, match="missing.yaml"):
        phri.load_config(str(tmp_path / "missing.yaml"))


@pytest.mark.parametrize("path", BAD_CONFIGS, ids=lambda p: p.name)
def test_validate_gives_the_cli_messages(path):
    problems = phri.validate_config(str(path))
    assert problems, f"{path.name} should be refused"
    with pytest.raises(ValueError) as error:
        phri.load_config(str(path))
    assert str(error.value) == "\n".join(problems)
    binary = phri_binary()
    if binary is None:
        return
    cli = subprocess.run([str(binary), "config", "validate", str(path)],
                         capture_output=True, text=True)
    assert cli.returncode == 1
    assert cli.stderr.splitlines()[:len(problems)] == problems
