#!/usr/bin/env bash
# The Mach sweep of docs/claim-test.md ("Across Mach 1.07–1.48"): the laptop
# ring in the force and coupled loadings at the six incident Mach numbers over
# three packing seeds (cases/sweeps/laptop-mach.toml, 36 members), then the
# small outputs copied to docs/results/laptop-mach/ (run.h5 stays in OUT).
#   docs/laptop-mach.sh [OUT]          (default OUT=out/sweeps/laptop-mach)
# Rerunning skips the members that finished.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/sweeps/laptop-mach}
BIN=${SHOCKJET:-target/release/shockjet}
cargo build --release
# Two members at once on one thread each: on 2 cores this is faster than one
# member on two threads (the results are bitwise the same either way).
"$BIN" --threads 1 sweep cases/sweeps/laptop-mach.toml --jobs 2 --out "$OUT"
dest=docs/results/laptop-mach
mkdir -p "$dest/plots"
for f in results.csv stats.md stats.csv compare.csv compare_stats.md correlation.json sweep.json; do
  cp "$OUT/$f" "$dest/"
done
cp "$OUT"/plots/*.png "$dest/plots/"
echo "results in $dest"
