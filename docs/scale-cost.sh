#!/usr/bin/env bash
# Cost of the paper's ring geometry (D̂_in 400) against its width, while the
# compaction front is inside: `shockjet bench ring` on rings of ŵ 20, 100 and
# 400 (the paper's own, ~10^6 grains), 200 warm-up + 2500 timed DEM steps
# (t ≈ 0.4–5.7 µs at κ = 100), the widths taken in turn five times so that
# the machine's load falls on all alike. Then ŵ 400 once with the dormant
# blocks off (`contact.skip_resting = false`), for what they save.
# Writes docs/results/scale-cost/{runs.jsonl,table.md}; packings go to
# out/packings/ (the ŵ 400 one takes ~6 min on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=target/release/shockjet
cargo build --release --quiet
mkdir -p out/packings docs/results/scale-cost
for w in 20 100 400; do
  pk=out/packings/d400-w$w.h5
  [ -f "$pk" ] || "$bin" --threads 2 pack cases/paper-d400.toml \
    --set geometry.width_dp=$w --out "$pk" > /dev/null
done
runs=docs/results/scale-cost/runs.jsonl
: > "$runs"
bench() { # width, extra --set
  local w=$1; shift
  "$bin" --threads 2 bench ring cases/paper-d400.toml \
    --set packing.file=out/packings/d400-w$w.h5 --set geometry.width_dp=$w \
    --set contact.softening=100 --set contact.cell_order=tiles "$@" \
    --steps 2500 --json | python3 -c "import json,sys; d=json.load(sys.stdin); d['width_dp']=$w; d['set']='$*'; print(json.dumps(d))" >> "$runs"
}
for rep in 1 2 3 4 5; do
  for w in 20 100 400; do bench $w; done
done
bench 400 --set contact.skip_resting=false
python3 - "$runs" > docs/results/scale-cost/table.md <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print("| ŵ | grains | set | wall s (median of runs) | DEM s | neighbour s | loading s | s per µs simulated |")
print("|---|---|---|---|---|---|---|---|")
med = {}
for key in sorted({(r['width_dp'], r['set']) for r in rows}):
    rs = [r for r in rows if (r['width_dp'], r['set']) == key]
    m = lambda k: statistics.median(r[k] for r in rs)
    sim_us = rs[0]['steps'] * rs[0]['dt'] * 1e6
    med[key] = m('wall_seconds')
    print(f"| {key[0]} | {rs[0]['particles']} | {key[1] or 'defaults'} | {m('wall_seconds'):.2f} ({len(rs)}) "
          f"| {m('force_integrate_seconds'):.2f} | {m('neighbour_seconds'):.2f} | {m('loading_hook_seconds'):.2f} "
          f"| {m('wall_seconds') / sim_us:.2f} |")
pairs = [r for r in rows if r['set'] == '']
ratio = [b['wall_seconds'] / a['wall_seconds'] for a, b in zip(
    [r for r in pairs if r['width_dp'] == 100], [r for r in pairs if r['width_dp'] == 400])]
print()
print(f"ŵ 400 / ŵ 100 wall time, run by run: {', '.join(f'{x:.2f}' for x in ratio)}; "
      f"median {statistics.median(ratio):.2f}")
off = med.get((400, '--set contact.skip_resting=false'))
if off:
    print(f"ŵ 400 with the dormant blocks off / on: {off / med[(400, '')]:.2f}")
PY
cat docs/results/scale-cost/table.md
