#!/usr/bin/env bash
# The claim test of docs/claim-test.md: on one packing of the laptop-scale
# ring (cases/laptop-d200.toml), the force (cusp) loading against the
# coupled and one-way gas modes at Δp0 = 0.5, 1.7 and 5 bar; then
# `shockjet compare` of each gas run against the force run. Small outputs
# are copied to docs/results/claim-test/ (run.h5 stays in OUT).
#   docs/claim-test.sh [OUT]          (default OUT=out/claim-test)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/claim-test}
BIN=${SHOCKJET:-target/release/shockjet}
cargo build --release
mkdir -p "$OUT"
# One packing for every run.
[ -f "$OUT/packing.h5" ] || "$BIN" pack cases/laptop-d200.toml --out "$OUT/packing.h5"
for dp in 0.5e5 1.7e5 5e5; do
  for mode in force coupled one-way; do
    run="$OUT/dp${dp}-$mode"
    [ -f "$run/summary.json" ] && continue
    "$BIN" --threads 2 run cases/laptop-d200.toml --quiet --loading "$mode" \
      --set "packing.file=\"$OUT/packing.h5\"" \
      --set "loading.overpressure.overpressure=$dp" --out "$run" > /dev/null
  done
  for mode in coupled one-way; do
    "$BIN" compare "$OUT/dp${dp}-force" "$OUT/dp${dp}-$mode" --out "$OUT/compare-dp${dp}-$mode"
  done
done
dest=docs/results/claim-test
mkdir -p "$dest"
for d in "$OUT"/dp* "$OUT"/compare-*; do
  [ -d "$d" ] || continue
  name=$(basename "$d")
  mkdir -p "$dest/$name"
  for f in summary.json analysis.json compare.json; do
    [ -f "$d/$f" ] && cp "$d/$f" "$dest/$name/"
  done
done
# Where the gas went (needs h5py): the excess gas mass in the cavity, the ring
# and beyond it at each snapshot; and the table of docs/claim-test.md.
if python3 -c 'import h5py, numpy' 2>/dev/null; then
  for d in "$OUT"/dp*-coupled "$OUT"/dp*-one-way; do
    python3 docs/claim-test-leak.py "$d" "$dest/$(basename "$d")/gas_regions.json"
  done
else
  echo "notice: h5py not installed; gas_regions.json skipped (pip install h5py numpy)"
fi
python3 docs/claim-test-table.py "$dest" > "$dest/table.md"
echo "results in $dest"
