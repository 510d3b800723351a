"""Tuning through the module with a tiny budget: the progress callback, Ctrl-C and exceptions
in the callback stop the search, the export writes what the search found."""

import json
import os
import signal

import pytest

import phri

SPEC = """
variables: {human.mass: free, human.damping: free}
only_listed_variables: true
bank: {scenarios: [door], operators: [healthy], operator_samples: 1}
optimizer:
  threads: 2
  stages:
    - {label: global, algorithm: GN_DIRECT_L, max_evaluations: 4}
    - {label: local, algorithm: LN_BOBYQA, max_evaluations: 3}
pareto: {comfort_shares: []}
"""


@pytest.fixture
def spec(tmp_path):
    path = tmp_path / "spec.yaml"
    path.write_text(SPEC)
    return path


def test_tune_reports_progress_and_exports(spec, tmp_path):
    calls = []
    result = phri.tune(spec=spec, max_evaluations=6, progress=calls.append)
    assert result.termination == "completed", result.report()
    assert result.evaluations == 6 == len(calls) == len(result.history)
    assert [c["evaluations"] for c in calls] == list(range(1, 7))
    assert all(c["max_evaluations"] == 6 for c in calls)
    assert calls[-1]["best_total"] == pytest.approx(result.best["total"])
    assert result.free_keys == ["human.mass", "human.damping"]
    assert result.run_labels == ["door/healthy"]
    assert result.usable
    best = result.best_config
    assert 0.02 <= best["human.mass"] <= 0.5 and 0.2 <= best["human.damping"] <= 5.0
    assert best == result.config_at(result.best_id)
    assert min(h["total"] for h in result.history) == result.best["total"]
    out, manifest = tmp_path / "tuned.yaml", tmp_path / "manifest.json"
    result.export(str(out), str(manifest), certify_runs=12)
    assert phri.load_config(str(out)) == best
    assert '"chosen_id"' in manifest.read_text()
    assert '"certified": true' in manifest.read_text()


def test_export_is_gated_by_certification(tmp_path):
    # Feasible on the tuning bank (the door's clearance is 0.195 m), but the generated scenes of
    # the certification bank pass closer than 0.15 m: the gains must not leave phri unmarked.
    path = tmp_path / "strict.yaml"
    path.write_text(SPEC + "constraints: {min_clearance_m: 0.15}\n")
    result = phri.tune(spec=path, max_evaluations=6)
    assert result.best["feasible"], result.best["message"]
    verdict = result.certify(runs=12)
    assert verdict["certified"] is False
    assert verdict["bank"]["runs"] == 12
    assert any(f.startswith("min_clearance_m") for f in verdict["failures"]), verdict["failures"]
    assert verdict == result.certify(runs=12)  # the same bank and statistics, bit for bit

    out, manifest = tmp_path / "tuned.yaml", tmp_path / "manifest.json"
    with pytest.raises(ValueError, match="does not certify on 12 runs.*min_clearance_m"):
        result.export(str(out), str(manifest), certify_runs=12)
    assert not out.exists() and not manifest.exists()

    result.export(str(out), str(manifest), certify_runs=12, allow_uncertified=True)
    written = json.loads(manifest.read_text())
    assert written["certified"] is False
    assert written["certification"]["failures"] == verdict["failures"]


def test_validation_picks_among_the_best_candidates(spec):
    result = phri.tune(spec=spec, max_evaluations=6)
    v = result.validate()
    ids = [h["id"] for h in result.history]
    assert v["pick"] in ids
    assert v["runs"] == 30  # the default validation bank


def test_an_exception_in_the_callback_stops_the_search(spec):
    class Enough(Exception):
        pass

    calls = []

    def progress(p):
        calls.append(p)
        if len(calls) == 2:
            raise Enough("stop here")

    with pytest.raises(Enough, match="stop here"):
        phri.tune(spec=spec, max_evaluations=6, progress=progress)
    assert len(calls) == 2


def test_ctrl_c_stops_the_search(spec):
    calls = []

    def progress(p):
        calls.append(p)
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C in a terminal

    with pytest.raises(KeyboardInterrupt):
        phri.tune(spec=spec, max_evaluations=6, progress=progress)
    assert len(calls) == 2


def test_robot_from_an_identification_result(spec):
    ds = phri.generate_robot_log(duration=20.0, noise_u=0.005, noise_omega=0.01, seed=9)
    identified = phri.identify(ds)
    result = phri.tune(spec=spec, robot=identified, max_evaluations=2)
    assert list(result.baseline_config.phi) == pytest.approx(list(identified.phi))


def test_bad_input_is_value_error(spec, tmp_path):
    with pytest.raises(ValueError, match="no_such_profile"):
        phri.tune("no_such_profile", max_evaluations=2)
    bad = tmp_path / "bad.yaml"
    bad.write_text("bank: {scenarios: [door], operatorz: [healthy]}\n")
    with pytest.raises(ValueError, match="operatorz"):
        phri.tune(spec=bad, max_evaluations=2)
    with pytest.raises(ValueError, match="max_evaluations"):
        phri.tune(spec=spec, max_evaluations=0)
