#!/usr/bin/env python3
"""A researcher's session with phri from Python (docs/python.md walks through it).

1. identify the Wall3 robot (phi1..phi6 and the command delay) from its MATLAB log;
2. plot the measured against the simulated velocities;
3. simulate paper_corridor with the paper's phi and with the identified phi;
4. tune the controller for the elderly profile on the identified robot, and compare the force
   the elderly person needs with the paper's gains and with the tuned ones.

Run from the build tree:

    PYTHONPATH=build/python python3 examples/python/wall3_walkthrough.py --out wall3-python

Figures (matplotlib, when it is installed) and a summary.json go to --out.
"""

import argparse
import json
import pathlib
import sys

import numpy as np

import phri

HERE = pathlib.Path(__file__).resolve().parent
DEFAULT_DATA = HERE.parents[2] / "shared/datasets/wall3/IDENTIFICACION_DATOS.mat"
WALL3_MAP = "u_ref=uref_c,omega_ref=wref_c,u=u,omega=w,ts=ts"


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=pathlib.Path, default=DEFAULT_DATA,
                        help="the Wall3 log (IDENTIFICACION_DATOS.mat)")
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("wall3-python"),
                        help="folder for the figures and summary.json")
    parser.add_argument("--max-evals", type=int, default=40,
                        help="tuning budget (evaluations; each simulates the whole bank)")
    parser.add_argument("--no-plots", action="store_true", help="skip the figures")
    return parser.parse_args(argv)


def pyplot():
    try:
        import matplotlib
    except ImportError:
        print("matplotlib is not installed (Debian: python3-matplotlib): no figures")
        return None
    matplotlib.use("Agg")  # files only, no display needed
    import matplotlib.pyplot as plt
    return plt


def plot_fit(plt, data, result, path):
    t = data["t"]
    simulated = result.experiments[0].simulated  # N x 2 [u, omega], a view of the result
    fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    for ax, k, name, unit in ((axes[0], 0, "u", "m/s"), (axes[1], 1, "omega", "rad/s")):
        ax.plot(t, data[name], ".", ms=2, label="measured")
        ax.plot(t, simulated[:, k], label="simulated (identified phi)")
        ax.set_ylabel(f"{name} [{unit}]")
        ax.set_title(f"fit {result.fit_percent[name]:.1f} %", fontsize=9, loc="right")
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("t [s]")
    fig.suptitle(f"Wall3: delay {result.delay:.3f} s")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_forces(plt, runs, path):
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for label, (log, summary) in runs.items():
        ax.plot(log["t"], log["f_human"],
                label=f"{label}: RMS {summary['rms_force_n']:.1f} N, "
                      f"{summary['duration_s']:.0f} s")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("person's force f_H [N]")
    ax.set_title("paper_corridor, elderly person, identified robot", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def gain(config, key):
    """A decision variable's value: "dynamic.k_d[1]" is entry 1 of the field dynamic.k_d."""
    field, _, index = key.partition("[")
    return config[field][int(index[:-1])] if index else config[field]


def main(argv=None):
    args = parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    plt = None if args.no_plots else pyplot()

    # 1. Identification: the same fit as `phri identify --delay auto`.
    data = phri.load_dataset(args.data, map=WALL3_MAP)
    robot = phri.identify(data, delay="auto", baselines={
        "author": [0.2048, 0.1495, 0.00056, 0.9991, 0.4137, 0.9704]})
    print(robot.brief())
    for name, value, sigma in zip(phri.Config.keys()[1:7], robot.phi, robot.sigma):
        print(f"  {name} = {value:9.4f} +- {sigma:.4f}")

    # 2. Measured against simulated velocities.
    if plt:
        plot_fit(plt, data, robot, args.out / "wall3_fit.png")

    # 3. paper_corridor with the paper's phi and with the identified phi (controller and plant).
    paper = phri.preset("paper")
    identified = robot.to_config()
    corridor = {label: phri.simulate(config, "paper_corridor", "healthy", seed=1)[1]
                for label, config in (("paper phi", paper), ("identified phi", identified))}
    for label, s in corridor.items():
        print(f"paper_corridor, {label}: {s['termination']}, {s['duration_s']:.1f} s, "
              f"RMS force {s['rms_force_n']:.2f} N, clearance {s['min_clearance_m']:.3f} m")

    # 4. Tuning for the elderly profile on the identified robot.
    def progress(p):
        print(f"\r  tune [{p['stage_label']}] {p['evaluations']}/{p['max_evaluations']}"
              f"  best J {p['best_total']:.4f}", end="", flush=True)

    tuned = phri.tune("elderly", robot=identified, max_evaluations=args.max_evals,
                      progress=progress)
    print()
    print(tuned.brief())
    for key in tuned.free_keys:
        paper_value, tuned_value = gain(tuned.baseline_config, key), gain(tuned.best_config, key)
        if paper_value != tuned_value:
            print(f"  {key}: {paper_value:.4g} -> {tuned_value:.4g}")
    runs = {label: phri.simulate(config, "paper_corridor", "elderly", seed=1)
            for label, config in (("paper gains", tuned.baseline_config),
                                  ("tuned for elderly", tuned.best_config))}
    if plt:
        plot_forces(plt, runs, args.out / "elderly_forces.png")
    for label, (log, s) in runs.items():
        print(f"elderly in paper_corridor, {label}: RMS force {s['rms_force_n']:.2f} N, "
              f"peak {np.max(np.abs(log['f_human'])):.1f} N, {s['duration_s']:.1f} s")

    summary = {
        "phi": list(robot.phi), "phi_std": list(robot.sigma), "delay_s": robot.delay,
        "fit_percent": robot.fit_percent, "corridor": corridor,
        "tuning": {"termination": tuned.termination, "evaluations": tuned.evaluations,
                   "stages": len(tuned.stages),
                   "usable": tuned.usable,
                   "gains": {key: {"paper": gain(tuned.baseline_config, key),
                                   "tuned": gain(tuned.best_config, key)}
                             for key in tuned.free_keys}},
        "elderly": {label: s for label, (_, s) in runs.items()},
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    print(f"wrote {args.out}/summary.json" + (" and the figures" if plt else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
