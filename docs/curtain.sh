#!/usr/bin/env bash
# The shock-tube particle-curtain runs behind docs/curtain.md: Mach 1.2, 1.5 and
# 1.65 for both case files, one after the other (about 2 min in all on 2
# shared cores). Run from the repository root:
#   cargo build --release && bash docs/curtain.sh [path/to/shockjet]
# Writes the runs to out/curtain/<case>-M<mach>/, copies each summary.json and
# the plots to docs/results/curtain/<case>-M<mach>/ and writes the table
# docs/results/curtain/table.md (python3, standard library only).
set -euo pipefail
B=${1:-target/release/shockjet}
OUT=out/curtain
RES=docs/results/curtain
mkdir -p "$OUT" "$RES"
for c in curtain-sand50 curtain-p100; do
  for m in 1.2 1.5 1.65; do
    d=$OUT/$c-M$m
    "$B" --threads 2 run cases/$c.toml --set inflow.mach=$m --out "$d" --quiet > /dev/null
    mkdir -p "$RES/$c-M$m"
    cp "$d/summary.json" "$d/plots/cloud_edges.png" "$d/plots/probes.png" "$RES/$c-M$m/"
  done
done
python3 - "$RES" <<'PY'
import json, pathlib, sys
res = pathlib.Path(sys.argv[1])
def f(x, fmt="{:.3f}"):
    return "–" if x is None else fmt.format(x)
def width_at(edges, t_us):
    # the entry nearest t_us (entries every diagnostics.cloud_interval_us)
    e = min(edges, key=lambda e: abs(e["t_us"] - t_us))
    return e["p99_mm"] - e["p01_mm"], e["p01_mm"], e["p99_mm"]
rows = ["| case | M | p2/p0 (RH) | p2/p0 (probe) | reflected p/p0 | rigid wall p5/p0 | transmitted p/p0 "
        "| width at 0 µs (mm) | width at 100 µs | width at 200 µs | width at 300 µs | p01, p99 at 300 µs (mm) | grains | wall time (s) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
for d in sorted(res.glob("curtain-*-M*")):
    s = json.loads((d / "summary.json").read_text())
    e = s["cloud_edges"]
    w = [width_at(e, t) for t in (0, 100, 200, 300)]
    rows.append("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.2f}, {:.2f} | {} | {:.1f} |".format(
        s["case"], s["mach"], f(s["incident_pressure_ratio_rankine_hugoniot"]),
        f(s["incident_pressure_ratio"]), f(s["reflected_pressure_ratio"]),
        f(s["rigid_wall_reflected_pressure_ratio"]), f(s["transmitted_pressure_ratio"]),
        *[f(x[0], "{:.2f}") for x in w], w[3][1], w[3][2], s["n_particles"], s["wall_time_s"]))
(res / "table.md").write_text("\n".join(rows) + "\n")
print("\n".join(rows))
PY
