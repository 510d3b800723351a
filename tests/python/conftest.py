"""Shared helpers of the Python tests: where the source tree and the shared data are."""

import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


def shared_data_file(relative):
    """A file of the shared data folder (``shared/`` beside the checkout), or skip the test.

    The one place that knows where the shared data live, so that the test suite's lookup can
    change in one line.
    """
    path = SOURCE_DIR.parent / "shared" / relative
    if not path.exists():
        pytest.skip(f"shared data file {path} is missing (the test needs it)")
    return path


@pytest.fixture
def wall3_path():
    return shared_data_file("datasets/wall3/IDENTIFICACION_DATOS.mat")


WALL3_MAP = "u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts"


def phri_binary():
    """The phri program of the build tree the module comes from (for CLI comparisons)."""
    import phri
    binary = pathlib.Path(phri.__file__).resolve().parents[2] / "bin" / "phri"
    return binary if binary.exists() else None


os.environ.setdefault("OMP_NUM_THREADS", "1")
