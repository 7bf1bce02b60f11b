"""The timestep convergence study of models/jaco2_3f/README.md.

Run the paper design at 28 attempts per configuration once per timestep, e.g. for 0.004 s:

    sed 's/@DT@/0.004/; s/@NAME@/dt0004/' models/jaco2_3f/studies/timestep.toml > /tmp/dt0004.toml
    graspx run /tmp/dt0004.toml --until simulate

(likewise 0.001 -> dt0001, 0.002 -> dt0002, 0.01 -> dt001), then `python3 timestep_compare.py DIR`
with DIR holding the four output folders. Needs pyarrow, pandas and numpy.
"""
import sys, pyarrow.parquet as pq, pandas as pd, numpy as np
runs = {}
for dt, name in [(0.001,'dt0001'),(0.002,'dt0002'),(0.004,'dt0004'),(0.01,'dt001')]:
    try:
        t = pq.read_table(f'{sys.argv[1]}/{name}/episodes.parquet').to_pandas()
    except Exception as e:
        continue
    t = t.set_index(['shape','size','orientation','attempt_in_config']).sort_index()
    runs[dt] = t
ref = runs[min(runs)]
print(f"reference timestep {min(runs)} s, {len(ref)} attempts")
print("| timestep (s) | success rate | label agreement with 0.001 s | saved proximal angle, mean / 95th pct abs diff (mrad) | saved object position, mean / 95th pct diff (mm) | saved distal gap, mean / 95th pct abs diff (mm) | steps per attempt |")
print("|---|---|---|---|---|---|---|")
for dt, t in sorted(runs.items()):
    t = t.loc[ref.index]
    agree = (t.success == ref.success).mean()
    prox = np.abs(np.stack(t['closed.proximal']) - np.stack(ref['closed.proximal'])).mean(axis=1)
    obj = np.linalg.norm(np.stack(t['closed.object_pos']) - np.stack(ref['closed.object_pos']), axis=1)
    gap = np.abs(t['closed.distal_gap'] - ref['closed.distal_gap'])
    print(f"| {dt} | {t.success.mean():.3f} | {agree:.3f} | {1000*prox.mean():.2f} / {1000*np.percentile(prox,95):.2f} | {1000*obj.mean():.2f} / {1000*np.percentile(obj,95):.2f} | {1000*gap.mean():.2f} / {1000*np.percentile(gap,95):.2f} | {t.steps.mean():.0f} |")
print()
print("success rate by orientation")
print(pd.DataFrame({dt: t.groupby('orientation').success.mean() for dt, t in sorted(runs.items())}).round(3).to_string())
