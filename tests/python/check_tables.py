#!/usr/bin/env python3
"""Interoperability: pyarrow (and DuckDB when installed) read every wvbi table with the columns,
types and nullability documented in schemas/tables/*.md, and the wvbi key-value metadata.

usage: check_tables.py TABLES_DIR SCHEMAS_TABLES_DIR [--require-duckdb]
"""
import os
import sys

import pyarrow.parquet as pq

DUCKDB_TYPES = {"string": "VARCHAR", "double": "DOUBLE", "int64": "BIGINT", "bool": "BOOLEAN"}


def documented(md_path):
    cols = []
    with open(md_path) as f:
        for line in f:
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 4 or cells[0] == "column" or cells[0].startswith("---"):
                continue
            cols.append((cells[0], cells[1], cells[2] == "yes"))
    return cols


def main():
    tables_dir, docs_dir = sys.argv[1], sys.argv[2]
    require_duckdb = "--require-duckdb" in sys.argv
    try:
        import duckdb
    except ImportError:
        duckdb = None
        if require_duckdb:
            print("FAIL: duckdb is not installed")
            sys.exit(1)
    failures = []
    checked = 0
    for md in sorted(os.listdir(docs_dir)):
        if not md.endswith(".md"):
            continue
        name = md[:-3]
        want = documented(os.path.join(docs_dir, md))
        path = os.path.join(tables_dir, name + ".parquet")
        if not os.path.exists(path):
            failures.append(f"{name}: {path} is missing")
            continue
        table = pq.read_table(path)
        got = [(f.name, str(f.type), f.nullable) for f in table.schema]
        if got != want:
            failures.append(f"{name}: pyarrow reads {got}, documented {want}")
        # The Parquet file's key-value metadata (and the Arrow schema's, which pyarrow shows).
        file_meta = pq.ParquetFile(path).metadata.metadata or {}
        meta = {k.decode(): v.decode() for k, v in file_meta.items()}
        schema_meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
        if schema_meta.get("wvbi.table") != name:
            failures.append(f"{name}: Arrow schema metadata wvbi.table = {schema_meta.get('wvbi.table')}")
        for key in ("wvbi.table", "wvbi.table_schema_version", "wvbi.program_version"):
            if key not in meta:
                failures.append(f"{name}: key-value metadata has no {key}")
        if meta.get("wvbi.table") != name:
            failures.append(f"{name}: wvbi.table = {meta.get('wvbi.table')}")
        if duckdb is not None:
            rel = duckdb.sql(f"DESCRIBE SELECT * FROM read_parquet('{path}')").fetchall()
            dgot = [(r[0], r[1]) for r in rel]
            dwant = [(c, DUCKDB_TYPES[t]) for c, t, _ in want]
            if dgot != dwant:
                failures.append(f"{name}: duckdb reads {dgot}, expected {dwant}")
            n = duckdb.sql(f"SELECT count(*) FROM read_parquet('{path}')").fetchall()[0][0]
            if n != table.num_rows:
                failures.append(f"{name}: duckdb counts {n} rows, pyarrow {table.num_rows}")
        checked += 1
    if failures:
        for f in failures:
            print("FAIL:", f)
        sys.exit(1)
    print(f"check_tables: {checked} tables read with the documented types by pyarrow" + (" and duckdb" if duckdb else ""))


if __name__ == "__main__":
    main()
