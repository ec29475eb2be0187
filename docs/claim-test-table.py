#!/usr/bin/env python3
"""The table of docs/claim-test.md from the small outputs of docs/claim-test.sh.

Reads RESULTS/dp<Δp>-<mode>/summary.json, RESULTS/compare-dp<Δp>-<mode>/compare.json
and (if present) RESULTS/dp<Δp>-<mode>/gas_regions.json; prints a Markdown table.
Usage: docs/claim-test-table.py RESULTS   (default docs/results/claim-test)
"""
import json
import pathlib
import sys

res = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/claim-test")


def load(p):
    p = res / p
    return json.loads(p.read_text()) if p.exists() else None


def fmt(x, f="{:.3g}"):
    return "–" if x is None else f.format(x)


print("| Δp0 (bar) | loading | shock at R_in, τ | kink τ | peak gas overpressure at R_in / Δp0 | N_jet | ŵ_jet | ΔR_in(end) (d_p) | radial impulse (µN s) "
      "| drag / pressure-gradient share | χ(ΔR̂_in) with force | gas past the ring / gas in "
      "| wall (s) | verdict on the claim |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for dp in ["0.5e5", "1.7e5", "5e5"]:
    for mode in ["force", "coupled", "one-way"]:
        s = load(f"dp{dp}-{mode}/summary.json")
        if s is None:
            continue
        c = load(f"compare-dp{dp}-{mode}/compare.json") if mode != "force" else None
        b = c["run_b"] if c else None
        d_p = 50e-6
        r_disp = (b or {}).get("r_in_displacement_m")
        if r_disp is None and mode == "force":
            # the compare of either gas mode holds the force run as run_a
            c2 = load(f"compare-dp{dp}-coupled/compare.json")
            r_disp = c2["run_a"]["r_in_displacement_m"] if c2 else None
        if mode == "force":
            impulse = s.get("impulse_radial_ns")
            share = "cusp forces"
        else:
            jd = s.get("impulse_drag_radial_ns")
            jp = s.get("impulse_pressure_gradient_radial_ns")
            impulse = None if jd is None or jp is None else jd + jp
            share = "–" if not impulse else f"{100 * jd / impulse:.0f} % / {100 * jp / impulse:.0f} %"
        chi = c.get("delta_r_in_correlation") if c else None
        leak = None
        if mode != "force" and s.get("gas_mass_in_kg"):
            leak = s["gas_mass_past_grains_kg"] / s["gas_mass_in_kg"]
        reg = load(f"dp{dp}-{mode}/gas_regions.json")
        arrival = peak_ratio = None
        if reg and reg.get("shock_arrival_s") is not None:
            arrival = reg["shock_arrival_s"] / s["t_star_s"] if s.get("t_star_s") else None
        if reg and reg.get("inner_surface_pressure_peak_pa") is not None:
            p1 = reg["inner_surface_pressure_start_pa"]
            peak_ratio = (reg["inner_surface_pressure_peak_pa"] - p1) / float(dp)
        if mode == "force":
            arrival, peak_ratio = 0.0, 1.0
        verdict = "(reference)"
        if c:
            v = c["verdict"]
            failed = [k["name"] for k in v.get("criteria", []) if not k["pass"]]
            verdict = ("holds" if not failed else "does not hold: " + ", ".join(failed))
        print("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |".format(
            float(dp) / 1e5, mode, fmt(arrival, "{:.2f}"), fmt(s.get("kink_tau"), "{:.2f}"),
            fmt(peak_ratio, "{:.2f}"), fmt(s.get("n_jet"), "{}"),
            fmt(s.get("w_jet"), "{:.0f}"), fmt(None if r_disp is None else r_disp / d_p, "{:.1f}"),
            fmt(None if impulse is None else impulse * 1e6, "{:.1f}"), share, fmt(chi, "{:.2f}"),
            fmt(leak, "{:.2f}"),
            fmt(s.get("wall_time_s"), "{:.0f}"), verdict))
