"""Compares two kedsweep output directories table by table, row by row, ignoring only
the columns that measure the machine (wall_time_s). Exit 0 if identical.

    python scripts/compare_runs.py OUT_A OUT_B"""
import sys

import pyarrow.parquet as pq

a, b = sys.argv[1], sys.argv[2]
keys = {"cases": ["case_id"], "series": ["case_id", "t_s"], "limbs": ["case_id", "limb"]}
different = []
for table, key in keys.items():
    ta = pq.read_table(f"{a}/{table}").drop_columns(["wall_time_s"] if table == "cases" else []).to_pandas()
    tb = pq.read_table(f"{b}/{table}").drop_columns(["wall_time_s"] if table == "cases" else []).to_pandas()
    ta = ta.sort_values(key).reset_index(drop=True).astype(str)
    tb = tb.sort_values(key).reset_index(drop=True).astype(str)
    same = ta.shape == tb.shape and list(ta.columns) == list(tb.columns) and ta.equals(tb)
    print(f"{table}: {len(ta)} vs {len(tb)} rows, {'identical' if same else 'DIFFERENT'}")
    if not same:
        different.append(table)
sys.exit(1 if different else 0)
