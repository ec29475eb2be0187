#!/usr/bin/env bash
# Exact command lines behind docs/reproduction.md (the paper's force-loaded
# ring). Run in an empty work folder:
#   SHOCKJET=/path/to/target/release/shockjet CASES=/path/to/repo/cases bash docs/reproduce.sh
# One simulation at a time; about 50 min on 2 shared cores. Needs python3 with
# h5py and numpy for the derived numbers (section 4).
set -euo pipefail
B=${SHOCKJET:-shockjet}
C=${CASES:-cases}
case=$C/laptop-d200.toml
run() { $B --threads 2 run $case --quiet "$@" || true; }   # a failed run still leaves its summary

# 1. One packing (D̂_in 200, ŵ 20, seed 2018), four overpressures on it (κ = 100).
$B pack $case --out pack-d200.h5
for p in 0.5e5 1.7e5 5e5 10e5; do
  run --out d200-p$p --set packing.file=pack-d200.h5 --set loading.overpressure.overpressure=$p
done
# 10 bar stops at κ = 100 (overlap bound): rerun it with κ = 30, and the other
# loads at κ = 30 too for a same-κ Table 1.
for p in 10e5 5e5 1.7e5 0.5e5; do
  run --out d200-p$p-k30 --set packing.file=pack-d200.h5 --set contact.softening=30 \
      --set loading.overpressure.overpressure=$p
done
$B correlate d200-p0.5e5 d200-p1.7e5 d200-p5e5 d200-p10e5-k30
$B correlate d200-p0.5e5-k30 d200-p1.7e5-k30 d200-p5e5-k30 d200-p10e5-k30

# 2. N_jet vs D̂_in at Δp0 = 1.7 bar (D̂_in 200 is d200-p1.7e5, D̂_in 100 is d100-k100).
for D in 100 400; do
  $B --threads 2 pack $case --out pack-d$D.h5 --set geometry.inner_diameter_dp=$D
done
run --out d400-p1.7e5 --set packing.file=pack-d400.h5 --set geometry.inner_diameter_dp=400 \
    --set loading.overpressure.overpressure=1.7e5

# 3. Softening κ on one packing (D̂_in 100, 1.7 bar).
for k in 100 30 300 10; do
  run --out d100-k$k --set packing.file=pack-d100.h5 --set geometry.inner_diameter_dp=100 \
      --set contact.softening=$k --set loading.overpressure.overpressure=1.7e5
done
$B correlate d100-k10 d100-k30 d100-k100 d100-k300

# 4. Derived numbers.
cat > analyse.py <<'PY'
#!/usr/bin/env python3
"""Collect headline numbers of shockjet run directories (repro study).
Usage: analyse.py RUN_DIR... ; prints one JSON object per run."""
import json, sys
import h5py, numpy as np

def hinge_fit(t, ys):
    """Common-break continuous two-segment least-squares fit (scan over sample
    times, >=3 points per side). Returns break time."""
    best = (np.inf, None)
    for k in range(3, len(t) - 3):
        tk = t[k]
        A = np.column_stack([np.ones_like(t), t, np.maximum(0.0, t - tk)])
        rss = 0.0
        for y in ys:
            c, res, *_ = np.linalg.lstsq(A, y, rcond=None)
            rss += float(np.sum((A @ c - y) ** 2))
        if rss < best[0]:
            best = (rss, tk)
    return best[1]

out = []
for d in sys.argv[1:]:
    s = json.load(open(f"{d}/summary.json"))
    f = h5py.File(f"{d}/run.h5", "r")
    ts = f["timeseries"]
    dp = 50e-6
    tau = ts["tau"][:]
    rin = ts["r_inner_mean"][:] / dp
    rtj = ts["r_trailing_edge"][:] / dp
    rlj = ts["r_leading_edge"][:] / dp
    ok = np.isfinite(rin) & np.isfinite(rtj) & np.isfinite(rlj)
    r0 = rin[0]
    rout = r0 + 20.0  # initial outer radius, grain diameters (ŵ = 20)
    # leading edge speed before it reaches the outer surface (m/s)
    sel = ok & (rlj < rout - 1.0)
    t_s = ts["time_s"][:]
    u_lj = float(np.polyfit(t_s[sel], rlj[sel] * dp, 1)[0]) if sel.sum() >= 3 else None
    reach = tau[ok & (rlj >= rout - 1.0)]
    tau_reach = float(reach[0]) if len(reach) else None
    kin_in = hinge_fit(tau[ok], [rin[ok]])
    kink = s.get("kink_tau")
    # displacements at the pipeline's kink (Eq. 4 inputs), in grain diameters
    if kink is not None:
        i = int(np.argmin(np.abs(np.where(ok, tau, np.inf) - kink)))
        dR = dict(dR_in_u=float(rin[i] - r0), dR_tj_u=float(rtj[i] - r0), dR_lj_u=float(rlj[i] - r0), tau_at=float(tau[i]))
    else:
        dR = None
    out.append(dict(run=d, n=s["n_particles"], status=s["status"], dp0=s["overpressure"]["overpressure"],
                    kappa=s["softening"], phi_area=s["packing_fraction_area"], phi_slab=s["packing_fraction_slab"],
                    phi_star=s["jammed_band_phi_slab"],
                    phi_star_max=float(np.nanmax(ts["phi_star_slab"][:])),
                    kink_tau=kink, kink_tau_rin_only=(float(kin_in) if kin_in is not None else None), n_jet=s["n_jet"], mode=s["dominant_mode"],
                    w_jet=s["w_jet"], g_mean=s["jet_growth_rate_mean"], g_max=s["jet_growth_rate_max"],
                    u_leading_edge_m_s=u_lj, tau_front_reaches_outer=tau_reach,
                    rin_end_minus_r0=float(rin[-1] - r0), v_rin_mean_m_s=float((rin[-1] - r0) * dp / t_s[-1]),
                    energy_err=s["energy_budget_error"], wall_s=s["wall_time_s"], dt_s=s["dt_s"], steps=s["steps"],
                    onset=dR))
for o in out:
    print(json.dumps(o))
PY
cat > eq345.py <<'PY'
#!/usr/bin/env python3
"""Paper Eqs. 3-5 prediction of N_jet vs D̂_in, calibrated on one run (REF), as
the paper calibrates on ŵ*_jet(D̂_in = 200). Onset displacements ΔR_x,u (grain
diameters) are read from REF's time series at its kink τ (summary.json);
S_jet,c is chosen so that the model returns REF's N_jet, i.e. the reference
spacing is taken at R_in,u (Eq. 4). Then N*(R) = 2π(R + f)/S_jet,c with
f = (ΔR_TJ,u + ΔR_LJ,u)/2, ŵ*(R) = 2π R_in,u/N*. Usage: eq345.py REF RUN..."""
import sys, json, h5py, numpy as np
dp = 50e-6
def onset(d):
    s = json.load(open(f"{d}/summary.json"))
    ts = h5py.File(f"{d}/run.h5", "r")["timeseries"]
    tau = ts["tau"][:]; rin = ts["r_inner_mean"][:] / dp
    rtj = ts["r_trailing_edge"][:] / dp; rlj = ts["r_leading_edge"][:] / dp
    ok = np.isfinite(rtj) & np.isfinite(rlj)
    i = int(np.argmin(np.abs(np.where(ok, tau, np.inf) - s["kink_tau"])))
    r0 = rin[0]
    return s, r0, rin[i] - r0, rtj[i] - r0, rlj[i] - r0
s, r0, din, dtj, dlj = onset(sys.argv[1])
f = 0.5 * (dtj + dlj)
S = 2 * np.pi * (r0 + f) / s["n_jet"]
print(f"calibration {sys.argv[1]}: R_in={r0:.2f} d_p, N_jet={s['n_jet']}, dR_in,u={din:.2f} dR_TJ,u={dtj:.2f} "
      f"dR_LJ,u={dlj:.2f} (d_p) at tau={s['kink_tau']:.2f}; S_jet,c={S:.2f} d_p")
for d in sys.argv[1:]:
    t, r, a, b, c = onset(d)
    n_star = 2 * np.pi * (r + f) / S
    w_star = 2 * np.pi * (r + din) / n_star
    w_ratio = (r + din) / (r0 + din) * (r0 + f) / (r + f)  # Eq. 5: w*(R)/w*(R_ref)
    print(f"{d}: D_in={2*r:.0f} d_p: N_jet measured {t['n_jet']} (dominant mode {t['dominant_mode']}), "
          f"Eq.3-5 N*={n_star:.2f}, linear N={s['n_jet']*r/r0:.2f}; w*_jet={w_star:.1f} d_p (Eq.5 ratio {w_ratio:.3f}); "
          f"measured w_jet={t['w_jet']:.1f} d_p at end R_in, {2*np.pi*(r+a)/t['n_jet']:.1f} d_p at R_in,u; own onset dR_in,TJ,LJ = {a:.2f} {b:.2f} {c:.2f}")
PY
cat > compare.py <<'PY'
#!/usr/bin/env python3
"""R_in(τ) differences between runs on the same packing (softening study).
Usage: compare.py REF_DIR OTHER_DIR... ; R_in, R_TJ on the common τ grid of REF."""
import sys, h5py, numpy as np
dp = 50e-6
def load(d):
    ts = h5py.File(f"{d}/run.h5", "r")["timeseries"]
    return ts["tau"][:], ts["r_inner_mean"][:] / dp, ts["r_trailing_edge"][:] / dp
ref = sys.argv[1]
for d in sys.argv[2:]:
    t0, r0, tj0 = load(ref)
    t, r, tj = load(d)
    keep = t0 <= t[-1] + 1e-9  # compare only where both runs have data
    t0, r0, tj0 = t0[keep], r0[keep], tj0[keep]
    ri = np.interp(t0, t, r)
    dr = ri - r0
    ok = np.isfinite(tj0)
    tji = np.interp(t0[ok], t[np.isfinite(tj)], tj[np.isfinite(tj)])
    print(f"{d} vs {ref}: max|dR_in|/d_p = {np.max(np.abs(dr)):.3f} at tau {t0[np.argmax(np.abs(dr))]:.1f}; "
          f"dR_in(end)/d_p = {dr[-1]:+.3f}; R_in(end)-R_in(0) = {r[-1]-r[0]:.3f} vs {r0[-1]-r0[0]:.3f}; "
          f"max|dR_TJ|/d_p = {np.max(np.abs(tji - tj0[ok])):.2f}; compared up to tau {t0[-1]:.2f}")
PY
cat > initial_profile.py <<'PY'
#!/usr/bin/env python3
"""Correlation of each run's final ΔR̂_in(θ) (delta_r_in.csv) with the packing's
initial ΔR̂_in(θ) (snapshot 0, same sector definition: innermost surface point
min(|x|-r) per equal sector about the centre (0,0)). Usage: initial_profile.py RUN..."""
import sys, h5py, numpy as np
for d in sys.argv[1:]:
    fin = np.loadtxt(f"{d}/delta_r_in.csv", delimiter=",", skiprows=1)
    n = len(fin)
    s = h5py.File(f"{d}/run.h5", "r")["snapshots/000000"]
    x = s["position"][:]; r = s["radius"][:]
    th = np.mod(np.arctan2(x[:, 1], x[:, 0]), 2 * np.pi)
    k = np.minimum((th / (2 * np.pi) * n).astype(int), n - 1)
    rin = np.full(n, np.inf)
    np.minimum.at(rin, k, np.hypot(x[:, 0], x[:, 1]) - r)
    p0 = (rin - rin.mean()) / rin.mean()
    a = fin[:, 1] - fin[:, 1].mean(); b = p0 - p0.mean()
    c = float(a @ b / np.sqrt((a @ a) * (b @ b)))
    print(f"{d}: corr(final, initial) = {c:.4f}; std initial {p0.std():.2e}, final {fin[:,1].std():.2e}")
PY
# front speed, R_in-only hinge, onset displacements, φ* max, ... per run
python3 analyse.py d200-p* d100-k* d400-p1.7e5
# Eq. 3-5 calibrated on D̂_in 200
python3 eq345.py d200-p1.7e5 d100-k100 d400-p1.7e5
# R_in(τ) differences against the stiffest run
python3 compare.py d100-k10 d100-k30 d100-k100 d100-k300
python3 compare.py d200-p10e5-k30 d200-p10e5
for p in 0.5e5 1.7e5 5e5; do python3 compare.py d200-p$p-k30 d200-p$p; done
# final vs initial ΔR̂_in(θ)
python3 initial_profile.py d200-p0.5e5 d200-p1.7e5 d200-p5e5 d200-p10e5-k30 d200-p*-k30 d100-k* d400-p1.7e5
# §8 (the paper's ring over its first 100 µs), from the repository root:
#   bash docs/paper-d400-early.sh
# §9 (the paper's ring at its own scale), from the repository root:
#   bash docs/paper-d400-dt.sh                            # the step: 0.05 against 0.01 on this ring
#   END_TAU=12 bash docs/paper-d400-reference.sh           # κ = 100 (~70 min on 2 cores)
#   KAPPA=300 END_TAU=12 bash docs/paper-d400-reference.sh # κ = 300
#   python3 docs/paper-d400-kink.py docs/results/paper-d400-reference/k100 \
#     docs/results/paper-d400-reference/k300              # kink, arrival, κ → 1, the implied D
#   python3 docs/paper-d400-fronts.py docs/results/paper-d400-reference/k100 \
#     docs/results/paper-d400-reference/k300              # speeds, band, χ, φ*, jets
#   python3 docs/progress_cost.py docs/results/paper-d400-reference/k100/progress.log 947175
