"""Front-timed results of the paper's ring at two softenings, extrapolated to
κ = 1: docs/paper-d400-kink.py RUN_A RUN_B

RUN_A, RUN_B: folders with the summary.json of the reference runs at two
softenings κ (docs/paper-d400-reference.sh with KAPPA=100 and 300). For the
kink (R_in(t)'s break, tested in a window that ends before the front reaches
the outer surface) and the front's arrival at the outer surface, in seconds:
the exponent β of t ∝ κ^β through the two runs and the value at κ = 1, both
with that β and over the range of β that the front speed gave on the small
ring (docs/reproduction.md §3: U_LJ ∝ κ^−β, β between 0.17 and 0.28 for
neighbouring κ), which is the spread stated. Then the sound speed D that
puts the kink at τ̂ = 30 (τ = t D / w, w the ring width), beside the bar
and P-wave speeds of the paper's quartz (Table 2, `Material::quartz`).
"""
import json
import math
import sys

BETA_RANGE = (0.17, 0.28)
TAU_PAPER = 30.0

runs = [json.load(open(f"{d}/summary.json")) for d in sys.argv[1:3]]
runs.sort(key=lambda s: s["softening"])
(a, b) = runs
width = a["t_star_s"] * a["sound_speed"]  # w = t* D (m)
print(f"ring width w = {width * 1e3:.3f} mm; runs at κ = {a['softening']:g} and {b['softening']:g}")
print()
print("| quantity | κ = {:g} | κ = {:g} | β (t ∝ κ^β) | κ = 1, fitted β | κ = 1, β in [{}, {}] |".format(
    a["softening"], b["softening"], *BETA_RANGE))
print("|---|---|---|---|---|---|")
found = {}
for key, name in [("kink_tau", "kink"), ("front_arrival_tau", "front at the outer surface")]:
    ta = a[key] * a["t_star_s"] if a.get(key) is not None else None
    tb = b[key] * b["t_star_s"] if b.get(key) is not None else None
    if ta is None or tb is None:
        cells = [f"{t * 1e6:.1f} µs" if t else "none" for t in (ta, tb)]
        print(f"| {name} | {cells[0]} | {cells[1]} | – | – | – |")
        continue
    beta = math.log(tb / ta) / math.log(b["softening"] / a["softening"])
    at1 = ta * a["softening"] ** -beta
    lo, hi = sorted(ta * a["softening"] ** -x for x in BETA_RANGE)
    found[key] = (at1, lo, hi)
    print(f"| {name} | {ta * 1e6:.1f} µs | {tb * 1e6:.1f} µs | {beta:.3f} | {at1 * 1e6:.1f} µs | "
          f"{lo * 1e6:.1f}–{hi * 1e6:.1f} µs |")
print()
for s in runs:
    print(f"κ = {s['softening']:g}: kink verdict: {s['kink_verdict']}")
if "kink_tau" in found:
    at1, lo, hi = found["kink_tau"]
    d = lambda t: TAU_PAPER * width / t
    print()
    print(f"D putting the kink at τ̂ = {TAU_PAPER:g}: {d(at1):.0f} m/s at κ = 1 "
          f"({d(hi):.0f}–{d(lo):.0f} m/s over the β range); "
          f"at the runs' own κ: {d(a['kink_tau'] * a['t_star_s']):.0f} and "
          f"{d(b['kink_tau'] * b['t_star_s']):.0f} m/s")

# The paper's quartz (Table 2): Young's modulus (Pa), Poisson ratio, density (kg/m³).
E, NU, RHO = 71.9e9, 0.3, 2700.0
bar = math.sqrt(E / RHO)
p_wave = math.sqrt(E * (1 - NU) / ((1 + NU) * (1 - 2 * NU) * RHO))
print(f"quartz: bar speed √(E/ρ) = {bar:.0f} m/s, P-wave speed = {p_wave:.0f} m/s")
