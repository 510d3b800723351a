#!/usr/bin/env python3
"""Accuracy of the closed loop's integrators on whole runs (docs/simulation.md, "Dormand–Prince
instead of CVODES").

Runs the 10 shipped runs (5 scenarios x healthy, elderly; paper preset, seed 1, with sensor
noise) with each method and tolerance given, and compares every run sample by sample with a
reference run (CVODES Adams at rtol 1e-10, atol 1e-12): the largest deviation of x, y, u, omega over
the run, the largest relative deviation of the summary's metrics, and the integrator's steps.

Usage: PYTHONPATH=build/python python3 bench/closed_loop_accuracy.py [METHOD:RTOL:ATOL ...]
  default: adams:1e-5:1e-7 dormand-prince:1e-5:1e-7 dormand-prince:1e-6:1e-8
"""

import sys

import numpy as np

import phri

SCENARIOS = ["paper_corridor", "door", "l_turn", "open_floor_load", "cluttered"]
OPERATORS = ["healthy", "elderly"]
TRAJECTORY = ["x", "y", "u", "omega"]
NOT_METRICS = {"integrator_steps", "samples", "collisions", "controller_faults", "give_ups",
               "step_backs"}


def run(scenario, operator, method, rtol, atol):
    return phri.simulate(phri.preset("paper"), scenario, operator, seed=1, method=method,
                         rtol=rtol, atol=atol)


def main(argv):
    cases = argv or ["adams:1e-5:1e-7", "dormand-prince:1e-5:1e-7", "dormand-prince:1e-6:1e-8"]
    cases = [(m, float(r), float(a)) for m, r, a in (c.split(":") for c in cases)]
    total_steps = {c: 0 for c in cases}
    print("run".ljust(24) + "".join(f"{m} {r:g}".ljust(46) for m, r, _ in cases))
    for scenario in SCENARIOS:
        for operator in OPERATORS:
            ref_log, ref = run(scenario, operator, "adams", 1e-10, 1e-12)
            cells = []
            for case in cases:
                log, summary = run(scenario, operator, *case)
                n = min(len(log["t"]), len(ref_log["t"]))
                trajectory = max(np.max(np.abs(log[c][:n] - ref_log[c][:n])) for c in TRAJECTORY)
                metrics = max(abs(summary[k] - ref[k]) / abs(ref[k]) for k, v in ref.items()
                              if isinstance(v, float) and v != 0 and k not in NOT_METRICS)
                total_steps[case] += summary["integrator_steps"]
                samples = len(log["t"]) - len(ref_log["t"])
                cells.append(f"traj {trajectory:.1e} metr {metrics:.1e} "
                             f"steps {summary['integrator_steps']} samples {samples:+d}")
            print(f"{scenario}/{operator}".ljust(24) + "".join(c.ljust(46) for c in cells))
    print("steps in all".ljust(24) + "".join(str(total_steps[c]).ljust(46) for c in cases))


if __name__ == "__main__":
    main(sys.argv[1:])
