"""phri: identify, tune and configure the controller of a hand-guided robot.

A thin layer over the C++ libraries (phri::core, phri::identification, phri::tuning): every
computation runs in C++, the same code as the ``phri`` command line. docs/python.md has a
worked example.

Configurations: ``preset``, ``load_config``, ``parse_config``, ``validate_config``, ``Config``.
Simulation: ``simulate``, ``load_scenario``, ``load_operator``, ``Scenario``, ``Operator``.
Identification: ``load_dataset``, ``Dataset``, ``generate_robot_log``, ``identify``,
``identify_person``. Tuning: ``tune``. Runtime: ``Controller``.

Bad input raises ValueError with the C++ message; a solver failure raises RuntimeError.
"""

import os
import tempfile

from ._phri import (  # re-exported: __all__
    Config,
    ControlOutput,
    Controller,
    Dataset,
    ExperimentFit,
    IdentificationResult,
    Operator,
    PersonResult,
    Scenario,
    TuningResult,
    __version__,
    config_docs,
    generate_robot_log,
    git_commit,
    identify,
    identify_person,
    load_config,
    load_dataset,
    load_operator,
    load_scenario,
    operator_names,
    parse_config,
    preset,
    preset_names,
    scenario_names,
    simulate,
    tuning_profile_names,
    validate_config,
)
from . import _phri

__all__ = [
    "Config", "ControlOutput", "Controller", "Dataset", "ExperimentFit", "IdentificationResult",
    "Operator", "PersonResult", "Scenario", "TuningResult", "__version__", "config_docs",
    "generate_robot_log", "git_commit", "identify", "identify_person", "load_config",
    "load_dataset", "load_operator", "load_scenario", "operator_names", "parse_config", "preset",
    "preset_names", "scenario_names", "simulate", "tune", "tuning_profile_names",
    "validate_config",
]

try:  # only the installed package has it: share/phri is then found under its prefix
    from ._install import PREFIX_FROM_PACKAGE as _PREFIX_FROM_PACKAGE
except ImportError:
    _PREFIX_FROM_PACKAGE = None
if _PREFIX_FROM_PACKAGE is not None:
    _PREFIX = os.path.normpath(
        os.path.join(os.path.dirname(os.path.abspath(__file__)), _PREFIX_FROM_PACKAGE))
    # The C++ libraries (tuning's profile and bank lookup among them) search $PHRI_SHARE_DIR
    # first: point it at this installation's data unless the user has chosen a folder (also for
    # the programs this process starts).
    os.environ.setdefault("PHRI_SHARE_DIR", os.path.join(_PREFIX, "share", "phri"))

# The C++ libraries read no environment: the module passes the variables on, once, at import
# (README.md, "Environment variables").
_phri._set_share_dir(os.environ.get("PHRI_SHARE_DIR", ""))
_phri._enable_timing_trace(os.environ.get("PHRI_TIMING_TRACE", ""))


def tune(profile="", *, spec=None, robot=None, report=None, seed=None,
         max_evaluations=None, threads=None, progress=None, checkpoint=None):
    """Tunes M_h, D_h and the gains for a user profile (phri tune; docs/tuning-method.md).

    profile: a shipped name (tuning_profile_names()) or a profile file; spec: a spec file
    applied over it. robot: the robot file (as ``phri tune --robot``), a Config, or an
    IdentificationResult (its phi and, for the robustness bank, its covariance); default the
    paper's Pioneer 3AT. max_evaluations: the total budget, split over the stages. progress:
    called after every evaluation with a dict (evaluations, max_evaluations, stage_label,
    best_total, elapsed_s, remaining_s, ...). Ctrl-C, or an exception raised by progress, stops
    the search after the evaluation in progress and is raised. checkpoint: a file for the
    evaluation log (phri tune --resume format). Returns a TuningResult.
    """
    def run(robot_file, report_file):
        return _phri._tune(
            profile, os.fspath(spec) if spec is not None else "", robot_file, report_file,
            seed, max_evaluations, threads, progress,
            os.fspath(checkpoint) if checkpoint is not None else "")

    report_file = os.fspath(report) if report is not None else ""
    if robot is None or isinstance(robot, (str, os.PathLike)):
        return run(os.fspath(robot) if robot is not None else "", report_file)
    if isinstance(robot, IdentificationResult):
        config, identification = robot.to_config(), robot
    elif isinstance(robot, Config):
        config, identification = robot, None
    else:
        raise TypeError("robot: expected a path, a Config or an IdentificationResult")
    # The tuning session reads files (and hashes the robot file for the manifest): write them.
    with tempfile.TemporaryDirectory(prefix="phri-tune-") as folder:
        robot_file = os.path.join(folder, "robot.yaml")
        config.save(robot_file)
        if identification is not None and not report_file:
            with open(os.path.join(folder, "robot.report.json"), "w") as out:
                out.write(identification.to_json())
        return run(robot_file, report_file)
