"""How right a run's ETA was: docs/eta_check.py PROGRESS.log [PROGRESS.log ...]

Reads the log a run writes with SHOCKJET_PROGRESS_LOG=FILE (one line per
update: wall s, step, total steps, τ, the bar's estimate of the time left
in s, indicatif's in s, row updates so far) and prints, at 10, 25, 50 and
75 % of the steps, the relative error of the bar's estimate (and of
indicatif's, where a terminal was attached) against the time the run then
really took: (estimate − actual) / actual. Only complete lines count; the
last line's wall time is the end of the run.
"""
import math
import sys

print("| log | steps | wall (s) | bar's ETA at 10 / 25 / 50 / 75 % | indicatif's |")
print("|---|---|---|---|---|")
for path in sys.argv[1:]:
    rows = []
    for line in open(path):
        f = line.split()
        if len(f) >= 6:
            try:
                rows.append([float(x) for x in f[:6]])
            except ValueError:
                pass
    end_wall, end_step, total = rows[-1][0], rows[-1][1], rows[-1][2]
    bar, ind = [], []
    for frac in (0.10, 0.25, 0.50, 0.75):
        r = next(r for r in rows if r[1] >= frac * end_step)
        actual = end_wall - r[0]
        bar.append(f"{(r[4] - actual) / actual * 100:+.0f} %")
        ind.append("–" if math.isnan(r[5]) else f"{(r[5] - actual) / actual * 100:+.0f} %")
    note = "" if end_step == total else f" (stopped at {end_step:.0f} of {total:.0f})"
    print(f"| {path}{note} | {end_step:.0f} | {end_wall:.0f} | {', '.join(bar)} | {', '.join(ind)} |")
