"""Natural and recorded success rates of a run, per shape, size and orientation.

    python3 experiments/scripts/success_rates.py results/paper/episodes.parquet > results/paper/tables/success_rates.md

`episodes.parquet` keeps every simulated attempt with its `recorded` flag (the class balance's
verdict), so the natural rate is over all attempts and the recorded rate over the data set.
Needs pyarrow and pandas.
"""
import sys

import pyarrow.parquet as pq

columns = ["shape", "size", "orientation", "recorded", "success"]
t = pq.read_table(sys.argv[1], columns=columns).to_pandas()


def table(keys):
    rows = []
    for key, g in t.groupby(keys, sort=False):
        key = key if isinstance(key, tuple) else (key,)
        r = g[g.recorded]
        rows.append(list(key) + [len(g), f"{g.success.mean():.3f}", len(r), f"{r.success.mean():.3f}" if len(r) else "–"])
    head = keys + ["attempts", "natural success rate", "recorded", "recorded success rate"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


r = t[t.recorded]
print(f"# Success rates: natural (every attempt) and recorded (the class balance's data set)\n")
print(f"All: {len(t)} attempts, natural {t.success.mean():.3f}; {len(r)} recorded, {r.success.mean():.3f}.\n")
for keys in (["orientation"], ["shape"], ["size"], ["shape", "size", "orientation"]):
    print(f"## By {', '.join(keys)}\n")
    print(table(keys))
    print()
