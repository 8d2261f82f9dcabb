"""Issue 12 part 2 (run: python3 benches/parquet_encoding.py DIR/tables [N]).

Size and read speed of wvbi's sweep tables with the float64 columns PLAIN (as wvbi writes them
now) against BYTE_STREAM_SPLIT (as it wrote them before issue 12 part 2), both ZSTD: each table is
rewritten with pyarrow in the before encoding, then every reader reads both, alternating, and the
median of N reads is kept. Usage: encoding_bench.py TABLES_DIR [N]."""
import statistics, sys, tempfile, time, os
import pyarrow as pa, pyarrow.parquet as pq, duckdb, polars as pl

d = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 7
tmp = tempfile.mkdtemp()
readers = {
    "pyarrow": lambda p: pq.read_table(p),
    "duckdb": lambda p: duckdb.sql(f"select * from '{p}'").arrow(),
    "polars": lambda p: pl.read_parquet(p),
}
try:
    import fastparquet
    readers["fastparquet"] = lambda p: fastparquet.ParquetFile(p).to_pandas()
except ImportError:
    pass
tot = {"plain": 0, "bss": 0}
times = {r: {"plain": 0.0, "bss": 0.0} for r in readers}
print(f"{'table':24} {'rows':>8} {'PLAIN B':>10} {'BSS B':>10} " + " ".join(f"{r+' P/B ms':>22}" for r in readers))
for name in sorted(os.listdir(d)):
    if not name.endswith(".parquet"):
        continue
    plain = os.path.join(d, name)
    t = pq.read_table(plain)
    floats = [f.name for f in t.schema if pa.types.is_float64(f.type)]
    bss = os.path.join(tmp, name)
    pq.write_table(t, bss, compression="zstd", use_dictionary=[f.name for f in t.schema if pa.types.is_string(f.type)],
                   use_byte_stream_split=floats or False)
    sp, sb = os.path.getsize(plain), os.path.getsize(bss)
    tot["plain"] += sp; tot["bss"] += sb
    cells = []
    for r, f in readers.items():
        res = {"plain": [], "bss": []}
        for _ in range(n):
            for k, p in (("plain", plain), ("bss", bss)):
                t0 = time.perf_counter()
                try:
                    f(p)
                    res[k].append(time.perf_counter() - t0)
                except Exception as e:
                    res[k].append(float("nan"))
        mp, mb = statistics.median(res["plain"]), statistics.median(res["bss"])
        times[r]["plain"] += mp; times[r]["bss"] += mb
        cells.append(f"{mp*1e3:9.2f} / {mb*1e3:9.2f}")
    print(f"{name:24} {t.num_rows:8} {sp:10} {sb:10} " + " ".join(f"{c:>22}" for c in cells))
print(f"total bytes PLAIN {tot['plain']} BSS {tot['bss']} (PLAIN/BSS {tot['plain']/tot['bss']:.3f})")
for r in readers:
    p, b = times[r]["plain"], times[r]["bss"]
    print(f"{r}: all tables {p*1e3:.1f} ms PLAIN vs {b*1e3:.1f} ms BSS (ratio {p/b:.3f})")
