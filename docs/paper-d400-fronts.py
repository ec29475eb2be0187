"""The fronts of the reference runs, as docs/reproduction.md §9 quotes them:
docs/paper-d400-fronts.py RUN...

RUN: folders with fronts.csv (docs/fronts_csv.py), summary.json and
analysis.json (docs/paper-d400-reference.sh). Per run: the least-squares
speeds of R_in and R_LJ (m/s) between t = 0, the kink, τ 5, the front's
arrival and the end; the kink fit's slopes before → after (d_p per τ);
the jammed band R_TJ − R_in (d_p) at τ 1, 2, 4, 8, 12; χ_Vr,0 at a few τ;
φ*, N_jet, the dominant mode and ŵ_jet. Grain diameter d_p = 50 µm.
"""
import csv
import json
import sys

import numpy as np

DP = 50e-6
for run in sys.argv[1:]:
    r = list(csv.DictReader(open(f"{run}/fronts.csv")))
    col = lambda k: np.array([float(x[k]) for x in r])
    tau, t = col("tau"), col("time_s")
    r_in, r_tj, r_lj = col("r_inner_mean_m"), col("r_trailing_edge_m"), col("r_leading_edge_m")
    s = json.load(open(f"{run}/summary.json"))
    a = json.load(open(f"{run}/analysis.json"))
    at = lambda x: int(np.argmin(np.abs(tau - x)))
    kink, arrival = s["kink_tau"], s["front_arrival_tau"]
    print(f"## {run} (κ = {s['softening']:g})")
    for lo, hi in [(0, kink), (kink, 5), (5, arrival), (arrival, tau[-1])]:
        m = (tau >= lo) & (tau <= hi) & np.isfinite(r_lj)
        u_in = np.polyfit(t[m], r_in[m], 1)[0]
        u_lj = np.polyfit(t[m], r_lj[m], 1)[0] if m.sum() > 2 else float("nan")
        print(f"τ {lo:.2f}–{hi:.2f}: R_in {u_in:.2f} m/s, R_LJ {u_lj:.1f} m/s")
    fits = a["kink"]["test"]["fit"]["fits"]
    print("kink slopes R_in / R_TJ / R_LJ (d_p per τ): "
          + " / ".join(f"{f['slope_before']:.2f} → {f['slope_after']:.2f}" for f in fits))
    print("R_TJ − R_in (d_p) at τ 1, 2, 4, 8, 12: "
          + ", ".join(f"{(r_tj[at(x)] - r_in[at(x)]) / DP:.1f}" for x in (1, 2, 4, 8, 12)))
    fmt = lambda v: "–" if v is None else f"{v:.2f}"
    print("χ_Vr,0(τ, τ + Δτ) at τ 2, 4, 6, 8: "
          + ", ".join(fmt(a["chi_lag"][at(x)]) for x in (2, 4, 6, 8)))
    print("χ_Vr,0(τ, τ_end) at τ 2, 4, 6, 8, 10, 11: "
          + ", ".join(fmt(a["chi_last"][at(x)]) for x in (2, 4, 6, 8, 10, 11)))
    print(f"φ* {s['jammed_band_phi_slab']:.4f} ± {s['jammed_band_phi_slab_spread']:.4f} "
          f"(τ {s['jammed_band_phi_plateau_start_tau']:.2f}–"
          f"{s['jammed_band_phi_plateau_end_tau']:.0f}, {s['jammed_band_phi_plateau_samples']} "
          f"samples); N_jet {s['n_jet']}, mode {s['dominant_mode']}, ŵ_jet {s['w_jet']:.0f} d_p")
    print()
