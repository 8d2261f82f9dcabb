#!/usr/bin/env python3
"""Paper fig. 12(c) from Python: the one-third-octave rms of the vertical acceleration at the
driver's seat at V = 60 km/h, per basic wind speed (no wind, 5, 15, 20, 25 m/s: the paper's
[report] winds), against the ISO 2631:1978 fatigue-decreased proficiency boundary (1 min) and
the reduced comfort boundary, as wvbi's report draws it (fig12c_seat_third_octave_vertical_*).

    python3 python/examples/paper_figure.py [--out DIR] [--cli PATH/TO/wvbi]

It runs the paper's pipeline (pipelines/paper.toml) narrowed to those five runs through
``wvbi.run``, reads the ``third_octave`` table through the Arrow PyCapsule interface (pyarrow),
draws the figure with matplotlib into DIR/fig12c_seat_third_octave_vertical_60kmh.png and
checks every number it draws, exiting non-zero on any difference:

1. against the CLI's table: ``wvbi run`` with the same ``--set`` writes the same rows, value for
   value (the CLI is $WVBI_EXE, else target/release/wvbi, or --cli);
2. against wvbi.signal on the run's log: ``ThirdOctaveBands.rms`` of the seat channel that
   ``read_log`` decodes gives each band's rms exactly;
3. against the limit curves' definition: log-log interpolation of the break points in
   data/limits/*.csv (a48 sqrt(4/f), a48, a48 f/8 for the FDP boundary), to 1e-12.

A run in which the truck overturns has no seat record: it is named on the figure, not drawn.
About 10 s on 2 cores (two sweeps of five runs).
"""

from __future__ import annotations

import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pyarrow as pa  # noqa: E402
import pyarrow.parquet as pq  # noqa: E402

import wvbi  # noqa: E402
import wvbi.signal as ws  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PIPELINE = ROOT / "pipelines/paper.toml"
VEHICLE_KMH = 60.0
WINDS_MPS = [5.0, 15.0, 20.0, 25.0]  # pipelines/paper.toml [report] basic_wind_speeds_mps
SET = {"sweep.basic_wind_speed_mps": WINDS_MPS, "sweep.vehicle_speed_kmh": [VEHICLE_KMH]}
STAGES = "simulate,analyze,aggregate"
LOCATION, AXIS = "seat", "vertical"
FDP = "iso2631_1978_fdp_1min_vertical"
# The columns the figure draws, and what identifies a row.
DRAWN = ["band_center_hz", "rms_mps2", "limit_mps2"]
KEY = ["basic_wind_speed_mps", "limit_curve", "band_nominal_hz"]


def fail(message: str) -> None:
    raise SystemExit(f"paper_figure: {message}")


def seat_rows(table: pa.Table) -> list[dict]:
    """The seat's vertical rows of the third_octave table at the figure's vehicle speed."""
    rows = [
        r
        for r in table.to_pylist()
        if r["location"] == LOCATION and r["axis"] == AXIS and r["vehicle_speed_kmh"] == VEHICLE_KMH
    ]
    return sorted(rows, key=lambda r: tuple(r[k] for k in KEY))


def cli_table(cli: Path, out: Path) -> pa.Table:
    """The third_octave table `wvbi run` writes for the same pipeline and overrides."""
    sets = []
    for key, value in SET.items():
        sets += ["--set", f"{key}=[{','.join(repr(v) for v in value)}]"]
    subprocess.run(
        [str(cli), "run", str(PIPELINE), "--out", str(out), "--jobs", "2", "--quiet",
         "--stages", STAGES, *sets],
        check=True, capture_output=True,
    )  # fmt: skip
    return pq.read_table(out / "tables/third_octave.parquet")


def check_against_cli(mine: list[dict], theirs: list[dict]) -> None:
    if [tuple(r[k] for k in KEY) for r in mine] != [tuple(r[k] for k in KEY) for r in theirs]:
        fail("the CLI's third_octave table has other bands, winds or curves than wvbi.run's")
    for a, b in zip(mine, theirs):
        for column in DRAWN:
            if a[column] != b[column]:
                fail(f"{column} at {[a[k] for k in KEY]}: {a[column]!r} (Python) vs "
                     f"{b[column]!r} (CLI)")  # fmt: skip


def check_against_the_log(folder: wvbi.RunFolder, rows: list[dict]) -> int:
    """Each drawn band rms is ThirdOctaveBands.rms of the seat channel of the run's log."""
    checked = 0
    runs = {r["run_id"] for r in rows}
    for run_id in sorted(runs):
        log = wvbi.read_log(folder.path / "logs" / f"{run_id}.mcap")
        seat = log["/vehicle/seat/acceleration"]
        mine = [r for r in rows if r["run_id"] == run_id and r["limit_curve"] == FDP]
        bands = ws.ThirdOctaveBands(mine[0]["band_nominal_hz"], mine[-1]["band_nominal_hz"])
        if list(bands.center_hz) != [r["band_center_hz"] for r in mine]:
            fail(f"run {run_id}: the table's bands are not ThirdOctaveBands'")
        got = bands.rms(seat[AXIS], seat.sample_rate_hz)
        want = np.array([r["rms_mps2"] for r in mine])
        if not np.array_equal(got, want):
            worst = int(np.argmax(np.abs(got - want)))
            fail(f"run {run_id}: band {bands.labels[worst]} Hz rms {got[worst]!r} from the "
                 f"log, {want[worst]!r} in the table")  # fmt: skip
        checked += len(mine)
    return checked


def limit_curve(name: str) -> tuple[np.ndarray, np.ndarray]:
    """The break points (Hz, m/s2) of data/limits/<name>.csv."""
    with open(ROOT / "data/limits" / f"{name}.csv", newline="") as file:
        lines = [line for line in file if not line.startswith("#")]
    points = [(float(r["freq_hz"]), float(r["accel_mps2"])) for r in csv.DictReader(lines)]
    f, a = zip(*points)
    return np.array(f), np.array(a)


def check_limits(rows: list[dict]) -> int:
    checked = 0
    for name in sorted({r["limit_curve"] for r in rows}):
        f, a = limit_curve(name)
        for r in (r for r in rows if r["limit_curve"] == name):
            fc = r["band_center_hz"]
            if not f[0] <= fc <= f[-1]:
                if r["limit_mps2"] is not None:
                    fail(f"{name}: a limit at {fc} Hz, outside the curve's {f[0]}-{f[-1]} Hz")
                continue
            want = math.exp(np.interp(math.log(fc), np.log(f), np.log(a)))
            if abs(r["limit_mps2"] / want - 1.0) > 1e-12:
                fail(f"{name} at {fc} Hz: {r['limit_mps2']} in the table, {want} by its definition")
            checked += 1
    if checked == 0:
        fail("no band with a limit")
    return checked


def draw(rows: list[dict], overturned: list[float], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7.0, 5.0), layout="constrained")
    winds = sorted({r["basic_wind_speed_mps"] for r in rows})
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(len(winds), 1)))
    for u, colour in zip(winds, colours):
        pts = [r for r in rows if r["basic_wind_speed_mps"] == u and r["limit_curve"] == FDP]
        label = "no wind" if u == 0.0 else f"$U_b$ = {u:g} m/s"
        ax.plot([r["band_center_hz"] for r in pts], [r["rms_mps2"] for r in pts],
                marker="o", markersize=3.5, color=colour, label=label)  # fmt: skip
    styles = {
        FDP: ("k", "--", "fatigue-decreased proficiency, 1 min (ISO 2631:1978)"),
        "iso2631_1978_reduced_comfort_1min_vertical": ("0.45", ":", "reduced comfort, 1 min"),
    }
    for name in sorted({r["limit_curve"] for r in rows}):
        pts = sorted({(r["band_center_hz"], r["limit_mps2"]) for r in rows
                      if r["limit_curve"] == name and r["limit_mps2"] is not None})  # fmt: skip
        colour, style, label = styles.get(name, ("0.5", ":", name.replace("_", " ")))
        ax.plot(*zip(*pts), color=colour, linestyle=style, linewidth=1.2, label=label)
    for u in overturned:
        ax.plot([], [], " ", label=f"$U_b$ = {u:g} m/s: the truck overturns (not drawn)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("one-third-octave band centre frequency (Hz)")
    ax.set_ylabel("band rms vertical acceleration (m/s$^2$)")
    ax.set_title(f"Seat third-octave rms, vertical, V = {VEHICLE_KMH:g} km/h (paper fig. 12c)")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="folder for the runs and the figure "
                        "(default: a new temporary folder)")  # fmt: skip
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    parser.add_argument("--cli", type=Path,
                        default=Path(os.environ.get("WVBI_EXE", target / "release/wvbi")),
                        help="the wvbi binary whose tables are the reference")  # fmt: skip
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="wvbi_paper_figure_"))
    out.mkdir(parents=True, exist_ok=True)
    if not args.cli.exists():
        fail(f"no wvbi binary at {args.cli} (cargo build --release --bin wvbi, or --cli)")
    t0 = time.perf_counter()

    folder = wvbi.run(PIPELINE, out=out / "python", set=SET, jobs=2, stages=STAGES, replace=True)
    if folder.failed:
        fail(f"{folder.failed} run(s) failed: {folder.failed_runs}")
    runs = pa.table(folder["runs"]).to_pylist()
    overturned = sorted(r["basic_wind_speed_mps"] for r in runs if r["status"] == "overturned")
    rows = seat_rows(pa.table(folder["third_octave"]))  # the Arrow PyCapsule interface
    drawn_winds = sorted({r["basic_wind_speed_mps"] for r in rows})
    if not drawn_winds or drawn_winds[0] != 0.0 or len(drawn_winds) + len(overturned) != 5:
        fail(f"expected the no-wind run and {WINDS_MPS} m/s, drawn {drawn_winds}, "
             f"overturned {overturned}")  # fmt: skip

    check_against_cli(rows, seat_rows(cli_table(args.cli, out / "cli")))
    from_log = check_against_the_log(folder, rows)
    limits = check_limits(rows)

    path = out / f"fig12c_seat_third_octave_vertical_{VEHICLE_KMH:g}kmh.png"
    draw(rows, overturned, path)
    fdp = [r for r in rows if r["limit_curve"] == FDP and r["limit_mps2"] is not None]
    worst = max(fdp, key=lambda r: r["rms_mps2"] / r["limit_mps2"])
    print(f"{path}: {len(drawn_winds)} wind speeds drawn, overturned at {overturned} m/s")
    print(f"  {len(rows)} rows equal to the CLI's table, {from_log} band rms equal to "
          f"ThirdOctaveBands.rms of the logs, {limits} limits equal to data/limits")
    print(f"  highest rms / FDP limit: {worst['rms_mps2'] / worst['limit_mps2']:.3f} at "
          f"{worst['band_nominal_hz']:g} Hz, U_b = {worst['basic_wind_speed_mps']:g} m/s")
    print(f"  {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    sys.exit(main())
