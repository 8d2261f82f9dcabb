"""wvbi.road_profile against ISO 8608: over one period, track 1 carries each harmonic's cell
variance exactly (deterministic amplitudes, random phases), so its variance is the band
integral of G_d(n) = G_d(n0) (n/n0)^-w; class B is G_d(n0) = 64e-6 m^3 (ISO 8608 Table 1's
geometric mean), 8 mm rms over 0.01-10 cycle/m. The CLI's CSV holds the same numbers."""

from __future__ import annotations

import csv
import subprocess
import tomllib
from pathlib import Path

import numpy as np
import pytest

import wvbi

N0_CPM = 0.1  # ISO 8608 reference spatial frequency, cycle/m


@pytest.fixture(scope="module")
def point_contact(root: Path) -> dict:
    with open(root / "data/road/example.toml", "rb") as file:
        config = tomllib.load(file)
    config.pop("tyre")  # the tyre's contact averaging filters the profile: point contact here
    return config


def test_class_b_variance_is_the_band_integral(point_contact: dict) -> None:
    road = wvbi.road_profile(point_contact)
    assert road.g_d_n0_m3 == 64e-6 and road.waviness == 2.0 and road.contact_length_m is None
    n1, n2 = road.band_cpm
    assert (n1, n2) == (0.01, 10.0)
    # int_n1^n2 G_d(n0) (n / n0)^-2 dn = G_d(n0) n0^2 (1/n1 - 1/n2)
    target = 64e-6 * N0_CPM**2 * (1.0 / n1 - 1.0 / n2)
    assert np.sqrt(target) == pytest.approx(8.0e-3, rel=1e-3)
    track = road.period_track_1_m
    assert len(track) * road.step_m == pytest.approx(road.period_m)
    assert abs(track.mean()) < 1e-12
    assert np.mean(track**2) == pytest.approx(target, rel=1e-6)
    # The covered part is the period's start, on the configured grid.
    assert road.x_m[0] == -60.0 and road.x_m[1] - road.x_m[0] == pytest.approx(0.02)
    assert np.array_equal(road.track_1_m, track[: len(road.track_1_m)])


def test_the_cli_csv_holds_the_same_profiles(
    tmp_path: Path, wvbi_exe: Path, root: Path
) -> None:
    out = tmp_path / "road.csv"
    config = root / "data/road/example.toml"
    subprocess.run(
        [str(wvbi_exe), "road", str(config), "--out", str(out)], check=True, capture_output=True
    )
    with open(out) as file:
        rows = list(csv.DictReader(file))
    road = wvbi.road_profile(config)
    assert len(rows) == len(road.x_m)
    np.testing.assert_array_equal([float(r["x_m"]) for r in rows], road.x_m)
    for name in ("track_1_m", "track_2_m"):
        # The CSV prints shortest round-trip decimals: they read back to the same floats.
        np.testing.assert_array_equal([float(r[name]) for r in rows], getattr(road, name))


def test_road_errors_are_located(point_contact: dict) -> None:
    point_contact["spectrum"]["band_cpm"] = [1.0, 0.5]
    with pytest.raises(wvbi.ConfigError) as e:
        wvbi.road_profile(point_contact)
    assert e.value.field == "spectrum.band_cpm[1]" and e.value.path == "<dict>"
    assert "not above n_min" in str(e.value)
