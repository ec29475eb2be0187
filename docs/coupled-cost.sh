#!/usr/bin/env bash
# Cost of the coupled mode against the force mode, and the error of the gas
# grid, on the laptop-scale ring at 1.7 bar (docs/performance.md, "Coupled
# mode: cost and grid"). One packing; force and coupled back to back (the
# machine's load moves between minutes, so the ratio is of runs in the same
# minutes); then the coupled run at 1.5 and 3 grain diameters per gas cell
# against the default 2, compared with `shockjet compare`.
#   docs/coupled-cost.sh [OUT]        (default OUT=out/coupled-cost)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/coupled-cost}
BIN=${SHOCKJET:-target/release/shockjet}
cargo build --release
mkdir -p "$OUT"
[ -f "$OUT/packing.h5" ] || "$BIN" pack cases/laptop-d200.toml --out "$OUT/packing.h5"
common=(--threads 2 run cases/laptop-d200.toml --quiet --set "packing.file=\"$OUT/packing.h5\""
        --set loading.overpressure.overpressure=1.7e5 --set output.plots=false)
for run in force coupled-2 coupled-1.5 coupled-3; do
  [ -f "$OUT/$run/summary.json" ] && continue
  case $run in
    force) "$BIN" "${common[@]}" --loading force --out "$OUT/$run" > /dev/null ;;
    coupled-*) "$BIN" "${common[@]}" --loading coupled --set "gas.cell_dp=${run#coupled-}" \
                 --out "$OUT/$run" > /dev/null ;;
  esac
done
for g in 1.5 3; do
  "$BIN" compare "$OUT/coupled-2" "$OUT/coupled-$g" --out "$OUT/compare-grid-$g" > /dev/null
done
dest=docs/results/coupled-cost
mkdir -p "$dest"
for d in "$OUT"/force "$OUT"/coupled-* "$OUT"/compare-*; do
  mkdir -p "$dest/$(basename "$d")"
  for f in summary.json compare.json; do
    [ -f "$d/$f" ] && cp "$d/$f" "$dest/$(basename "$d")/"
  done
done
python3 - "$dest" > "$dest/table.md" <<'PY'
import json, pathlib, sys
res = pathlib.Path(sys.argv[1])
s = {d.name: json.loads((d / "summary.json").read_text()) for d in res.iterdir() if (d / "summary.json").exists()}
f = s["force"]
print("| run | gas cells (r × θ) | wall (s) | wall / force | gas (s) | transfer (s) | DEM subcycles (s) | gas steps |")
print("|---|---|---|---|---|---|---|---|")
print(f"| force | – | {f['wall_time_s']:.1f} | 1 | – | – | {f['dem_seconds']:.1f} (DEM) | – |")
for k in ["coupled-1.5", "coupled-2", "coupled-3"]:
    c = s[k]
    print(f"| {k} d_p | {c['gas_cells_r']} × {c['gas_cells_theta']} | {c['wall_time_s']:.1f} | "
          f"{c['wall_time_s'] / f['wall_time_s']:.2f} | {c['gas_seconds']:.1f} | {c['transfer_seconds']:.1f} | "
          f"{c['subcycle_seconds']:.1f} | {c['gas_steps']} |")
print()
print("| grid against 2 d_p | kink τ | N_jet | R_in displacement | radial impulse | χ(ΔR̂_in) |")
print("|---|---|---|---|---|---|")
for g in ["1.5", "3"]:
    c = json.loads((res / f"compare-grid-{g}" / "compare.json").read_text())
    a, b = c["run_a"], c["run_b"]
    rel = lambda k: (b[k] - a[k]) / a[k]
    print(f"| {g} d_p | {b['kink_tau']:.2f} ({100 * rel('kink_tau'):+.1f} %) | {b['n_jet']} ({a['n_jet']}) | "
          f"{100 * rel('r_in_displacement_m'):+.1f} % | {100 * rel('impulse_radial_ns'):+.1f} % | "
          f"{c['delta_r_in_correlation']:.2f} |")
PY
cat "$dest/table.md"
