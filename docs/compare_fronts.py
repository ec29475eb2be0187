"""Fronts of runs against a reference: docs/compare_fronts.py REF RUN...

REF is a folder with fronts.csv and summary.json (docs/fronts_csv.py); each
RUN a run folder (run.h5, summary.json). Prints a Markdown table: per run
the RMS and largest difference of R_in (mean), R_TJ and R_LJ over the
reference's samples (its histories interpolated to the run's sample times),
in grain diameters (DP, m; default 50e-6), and the summary's N_jet, φ*, radial impulse, energy
budget error, steps and wall time beside the reference's.
"""
import csv
import json
import os
import sys

import h5py
import numpy as np

ref_dir, runs = sys.argv[1], sys.argv[2:]
ref = list(csv.DictReader(open(f"{ref_dir}/fronts.csv")))
ref_tau = np.array([float(r["tau"]) for r in ref])
ref_sum = json.load(open(f"{ref_dir}/summary.json"))
# The grain diameter (m) the differences are counted in: DP, default that of
# cases/paper-d400.toml.
dp = float(os.environ.get("DP", "50e-6"))
fronts = [("r_inner_mean", "r_inner_mean_m", "R_in"),
          ("r_trailing_edge", "r_trailing_edge_m", "R_TJ"),
          ("r_leading_edge", "r_leading_edge_m", "R_LJ")]


def row(name, s, diffs):
    cells = [name, f"{s['dt_s'] * 1e9:.3f}", str(s["steps"]), f"{s['wall_time_s']:.0f}"]
    cells += diffs
    cells += [str(s["n_jet"]), f"{s['jammed_band_phi_slab']:.4f}",
              f"{s['impulse_radial_ns']:.5e}", f"{s['energy_budget_error']:.1e}"]
    return "| " + " | ".join(cells) + " |"


head = ["run", "dt (ns)", "steps", "wall (s)"]
head += [f"{label} RMS / max (d_p)" for _, _, label in fronts]
head += ["N_jet", "φ*", "radial impulse (N s)", "energy budget error"]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
print(row(f"{ref_dir} (reference)", ref_sum,
          ["0"] * len(fronts)))
for run in runs:
    s = json.load(open(f"{run}/summary.json"))
    ts = h5py.File(f"{run}/run.h5", "r")["timeseries"]
    tau = ts["tau"][:]
    diffs = []
    for key, ref_key, _ in fronts:
        got = ts[key][:]
        want = np.interp(tau, ref_tau, np.array([float(r[ref_key]) for r in ref]))
        ok = np.isfinite(got) & np.isfinite(want)
        d = np.abs(got[ok] - want[ok]) / dp
        diffs.append(f"{np.sqrt(np.mean(d * d)):.3f} / {d.max():.2f}")
    print(row(run, s, diffs))
