"""Reads every table of a kedsweep run with pyarrow, pandas and Polars and checks types,
row counts, provenance metadata and that the libraries see the same values.

Usage: python scripts/interop.py OUT CASES SERIES_ROWS_PER_CASE
Prints one line per check and a closing 'interop: N passed, N failed'."""
import glob
import json
import math
import sys

import pandas as pd
import polars as pl
import pyarrow as pa
import pyarrow.parquet as pq

out, n_cases, series_per_case = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
manifest = json.load(open(f"{out}/manifest.json"))
passed = failed = 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print(f"ok   {name}")
    else:
        failed += 1
        print(f"FAIL {name} {detail}")


by = manifest.get("created_by") or {}
check("manifest: the creating run's provenance",
      all(k in by for k in ["git_revision", "git_dirty", "rustc", "host", "command_line", "threads",
                            "shard", "started_unix_s"]), str(by))
runs = [json.load(open(p)) for p in glob.glob(f"{out}/runs/*.json")]
check("runs/: every run's start and end time",
      len(runs) >= 1 and all(r["ended_unix_s"] is not None and r["ended_unix_s"] >= r["started_unix_s"]
                             for r in runs), str(runs))

expected_rows = {"cases": n_cases, "series": n_cases * series_per_case, "limbs": 5 * n_cases}
for table, rows in expected_rows.items():
    parts = sorted(glob.glob(f"{out}/{table}/*.parquet"))
    check(f"{table}: only parquet files", len(parts) > 0 and len(parts) == len(glob.glob(f"{out}/{table}/*")))
    arrow = pq.read_table(f"{out}/{table}")
    frame = pd.read_parquet(f"{out}/{table}")
    polars = pl.read_parquet(f"{out}/{table}/*.parquet")
    check(f"{table}: row counts (arrow, pandas, polars)", arrow.num_rows == len(frame) == polars.height == rows,
          f"{arrow.num_rows} {len(frame)} {polars.height} vs {rows}")
    meta = pq.read_metadata(parts[0]).metadata or {}
    check(f"{table}: file key-value metadata", meta.get(b"study_hash", b"").decode() == manifest["study_hash"]
          and meta.get(b"kedsweep_version", b"").decode() == manifest["kedsweep_version"])
    provenance = ["kedsweep_git_revision", "kedsweep_git_dirty", "kedsweep_rustc", "kedsweep_host",
                  "kedsweep_command_line", "kedsweep_threads", "kedsweep_shard",
                  "kedsweep_run_started_unix_s", "kedsweep_written_unix_s"]
    check(f"{table}: provenance in pyarrow's view of the metadata",
          all(k.encode() in meta for k in provenance), str(sorted(meta)))
    schema_meta = arrow.schema.metadata or {}
    check(f"{table}: Arrow schema metadata", schema_meta.get(b"study_hash", b"").decode() == manifest["study_hash"])
    polars_meta = pl.read_parquet_metadata(parts[0])
    check(f"{table}: Polars sees the metadata", polars_meta.get("study_hash") == manifest["study_hash"])
    check(f"{table}: case_id is a string", arrow.schema.field("case_id").type == pa.string()
          and polars.schema["case_id"] == pl.String)

cases_arrow = pq.read_table(f"{out}/cases")
cases = pd.read_parquet(f"{out}/cases")
cases_pl = pl.read_parquet(f"{out}/cases/*.parquet")
types = {
    "index": pa.int64(), "f1_hz": pa.float64(), "diameter_m": pa.float64(), "n_dof": pa.int32(),
    "nonlinear": pa.bool_(), "valid": pa.bool_(), "steps": pa.int64(),
    "label": pa.dictionary(pa.int32(), pa.string()), "status": pa.dictionary(pa.int32(), pa.string()),
    "gravity_m_s2": pa.list_(pa.float64()),
}
for column, t in types.items():
    check(f"cases.{column} is {t}", cases_arrow.schema.field(column).type == t, str(cases_arrow.schema.field(column).type))
check("pandas: label is categorical", isinstance(cases["label"].dtype, pd.CategoricalDtype))
check("polars: status is categorical", cases_pl.schema["status"] in (pl.Categorical, pl.Enum) or str(cases_pl.schema["status"]).startswith("Categorical"))
check("every case ok", set(cases["status"].astype(str)) == {"ok"})
check("pandas and polars agree on max_abs_x_m",
      math.isclose(cases["max_abs_x_m"].sum(), cases_pl["max_abs_x_m"].sum(), rel_tol=0, abs_tol=0))
series = pd.read_parquet(f"{out}/series")
one = series[series["case_id"] == cases["case_id"].iloc[0]].sort_values("t_s")
check("one case's series, ordered in time", len(one) == series_per_case and one["t_s"].is_monotonic_increasing)
series_pl = pl.read_parquet(f"{out}/series/*.parquet").filter(pl.col("case_id") == cases["case_id"].iloc[0]).sort("t_s")
check("polars filters the same series", series_pl["x_m"].to_list() == one["x_m"].tolist())
print(f"interop: {passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
