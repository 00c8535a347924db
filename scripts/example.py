"""Load a kedsweep run with pandas and with Polars, pick one case's series and draw its
x–vx phase diagram (the paper's Figs. 3–11 plot x, y and z this way).

    python scripts/example.py results/paper [LABEL]

Needs pandas, polars and pyarrow; matplotlib for the figure (else it prints the data)."""
import sys

import pandas as pd
import polars as pl

out = sys.argv[1] if len(sys.argv) > 1 else "results/paper"

# pandas: a directory of parts is one table.
cases = pd.read_parquet(f"{out}/cases")
print(cases[["index", "label", "status", "f1_hz", "max_abs_x_m", "valid"]].sort_values("index").to_string(index=False))
label = sys.argv[2] if len(sys.argv) > 2 else cases.sort_values("index")["label"].iloc[0]
case_id = cases.loc[cases["label"] == label, "case_id"].iloc[0]

# Polars: glob the parts; filter one case lazily (only its row groups are read).
series = (
    pl.scan_parquet(f"{out}/series/*.parquet")
    .filter(pl.col("case_id") == case_id)
    .sort("t_s")
    .collect()
)
print(f"{label}: {series.height} samples from t = 0 to {series['t_s'].max()} s")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print(series.select(["t_s", "x_m", "vx_m_s"]).head(10))
else:
    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, (q, v) in zip(axes, [("x_m", "vx_m_s"), ("y_m", "vy_m_s"), ("z_m", "vz_m_s")]):
        ax.plot(series[q], series[v], lw=0.6)
        ax.set_xlabel(q.replace("_m", " (m)"))
        ax.set_ylabel(v.replace("_m_s", " (m/s)"))
    fig.suptitle(label)
    fig.tight_layout()
    fig.savefig(f"{label}.png", dpi=120)
    print(f"wrote {label}.png")
