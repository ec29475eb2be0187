#!/usr/bin/env bash
# The reference run of docs/reproduction.md §9: the paper's ring
# (cases/paper-d400.toml: D̂_in 400, ŵ 400, 947 175 grains) at Δp0 = 1.7 bar,
# force loading, from its saved packing, at softening KAPPA (default 100)
# and a time step of DT_FRACTION (default 0.05) of the Rayleigh time, to
# END_TAU (default 20), on 2 threads.
#
# The step: docs/studies.md ("Time-step fraction") measures what 0.05
# against 0.01 changes, on the laptop ring to τ 10 and on this ring to τ 3
# (R_in within 0.02 d_p, R_LJ within 0.4 d_p, radial impulse 0.2 %): 5× fewer
# steps for an error far under the run-to-run spread of the jets.
#
# A checkpoint every 0.5 τ: a run stopped at any moment continues with
#   target/release/shockjet --threads 2 run --resume out/paper-d400-ref-k$KAPPA
# and END_TAU can be raised on a resume (--set time.end_tau=...).
# The progress log (SHOCKJET_PROGRESS_LOG) records the bar's estimate of the
# time left against the time the run then took (docs/performance.md).
# Small outputs go to docs/results/paper-d400-reference/k$KAPPA/ (run.h5 and
# the checkpoint stay in out/).
set -euo pipefail
cd "$(dirname "$0")/.."
source docs/paper-d400-setup.sh
kappa=${KAPPA:-100}
dtf=${DT_FRACTION:-0.05}
end=${END_TAU:-20}
out=out/paper-d400-ref-k$kappa
d=docs/results/paper-d400-reference/k$kappa
mkdir -p "$d/plots"
if [ -f "$out/checkpoint.bin" ]; then
  # Continue (to END_TAU, which may be later than the first run's).
  SHOCKJET_PROGRESS_LOG="$d/progress-resume.log" /usr/bin/time -v "$bin" --threads 2 \
    run --resume "$out" cases/paper-d400.toml --set packing.file="$pk" \
    --set contact.softening="$kappa" --set time.dt_fraction="$dtf" \
    --set time.end_tau="$end" --set output.series_interval_tau=0.05 \
    --set output.snapshot_interval_tau=2 --quiet 2>> "$out.time" > /dev/null
else
  SHOCKJET_PROGRESS_LOG="$d/progress.log" /usr/bin/time -v "$bin" --threads 2 run \
    cases/paper-d400.toml --set packing.file="$pk" --set contact.softening="$kappa" \
    --set time.dt_fraction="$dtf" --set time.end_tau="$end" \
    --set output.series_interval_tau=0.05 --set output.snapshot_interval_tau=2 \
    --checkpoint-every 0.5 --quiet --out "$out" 2> "$out.time" > /dev/null
fi
cp "$out"/{summary.json,analysis.json,delta_r_in.csv} "$d/"
cp "$out"/plots/{fronts,profiles,contacts,snapshot,delta_r_in,delta_v_r,energy}.png "$d/plots/"
grep -E "Maximum resident|Elapsed|User time|System time" "$out.time" > "$d/time-v.txt"
HDF5_USE_FILE_LOCKING=FALSE python3 docs/fronts_csv.py "$out/run.h5" "$d/fronts.csv"
