"""The fronts of a run as CSV: docs/fronts_csv.py RUN.h5 OUT.csv

One row per sample of /timeseries: time, τ, R_in (mean), R_TJ, R_LJ,
contacts per grain, the largest speed, the exposed count and the kinetic
energy (SI units). Used by docs/paper-d400-*.sh to keep the histories of
runs too long for CI small, under docs/results/.
"""
import csv
import sys

import h5py

ts = h5py.File(sys.argv[1], "r")["timeseries"]
keys = ["time_s", "tau", "r_inner_mean", "r_trailing_edge", "r_leading_edge",
        "contacts_per_particle", "v_max", "exposed_count", "kinetic_energy"]
with open(sys.argv[2], "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["time_s", "tau", "r_inner_mean_m", "r_trailing_edge_m", "r_leading_edge_m",
                "contacts_per_particle", "v_max_m_s", "exposed_count", "kinetic_energy_j"])
    for i in range(len(ts["time_s"])):
        w.writerow([repr(float(ts[k][i])) for k in keys])
