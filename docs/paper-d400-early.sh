#!/usr/bin/env bash
# The paper's ring (cases/paper-d400.toml: D̂_in 400, ŵ 400, 947 175 grains)
# at 1.7 bar, force loading, κ = 100, from its saved packing, over its first
# END_TAU (default 1.5, i.e. 100 µs at D = 300 m/s): what a run at the paper's
# scale costs and how its front moves early on. ~6 min on 2 cores for τ 1.5,
# ~25 min for END_TAU=3 (+6 min to pack once). The checkpoints (every 0.25 τ)
# are taken in the τ 1.5 run only, the progress log (SHOCKJET_PROGRESS_LOG:
# the bar's estimate of the time left against indicatif's) in the others.
# Small outputs go to docs/results/paper-d400-early/tau$END_TAU/ (run.h5
# stays in out/).
set -euo pipefail
cd "$(dirname "$0")/.."
source docs/paper-d400-setup.sh
end=${END_TAU:-1.5}
out=out/paper-d400-early-tau$end
d=docs/results/paper-d400-early/tau$end
mkdir -p "$d/plots"
if [ "$end" = 1.5 ]; then
  /usr/bin/time -v "$bin" --threads 2 run cases/paper-d400.toml --quiet \
    --set packing.file="$pk" --set contact.softening=100 --set time.end_tau=1.5 \
    --set output.series_interval_tau=0.05 --set output.snapshot_interval_tau=0.5 \
    --checkpoint-every 0.25 --out "$out" 2> "$out.time" > /dev/null
else
  SHOCKJET_PROGRESS_LOG="$d/progress.log" /usr/bin/time -v "$bin" --threads 2 run \
    cases/paper-d400.toml --set packing.file="$pk" --set contact.softening=100 \
    --set time.end_tau="$end" --set output.series_interval_tau=0.05 \
    --set output.snapshot_interval_tau=1 --out "$out" 2> "$out.time" > /dev/null
fi
cp "$out"/{summary.json,analysis.json,delta_r_in.csv} "$d/"
cp "$out"/plots/{fronts,profiles,contacts,snapshot}.png "$d/plots/"
grep -E "Maximum resident|Elapsed" "$out.time" > "$d/time-v.txt"
HDF5_USE_FILE_LOCKING=FALSE python3 docs/fronts_csv.py "$out/run.h5" "$d/fronts.csv"
