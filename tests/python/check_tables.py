#!/usr/bin/env python3
"""Interoperability: pyarrow, DuckDB, polars, pandas and fastparquet read every wvbi table with the
columns, types and nullability documented in schemas/tables/*.md, followed by the parameter block
that `wvbi.parameter_columns` lists (schemas/README.md, "Parameter columns"), and the wvbi
key-value metadata; a dashboard groups by a parameter without a join.

usage: check_tables.py TABLES_DIR SCHEMAS_TABLES_DIR [--require-all] [--expect-parameters a,b,...]
       [--optional t1,t2,...]   (documented tables the folder may lack: checked when present)
"""
import json
import os
import sys
import time

import pyarrow.parquet as pq

DUCKDB_TYPES = {
    "string": "VARCHAR",
    "double": "DOUBLE",
    "int64": "BIGINT",
    "uint64": "UBIGINT",
    "bool": "BOOLEAN",
}
# The leading parameter columns have fixed types (schemas/README.md).
LEADING = {
    "basic_wind_speed_mps": "double",
    "vehicle_speed_kmh": "double",
    "seed": "uint64",
    "solver": "string",
}
OPTIONAL_READERS = ["duckdb", "polars", "pandas", "fastparquet"]


def documented(md_path):
    cols = []
    with open(md_path) as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 4 or cells[0] == "column" or cells[0].startswith("---"):
                continue
            cols.append((cells[0], cells[1], cells[2] == "yes"))
    return cols


def readers(require_all):
    found = {}
    for name in OPTIONAL_READERS:
        try:
            found[name] = __import__(name)
        except ImportError:
            if require_all:
                print(f"FAIL: {name} is not installed")
                sys.exit(1)
    return found


def main():
    tables_dir, docs_dir = sys.argv[1], sys.argv[2]
    require_all = "--require-all" in sys.argv
    expect = None
    if "--expect-parameters" in sys.argv:
        expect = sys.argv[sys.argv.index("--expect-parameters") + 1].split(",")
    optional = []
    if "--optional" in sys.argv:
        optional = sys.argv[sys.argv.index("--optional") + 1].split(",")
    mods = readers(require_all)
    failures = []
    checked = 0
    for md in sorted(os.listdir(docs_dir)):
        if not md.endswith(".md"):
            continue
        name = md[:-3]
        want = documented(os.path.join(docs_dir, md))
        path = os.path.join(tables_dir, name + ".parquet")
        if not os.path.exists(path):
            if name not in optional:
                failures.append(f"{name}: {path} is missing")
            continue
        table = pq.read_table(path)
        file_meta = pq.ParquetFile(path).metadata.metadata or {}
        meta = {k.decode(): v.decode() for k, v in file_meta.items()}
        schema_meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
        block = json.loads(meta.get("wvbi.parameter_columns", "[]"))
        own = [c for c, _, _ in want]
        if expect is not None and "run_id" in own and name != "run_parameters":
            want_block = [p for p in expect if p not in own]
            if block != want_block:
                failures.append(f"{name}: parameter columns {block}, expected {want_block}")
        got = [(f.name, str(f.type), f.nullable) for f in table.schema]
        if got[: len(want)] != want:
            failures.append(f"{name}: pyarrow reads {got[:len(want)]}, documented {want}")
        extra = got[len(want):]
        if [c for c, _, _ in extra] != block:
            failures.append(f"{name}: columns after the documented ones {extra}, wvbi.parameter_columns {block}")
        for c, t, nullable in extra:
            if not nullable:
                failures.append(f"{name}: parameter column {c} is not nullable")
            if c in LEADING and t != LEADING[c]:
                failures.append(f"{name}: parameter column {c} is {t}, expected {LEADING[c]}")
            if t not in DUCKDB_TYPES:
                failures.append(f"{name}: parameter column {c} has type {t}")
        all_cols = want + [(c, t, n) for c, t, n in extra]
        if schema_meta.get("wvbi.table") != name:
            failures.append(f"{name}: Arrow schema metadata wvbi.table = {schema_meta.get('wvbi.table')}")
        for key in ("wvbi.table", "wvbi.table_schema_version", "wvbi.program_version", "wvbi.parameter_columns"):
            if key not in meta:
                failures.append(f"{name}: key-value metadata has no {key}")
        if meta.get("wvbi.table") != name:
            failures.append(f"{name}: wvbi.table = {meta.get('wvbi.table')}")
        n_rows = table.num_rows
        duckdb = mods.get("duckdb")
        if duckdb is not None:
            rel = duckdb.sql(f"DESCRIBE SELECT * FROM read_parquet('{path}')").fetchall()
            dgot = [(r[0], r[1]) for r in rel]
            dwant = [(c, DUCKDB_TYPES[t]) for c, t, _ in all_cols]
            if dgot != dwant:
                failures.append(f"{name}: duckdb reads {dgot}, expected {dwant}")
            n = duckdb.sql(f"SELECT count(*) FROM read_parquet('{path}')").fetchall()[0][0]
            if n != n_rows:
                failures.append(f"{name}: duckdb counts {n} rows, pyarrow {n_rows}")
        polars = mods.get("polars")
        if polars is not None:
            df = polars.read_parquet(path)
            if df.columns != [c for c, _, _ in all_cols] or df.height != n_rows:
                failures.append(f"{name}: polars reads {df.columns} ({df.height} rows)")
        pandas = mods.get("pandas")
        if pandas is not None:
            df = pandas.read_parquet(path)
            if list(df.columns) != [c for c, _, _ in all_cols] or len(df) != n_rows:
                failures.append(f"{name}: pandas reads {list(df.columns)} ({len(df)} rows)")
        fastparquet = mods.get("fastparquet")
        if fastparquet is not None:
            try:
                df = fastparquet.ParquetFile(path).to_pandas()
            except Exception as e:  # the reader's own error is the finding
                failures.append(f"{name}: fastparquet cannot read it: {e!r}")
            else:
                if list(df.columns) != [c for c, _, _ in all_cols] or len(df) != n_rows:
                    failures.append(f"{name}: fastparquet reads {list(df.columns)} ({len(df)} rows)")
                # Same values as pyarrow, column by column (floats bit for bit, nulls as nulls).
                ref = table.to_pandas()
                import pandas as pd

                def norm(values):
                    return [None if pd.isna(v) else v for v in values]

                for c, _, _ in all_cols:
                    if norm(ref[c].tolist()) != norm(df[c].tolist()):
                        failures.append(f"{name}: fastparquet reads other values in {c}")
                        break
        checked += 1
    # The dashboard query of the issue, as written, when the comfort table has the speed.
    duckdb = mods.get("duckdb")
    comfort = os.path.join(tables_dir, "comfort.parquet")
    if duckdb is not None and "vehicle_speed_kmh" in pq.read_schema(comfort).names:
        os.chdir(tables_dir)
        rows = duckdb.sql(
            "SELECT vehicle_speed_kmh, avg(weighted_rms_mps2) FROM 'comfort.parquet' GROUP BY 1 ORDER BY 1"
        ).fetchall()
        if not rows or any(r[1] is None for r in rows):
            failures.append(f"the GROUP BY vehicle_speed_kmh query gives {rows}")
        else:
            print("SELECT vehicle_speed_kmh, avg(weighted_rms_mps2) FROM 'comfort.parquet' GROUP BY 1:", rows)
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    print(f"check_tables: {checked} tables read with the documented types by pyarrow"
          + "".join(f", {m}" for m in mods))


if __name__ == "__main__":
    main()
