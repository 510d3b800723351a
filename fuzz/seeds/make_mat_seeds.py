#!/usr/bin/python3
"""Writes the small valid MAT seeds of the dataset_mat fuzzer (needs scipy; output committed).

Usage: /usr/bin/python3 fuzz/seeds/make_mat_seeds.py fuzz/seeds/dataset_mat
"""
import os
import sys

import numpy as np
import scipy.io

out = sys.argv[1]
n = 12
t = np.arange(n) * 0.1
u_ref = np.where(t < 0.5, 0.1, 0.3)
w_ref = np.where(t < 0.3, 0.0, 0.5)
u = np.concatenate([[0.0], u_ref[:-1] * 0.8])
w = np.concatenate([[0.0], w_ref[:-1] * 0.7])
robot = {"t": t, "u_ref": u_ref, "omega_ref": w_ref, "u": u, "omega": w}
scipy.io.savemat(os.path.join(out, "robot_v5.mat"), robot)
scipy.io.savemat(os.path.join(out, "robot_v5_compressed.mat"), robot, do_compression=True)
scipy.io.savemat(os.path.join(out, "robot_v4.mat"), robot, format="4")
interaction = dict(robot, f_push=np.full(n, 20.0), f_pull=np.zeros(n), bar_angle=np.full(n, 0.1))
scipy.io.savemat(os.path.join(out, "interaction_v5.mat"), interaction)
# The Wall3 layout: N commands, N + 1 measurements in the columns of a matrix, a sample time.
wall3 = {"uref_c": u_ref[:-1].reshape(1, -1), "wref_c": w_ref[:-1].reshape(1, -1),
         "DatosConv": np.column_stack([t, t, u, w]), "ts": np.array([[0.1]]),
         "u": u.reshape(1, -1), "omega": w.reshape(1, -1)}
scipy.io.savemat(os.path.join(out, "wall3_like.mat"), wall3)
