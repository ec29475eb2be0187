#!/usr/bin/env bash
# The error-against-cost studies of docs/studies.md on the laptop ring
# (cases/laptop-d200.toml) to τ = 10: stiffness and time step in the force
# mode, gas grid and subcycling in the coupled mode; the small outputs are
# copied to docs/results/studies/<kind>/ (run.h5 stays in OUT).
#   docs/studies.sh [OUT]          (default OUT=out/studies)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-out/studies}
BIN=${SHOCKJET:-target/release/shockjet}
cargo build --release
study() { # KIND VALUES [--set ...]
  local kind=$1 values=$2; shift 2
  "$BIN" --threads 1 study "$kind" cases/laptop-d200.toml --jobs 2 --values "$values" \
    --set time.end_tau=10 "$@" --quiet --out "$OUT/laptop-$kind" > /dev/null
  local dest=docs/results/studies/$kind
  mkdir -p "$dest/plots"
  cp "$OUT/laptop-$kind"/{study.md,study.csv,sweep.json} "$dest/"
  cp "$OUT/laptop-$kind"/plots/*.png "$dest/plots/" 2>/dev/null || true
}
study stiffness 30,100,300,1000
study dt 0.0025,0.01,0.02,0.05,0.1,0.2
study grid 0.75,1.5,3,6 --set loading.mode=coupled
study subcycles 1,4,16,64 --set loading.mode=coupled
echo "results in docs/results/studies"
