"""The worked example of docs/python.md runs (with a tiny tuning budget)."""

import importlib.util
import json
import os
import subprocess
import sys

from conftest import SOURCE_DIR, shared_data_file


def test_wall3_walkthrough_runs(tmp_path):
    data = shared_data_file("datasets/wall3/IDENTIFICACION_DATOS.mat")
    script = SOURCE_DIR / "examples/python/wall3_walkthrough.py"
    out = tmp_path / "out"
    run = subprocess.run([sys.executable, str(script), "--data", str(data), "--out", str(out),
                          "--max-evals", "2"],
                         capture_output=True, text=True, env=dict(os.environ), timeout=300)
    assert run.returncode == 0, run.stdout + run.stderr
    summary = json.loads((out / "summary.json").read_text())
    # The budget of 2 is split over the elderly profile's stages, at least one each.
    assert 2 <= summary["tuning"]["evaluations"] < 10
    assert summary["fit_percent"]["u"] > 80.0
    assert 0.05 < summary["delay_s"] < 0.25
    assert set(summary["elderly"]) == {"paper gains", "tuned for elderly"}
    if importlib.util.find_spec("matplotlib"):
        assert (out / "wall3_fit.png").stat().st_size > 0
        assert (out / "elderly_forces.png").stat().st_size > 0
