"""The same numbers as the CLI's tables for the same run, value for value: one run of the quick
pipeline simulated by `wvbi simulate`, analysed by `wvbi analyze`; wvbi.read_log on its log and
wvbi.signal on the seat channel must give the `comfort` and `third_octave` rows exactly (the
analysis weights a 250 Hz record in the frequency domain, `weighting_method`)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

import wvbi
import wvbi.signal as ws


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory, wvbi_exe: Path, root: Path):
    folder = tmp_path_factory.mktemp("quick")
    subprocess.run(
        [
            str(wvbi_exe), "simulate", str(root / "pipelines/quick.toml"),
            "--out", str(folder / "sweep"),
            "--only", "basic_wind_speed_mps=10,vehicle_speed_kmh=80",
        ],
        check=True, capture_output=True,
    )  # fmt: skip
    (log,) = (folder / "sweep/logs").glob("*.mcap")
    subprocess.run(
        [str(wvbi_exe), "analyze", str(log), "--out", str(folder / "analysis")],
        check=True, capture_output=True,
    )  # fmt: skip
    return wvbi.read_log(log), folder / "analysis/tables"


def test_the_log_has_the_reserved_channels(run) -> None:
    log, _ = run
    seat = log["/vehicle/seat/acceleration"]
    assert seat.message_type == "wvbi_msgs/msg/VerticalLateralPoint"
    assert seat.sample_rate_hz == 250.0
    assert seat["vertical"].shape == (len(seat),)
    np.testing.assert_allclose(seat.time_s, np.arange(len(seat)) / 250.0, atol=1e-9)
    control = log["/bridge/control/acceleration"]
    assert control["vertical"].shape == (len(control), len(control.labels))
    assert control.x_m is not None and len(control.x_m) == len(control.labels)
    run_record = log.metadata["wvbi.run"]
    assert run_record["param.basic_wind_speed_mps"] == "10"


def test_comfort_rows_value_for_value(run) -> None:
    log, tables = run
    seat = log["/vehicle/seat/acceleration"]
    rows = [r for r in pq.read_table(tables / "comfort.parquet").to_pylist() if r["location"] == "seat"]
    assert {r["axis"] for r in rows} == {"vertical", "lateral"}
    for row in rows:
        assert row["weighting_method"] == "frequency_domain"
        m = ws.comfort_metrics(
            seat[row["axis"]], seat.sample_rate_hz, row["weighting"], realisation="frequency_domain"
        )
        assert m.weighted_rms_mps2 == row["weighted_rms_mps2"]
        assert m.mtvv_mps2 == row["mtvv_mps2"]
        assert m.vdv_mps175 == row["vdv_mps175"]
        assert m.crest_factor == row["crest_factor"]
        assert m.peak_mps2 == row["peak_mps2"]
        assert m.duration_s == row["duration_s"]
        assert m.comfort_class == row["comfort_class"]
        peak = ws.abs_max(seat[row["axis"]], seat.sample_rate_hz)
        assert peak.abs_value == row["unweighted_peak_mps2"]


def test_third_octave_rows_value_for_value(run) -> None:
    log, tables = run
    seat = log["/vehicle/seat/acceleration"]
    rows = pq.read_table(tables / "third_octave.parquet").to_pylist()
    for axis in ("vertical", "lateral"):
        mine = [r for r in rows if r["location"] == "seat" and r["axis"] == axis]
        curve = mine[0]["limit_curve"]
        mine = [r for r in mine if r["limit_curve"] == curve]
        lo, hi = mine[0]["band_nominal_hz"], mine[-1]["band_nominal_hz"]
        bands = ws.ThirdOctaveBands(lo, hi)
        np.testing.assert_array_equal(bands.nominal_hz, [r["band_nominal_hz"] for r in mine])
        np.testing.assert_array_equal(bands.center_hz, [r["band_center_hz"] for r in mine])
        got = bands.rms(seat[axis], seat.sample_rate_hz)
        np.testing.assert_array_equal(got, [r["rms_mps2"] for r in mine])
