"""DuckDB reads a wvbi run folder: the per-run parts directly (key=value partitioned, no merge
step) and the sweep tables, and both agree. Usage: check_sweep.py DIR RUNS VEHICLE_SPEEDS."""
import sys

import duckdb

d, runs, speeds = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
c = duckdb.connect()


def one(sql):
    return c.sql(sql).fetchall()[0][0]


assert one(f"select count(*) from '{d}/tables/runs.parquet'") == runs
# Runs whose truck overturned have no log and no comfort rows.
logged = one(f"select count(*) from '{d}/tables/runs.parquet' where status = 'ok'")
assert logged + one(f"select count(*) from '{d}/tables/runs.parquet' where status = 'overturned'") == runs
assert one(f"select count(*) from read_parquet('{d}/parts/runs/*/*.parquet', hive_partitioning = true)") == runs
# The partition key is the run id.
assert one(f"select count(*) from read_parquet('{d}/parts/runs/*/*.parquet', hive_partitioning = true) where run = run_id") == runs
for t in ["peak_envelope", "comfort", "third_octave", "safety", "spectra"]:
    a = one(f"select count(*) from '{d}/tables/{t}.parquet'")
    b = one(f"select count(*) from read_parquet('{d}/parts/{t}/*/*.parquet')")
    assert a == b and a > 0, (t, a, b)
# The critical wind curve: a seed row and five statistics per vehicle speed.
rows = c.sql(f"select vehicle_speed_kmh, statistic, critical_basic_wind_speed_mps, lower_basic_wind_speed_mps, upper_basic_wind_speed_mps from '{d}/tables/critical_wind.parquet' order by vehicle_speed_kmh").fetchall()
assert len([r for r in rows if r[1] == "seed"]) >= speeds, rows
print("critical wind curve (seed rows):")
for r in rows:
    if r[1] == "seed":
        print(f"  V = {r[0]} km/h: U_b,crit = {r[2]} m/s (between {r[3]} and {r[4]})")
# Comfort at the seat and the peak envelope along the sidewalk, joined with the parameters.
n = one(f"""select count(*) from '{d}/tables/comfort.parquet' c
            join '{d}/tables/run_parameters.parquet' p on c.run_id = p.run_id
            where c.location = 'seat' and p.parameter = 'vehicle_speed_kmh'""")
assert n == 2 * logged, n
peak = one(f"select max(peak_mps2) from '{d}/tables/peak_envelope.parquet' where location = 'sidewalk'")
assert peak > 0
print(f"runs {runs} ({logged} with a log), seat comfort rows {n}, largest sidewalk peak {peak:.3f} m/s2")
# The typed parameter columns: the dashboard query without a join gives what the join gives.
direct = c.sql(f"""select vehicle_speed_kmh, avg(weighted_rms_mps2) from '{d}/tables/comfort.parquet'
                   group by 1 order by 1""").fetchall()
joined = c.sql(f"""select p.value_number, avg(c.weighted_rms_mps2) from '{d}/tables/comfort.parquet' c
                   join '{d}/tables/run_parameters.parquet' p on c.run_id = p.run_id
                   where p.parameter = 'vehicle_speed_kmh' group by 1 order by 1""").fetchall()
# (the same rows averaged: equal up to the summation order)
assert len(direct) == speeds and all(a[0] == b[0] and abs(a[1] - b[1]) <= 1e-12 * abs(b[1])
                                     for a, b in zip(direct, joined)), (direct, joined)
print("avg weighted rms by vehicle speed (no join):", direct)
