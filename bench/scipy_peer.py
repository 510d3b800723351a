#!/usr/bin/python3
"""SciPy peer of phri's robot-model simulation and output-error identification.

What it does, as a competent SciPy user would write it:
  * Model: the paper's robot dynamics (eq. 33-36), the same as phri/model/robot_dynamics.cc:
        phi1 du/dt = u_ref + phi3 w^2 - phi4 u
        phi2 dw/dt = w_ref - phi5 u w - phi6 w
  * Open-loop simulation: scipy.integrate.solve_ivp (RK45, the plant is not stiff), integrated
    sample to sample with the command held constant over each interval (zero-order hold, no
    integration across an input switch), rtol=1e-6, atol=1e-8 (far below any sensor noise; phri's
    identification uses 1e-8 / 1e-10 for a smooth cost, see docs/identification.md). Timed on the
    same 501-sample command sequence as phri_bench's BM_RobotOpenLoopSettings at the same
    tolerances (bench/model_bench.cc, CommandLog).
  * Output-error identification on the Wall3 log (IDENTIFICACION_DATOS.mat: uref_c, wref_c, u, w,
    ts): start from the equation-error least squares (forward differences, the regressor at the
    sample), then scipy.optimize.least_squares (TRF, bounds phi1, phi2 >= 1e-3, finite-difference
    Jacobian '2-point', ftol = xtol = 1e-8, gtol = 1e-10), residuals = weighted differences between the measured
    (u, w) and the free run from the first measured sample (one simulation per residual
    evaluation), weights 1/sigma per output with sigma the RMS residual of the start point's free
    run, then one reweighted fit with sigma from the first fit's residuals (what phri's default
    IdentifyRobot does: residual-based weights, reweighting_passes = 1, delay 0).
  * Prints the times (wall clock, time.perf_counter, and CPU, time.process_time) and the fit % per output,
    100 (1 - ||y - yhat|| / ||y - mean y||) over all samples (as phri's EvaluateRobotModel), as "key: value" lines read by bench/compare.sh.

Run with Debian's python (numpy/scipy): /usr/bin/python3 bench/scipy_peer.py [path/to/IDENTIFICACION_DATOS.mat]
"""
import os
import sys
import time

import numpy as np
import scipy.io
from scipy.integrate import solve_ivp
from scipy.optimize import least_squares

RTOL, ATOL = 1e-6, 1e-8
PIONEER = np.array([0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865])


def rhs(_t, v, phi, ur, wr):
    u, w = v
    return [(ur + phi[2] * w * w - phi[3] * u) / phi[0],
            (wr - phi[4] * u * w - phi[5] * w) / phi[1]]


def simulate(phi, t, u_ref, w_ref, v0):
    """Free run: v at every t_k, command k held on [t_k, t_{k+1})."""
    out = np.empty((len(t), 2))
    out[0] = v0
    v = np.asarray(v0, dtype=float)
    for k in range(len(t) - 1):
        sol = solve_ivp(rhs, (t[k], t[k + 1]), v, method="RK45", rtol=RTOL, atol=ATOL,
                        args=(phi, u_ref[k], w_ref[k]))
        if not sol.success:
            raise RuntimeError(sol.message)
        v = sol.y[:, -1]
        out[k + 1] = v
    return out


def fit_percent(y, yhat):
    return 100.0 * (1.0 - np.linalg.norm(y - yhat) / np.linalg.norm(y - y.mean()))


def equation_error(t, u_ref, w_ref, u, w):
    dt = np.diff(t)
    au, aw = np.diff(u) / dt, np.diff(w) / dt
    n = len(t) - 1
    uk, wk = u[:n], w[:n]
    # u_ref = phi1 du + phi3 (-w^2) + phi4 u ;  w_ref = phi2 dw + phi5 u w + phi6 w
    A = np.zeros((2 * n, 6))
    A[:n, 0], A[:n, 2], A[:n, 3] = au, -wk * wk, uk
    A[n:, 1], A[n:, 4], A[n:, 5] = aw, uk * wk, wk
    b = np.concatenate([u_ref[:n], w_ref[:n]])
    return np.linalg.lstsq(A, b, rcond=None)[0]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    default = os.path.join(here, "..", "..", "shared", "datasets", "wall3", "IDENTIFICACION_DATOS.mat")
    path = sys.argv[1] if len(sys.argv) > 1 else default

    # Open loop, phri_bench's CommandLog(501).
    n = 501
    tt = 0.1 * np.arange(n)
    cu = 0.2 * np.sin(0.7 * tt) + 0.1 * ((np.arange(n) // 17) % 2)
    cw = 1.5 * np.sin(0.35 * tt) * np.cos(0.9 * tt)
    reps = 5
    t0, c0 = time.perf_counter(), time.process_time()
    for _ in range(reps):
        simulate(PIONEER, tt, cu, cw, [0.0, 0.0])
    print(f"peer_open_loop_501_ms: {1e3 * (time.perf_counter() - t0) / reps:.3f}")
    print(f"peer_open_loop_501_cpu_ms: {1e3 * (time.process_time() - c0) / reps:.3f}")

    d = scipy.io.loadmat(path)
    u, w = d["u"].ravel().astype(float), d["w"].ravel().astype(float)
    u_ref, w_ref = d["uref_c"].ravel().astype(float), d["wref_c"].ravel().astype(float)
    ts = float(d["ts"].ravel()[0])
    t = ts * np.arange(len(u))
    v0 = [u[0], w[0]]

    t0, c0 = time.perf_counter(), time.process_time()
    phi0 = equation_error(t, u_ref, w_ref, u, w)
    phi0[:2] = np.maximum(phi0[:2], 1e-3)
    sim = simulate(phi0, t, u_ref, w_ref, v0)
    sigma = np.sqrt(np.mean((sim[1:] - np.c_[u, w][1:]) ** 2, axis=0))
    nfev = 0
    phi = phi0
    for _pass in range(2):  # first fit + one reweighting pass

        def residuals(p, sigma=sigma):
            s = simulate(p, t, u_ref, w_ref, v0)
            return np.concatenate([(s[1:, 0] - u[1:]) / sigma[0], (s[1:, 1] - w[1:]) / sigma[1]])

        res = least_squares(residuals, phi, method="trf", jac="2-point",
                            bounds=([1e-3, 1e-3] + [-np.inf] * 4, [np.inf] * 6),
                            ftol=1e-8, xtol=1e-8, gtol=1e-10, max_nfev=2000)
        phi, nfev = res.x, nfev + res.nfev
        sim = simulate(phi, t, u_ref, w_ref, v0)
        sigma = np.sqrt(np.mean((sim[1:] - np.c_[u, w][1:]) ** 2, axis=0))
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"peer_identify_wall3_s: {elapsed:.3f}")
    print(f"peer_identify_wall3_cpu_s: {cpu:.3f}")
    print(f"peer_least_squares_nfev: {nfev} (function evaluations; each finite-difference Jacobian"
          " costs 6 more simulations)")
    print(f"peer_status: {res.status} {res.message}")
    print("peer_phi: " + " ".join(f"{x:.6g}" for x in phi))
    print(f"peer_fit_u_pct: {fit_percent(u, sim[:, 0]):.3f}")
    print(f"peer_fit_w_pct: {fit_percent(w, sim[:, 1]):.3f}")
    sim0 = simulate(phi0, t, u_ref, w_ref, v0)
    print(f"peer_start_fit_u_pct: {fit_percent(u, sim0[:, 0]):.3f}")
    print(f"peer_start_fit_w_pct: {fit_percent(w, sim0[:, 1]):.3f}")


if __name__ == "__main__":
    main()
