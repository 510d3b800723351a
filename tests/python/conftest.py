"""Shared helpers of the Python tests: where the source tree and the shared data are."""

import os
import pathlib

import pytest

SOURCE_DIR = pathlib.Path(__file__).resolve().parents[2]


def data_dir():
    """The data folder: $PHRI_DATA_DIR if set, else ``shared/`` beside the checkout (the same rule
    as the C++ tests' tests/common/data_dir.h)."""
    env = os.environ.get("PHRI_DATA_DIR", "")
    return pathlib.Path(env) if env else SOURCE_DIR.parent / "shared"


def shared_data_file(relative):
    """A file of the data folder, or skip the test (fail it when PHRI_REQUIRE_DATA=1: ctest sets
    that where the folder exists, so that a file that goes missing there is noticed)."""
    path = data_dir() / relative
    if not path.exists():
        message = (f"missing data file {path}: put it at {relative} under ../shared beside the "
                   "checkout, or set PHRI_DATA_DIR to a folder that has it")
        if os.environ.get("PHRI_REQUIRE_DATA") == "1":
            pytest.fail(message)
        pytest.skip(message)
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
