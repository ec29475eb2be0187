#!/usr/bin/env python3
"""Where the gas is, in a gas-mode run of the claim test (docs/claim-test.md).

For each snapshot of RUN/run.h5: the excess gas mass over the ambient state,
sum of alpha (rho - rho_amb) V over the cells, split into the cavity
(r < R_in(0)), the ring's initial annulus (R_in(0) <= r <= R_out(0)) and
beyond it (r > R_out(0)); R_in(0) and R_out(0) are the innermost and outermost
grain surfaces of the packing. rho_amb is the density of the outermost cells at
the first snapshot (the gas starts at rest at the ambient state). Cell volumes
are r dr dtheta (the gap height cancels in the fractions). The part beyond the
ring is the gas that has leaked through the pores and over the grains (in the
gap-averaged model both are in alpha); gas that left through the outflow
boundary is not counted, so that fraction is a lower bound.

Also the shock's arrival at the ring: the first time the time-series column
gas_pressure_inner_surface (the gas pressure at the ring's initial inner
radius, averaged over theta) reaches p1 + dp0/2, p1 its first value and dp0 the
summary's overpressure (a step's value; linear interpolation between samples); the
force loading starts at t = 0, the gas modes only when the shock has crossed
the cavity from the tube radius.

Usage: docs/claim-test-leak.py RUN_DIR [OUT.json]      (needs h5py, numpy)
"""
import json
import sys

import h5py
import numpy as np


def main():
    run = sys.argv[1]
    out = sys.argv[2] if len(sys.argv) > 2 else None
    with h5py.File(f"{run}/run.h5", "r") as f:
        pos = f["packing/position"][...]
        rad = f["packing/radius"][...]
        dist = np.hypot(pos[:, 0], pos[:, 1])
        r_in0 = float(np.min(dist - rad))
        r_out0 = float(np.max(dist + rad))
        names = sorted(f["snapshots"].keys())
        rows = []
        rho_amb = None
        for n in names:
            s = f[f"snapshots/{n}"]
            if "gas" not in s:
                continue
            g = s["gas"]
            r = g["r"][...]
            theta = g["theta"][...]
            dr = np.gradient(r) if len(r) > 1 else np.array([1.0])
            dth = 2 * np.pi / len(theta)
            vol = (r * dr * dth)[None, :]
            rho = g["density"][...]
            alpha = g["alpha"][...]
            if rho_amb is None:
                rho_amb = float(np.mean(rho[:, -1]))
            excess = alpha * (rho - rho_amb) * vol
            cav = float(excess[:, r < r_in0].sum())
            ring = float(excess[:, (r >= r_in0) & (r <= r_out0)].sum())
            beyond = float(excess[:, r > r_out0].sum())
            total = cav + ring + beyond
            rows.append({
                "snapshot": n,
                "time_s": float(s.attrs["time_s"]) if "time_s" in s.attrs else None,
                "excess_mass_cavity": cav,
                "excess_mass_ring": ring,
                "excess_mass_beyond": beyond,
                "fraction_beyond": beyond / total if total > 0 else None,
            })
        arrival = None
        ts = f["timeseries"]
        if "gas_pressure_inner_surface" in ts:
            with open(f"{run}/summary.json") as fh:
                dp0 = (json.load(fh).get("overpressure") or {}).get("overpressure")
            p = ts["gas_pressure_inner_surface"][...]
            t = ts["time_s"][...]
            if dp0:
                level = p[0] + 0.5 * dp0
                above = np.nonzero(p >= level)[0]
                if len(above) and above[0] > 0:
                    k = above[0]
                    arrival = float(t[k - 1] + (level - p[k - 1]) / (p[k] - p[k - 1]) * (t[k] - t[k - 1]))
        p_peak = p_first = None
        if "gas_pressure_inner_surface" in ts:
            p_peak = float(np.max(ts["gas_pressure_inner_surface"][...]))
            p_first = float(ts["gas_pressure_inner_surface"][0])
    result = {
        "run": run,
        "shock_arrival_s": arrival,
        "inner_surface_pressure_peak_pa": p_peak,
        "inner_surface_pressure_start_pa": p_first,
        "r_in0_m": r_in0,
        "r_out0_m": r_out0,
        "rho_ambient_kg_m3": rho_amb,
        "unit": "kg per m of gap height",
        "snapshots": rows,
    }
    text = json.dumps(result, indent=1)
    if out:
        with open(out, "w") as fh:
            fh.write(text + "\n")
    last = rows[-1] if rows else None
    if last:
        print(f"{run}: excess gas mass at the last snapshot: cavity {last['excess_mass_cavity']:.3e}, "
              f"ring {last['excess_mass_ring']:.3e}, beyond {last['excess_mass_beyond']:.3e} kg/m")


if __name__ == "__main__":
    main()
