#!/usr/bin/env bash
# The time step on the paper's ring (cases/paper-d400.toml, κ = 100, 1.7 bar,
# force loading, its saved packing) to τ 3: DT_FRACTIONS (default 0.05 0.1)
# of the Rayleigh time against the case's 0.01, whose run is the one of
# `END_TAU=3 bash docs/paper-d400-early.sh` (docs/results/paper-d400-early/
# tau3/). ~5 + 3 min on 2 cores. Writes docs/results/paper-d400-dt/dt.md: the
# RMS and largest differences of R_in, R_TJ, R_LJ (in d_p), N_jet, φ*, the
# radial impulse, the energy budget error, steps and wall time.
set -euo pipefail
cd "$(dirname "$0")/.."
source docs/paper-d400-setup.sh
ref=docs/results/paper-d400-early/tau3
[ -f "$ref/fronts.csv" ] || END_TAU=3 bash docs/paper-d400-early.sh
d=docs/results/paper-d400-dt
mkdir -p "$d"
runs=()
for f in ${DT_FRACTIONS:-0.05 0.1}; do
  out=out/d400-dt$f
  "$bin" --threads 2 run cases/paper-d400.toml --quiet --set packing.file="$pk" \
    --set contact.softening=100 --set time.end_tau=3 --set time.dt_fraction="$f" \
    --set output.series_interval_tau=0.05 --set output.snapshot_interval_tau=1 \
    --out "$out" > /dev/null
  cp "$out/summary.json" "$d/summary-dt$f.json"
  runs+=("$out")
done
HDF5_USE_FILE_LOCKING=FALSE python3 docs/compare_fronts.py "$ref" "${runs[@]}" > "$d/dt.md"
cat "$d/dt.md"
