"""Cost per unit of τ from a run's progress log:
docs/progress_cost.py PROGRESS.log GRAINS

The log (SHOCKJET_PROGRESS_LOG, with the row-update column) gives, per τ
interval [k, k+1): the wall time per step (ms), the awake rows per step,
their share of the GRAINS rows, and the wall time per awake row (ns).
Lines cut short are skipped. Prints a Markdown table.
"""
import sys

rows = []
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) >= 7:
        try:
            rows.append([float(x) for x in f[:7]])
        except ValueError:
            pass
grains = float(sys.argv[2])
print("| τ | cost per step (ms) | awake rows per step | share of the ring | ns per awake row |")
print("|---|---|---|---|---|")
k = 0
while True:
    span = [r for r in rows if k <= r[3] < k + 1]
    if len(span) < 2:
        break
    a, b = span[0], span[-1]
    steps, wall, awake = b[1] - a[1], b[0] - a[0], b[6] - a[6]
    print(f"| {k}–{k + 1} | {wall / steps * 1e3:.1f} | {awake / steps:.0f} | "
          f"{awake / steps / grains * 100:.1f} % | {wall / awake * 1e9:.1f} |")
    k += 1
