"""wvbi.wind_field: the statistics of the field of data/wind/line53.toml against the configured
Kaimal-type spectrum (written out here from its formula, not taken from wvbi), with tolerances
from sampling theory as in tests/wind_statistics.rs; determinism; dict and file forms; errors."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

import wvbi

SIGMAS = 4.5  # per-node checks: 159 series x 2 statistics, P(any false failure) < 1e-3


@pytest.fixture(scope="module")
def line53(root: Path) -> wvbi.WindField:
    return wvbi.wind_field(root / "data/wind/line53.toml")


def kaimal_psd(f_hz, sigma_mps, length_m, speed_mps, a):
    """S(f) = sigma^2 A (L/U) / (1 + 1.5 A f L/U)^(5/3), one-sided (Stroemmen 2006)."""
    t = length_m / speed_mps
    return sigma_mps**2 * a * t / (1.0 + 1.5 * a * f_hz * t) ** (5.0 / 3.0)


def test_grid_and_mean_speed_are_the_configuration(line53: wvbi.WindField) -> None:
    # 53 points 10 m apart at 50 m; 2^14 steps of 0.1 s (every frequency below Nyquist, 5 Hz);
    # the mean speed is the reference: 30 m/s at 50 m.
    assert line53.u_mps.shape == (53, 16384)
    assert line53.v_mps.shape == line53.w_mps.shape == (53, 16384)
    assert line53.dt_s == 0.1 and line53.seed == 1
    np.testing.assert_allclose(line53.points_m[:, 0], 10.0 * np.arange(53))
    np.testing.assert_array_equal(line53.points_m[:, 2], 50.0)
    np.testing.assert_allclose(line53.mean_speed_mps, 30.0, rtol=1e-12)
    np.testing.assert_allclose(line53.freq_hz, np.arange(1, 8192) / 1638.4, rtol=1e-12)
    np.testing.assert_allclose(line53.time_s[-1], 1638.3, rtol=1e-12)


def test_mean_and_std_against_the_configured_spectrum(line53: wvbi.WindField) -> None:
    # The target variance of the periodic band-limited field is sum_m S(f_m) df; the relative
    # standard deviation of the sample sigma of a Gaussian periodic process is
    # sqrt(sum_n rho_n^2 / (2N)), rho its autocorrelation (the inverse FFT of the spectrum).
    # The mean is exactly the mean speed (u) or 0 (v, w): the synthesis has no DC term.
    f = line53.freq_hz
    df = f[0]
    n = line53.u_mps.shape[1]
    for c, series in enumerate((line53.u_mps, line53.v_mps, line53.w_mps)):
        sigma = line53.sigma_mps[0, c]
        np.testing.assert_allclose(line53.sigma_mps[:, c], sigma, rtol=1e-12)
        psd = kaimal_psd(f, sigma, line53.length_scales_m[c], 30.0, line53.spectrum_a[c])
        target_var = float(np.sum(psd) * df)
        half = np.zeros(n // 2 + 1)
        half[1 : len(f) + 1] = psd * df / 2.0
        rho = np.fft.irfft(half, n) * n
        rho /= rho[0]
        sd_sigma = np.sqrt(np.sum(rho**2) / (2.0 * n))
        mean = line53.mean_speed_mps if c == 0 else np.zeros(53)
        got_mean = series.mean(axis=1)
        np.testing.assert_allclose(got_mean, mean, atol=1e-9 * sigma)
        got_sigma = np.sqrt(np.mean((series - got_mean[:, None]) ** 2, axis=1))
        rel = got_sigma / np.sqrt(target_var) - 1.0
        assert np.all(np.abs(rel) <= SIGMAS * sd_sigma), (
            f"component {'uvw'[c]}: worst {rel[np.argmax(np.abs(rel))]:+.4f}, "
            f"allowed {SIGMAS * sd_sigma:.4f}"
        )
        # The field is a sample: its sigma is not the target's to rounding (no fitting).
        assert np.max(np.abs(rel)) > 1e-6


def test_the_same_seed_gives_the_same_bytes_and_a_dict_the_same_field(root: Path) -> None:
    path = root / "data/wind/example.toml"
    a = wvbi.wind_field(path)
    b = wvbi.wind_field(str(path))
    with open(path, "rb") as file:
        config = tomllib.load(file)
    c = wvbi.wind_field(config)
    for x in (b, c):
        for name in ("u_mps", "v_mps", "w_mps"):
            assert np.array_equal(getattr(a, name), getattr(x, name))
    config["seed"] = 2
    d = wvbi.wind_field(config)
    assert not np.array_equal(a.v_mps, d.v_mps)
    assert d.seed == 2


def test_configuration_errors_are_located(tmp_path: Path, root: Path) -> None:
    text = (root / "data/wind/example.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("dt_s = 0.002", "dt_s = -0.002"))
    with pytest.raises(wvbi.ConfigError) as e:
        wvbi.wind_field(bad)
    err = e.value
    assert isinstance(err, ValueError)
    assert err.path == str(bad) and err.field == "time.dt_s"
    assert err.line == 11 and err.column is not None
    assert str(err).startswith(f"{bad}:11:")
    assert "-0.002" in err.reason
    with pytest.raises(wvbi.ConfigError, match="unknown field `speeed`") as e:
        wvbi.wind_field(
            {"seed": 1, "mean_wind": {"terrain": "II", "speeed": 3.0}, "points": {}}
        )
    assert e.value.path == "<dict>"
    with pytest.raises(FileNotFoundError, match="cannot read .*missing.toml"):
        wvbi.wind_field(tmp_path / "missing.toml")
    with pytest.raises(TypeError, match="expected a path .* or a dict, got int"):
        wvbi.wind_field(42)  # type: ignore[arg-type]
