"""wvbi.signal against oracles that do not come from wvbi: the ISO 2631-1 weighting tables
(the reference sheet's 6-digit |W| table and the standard's Table 3, as in
tests/signal_weighting.rs) and closed forms for sines (rms, band rms, MTVV, VDV, crest factor)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import wvbi
import wvbi.signal as ws

# (f Hz, |Wk|, |Wd|, weighted rms of a 1 m/s2-peak sine under Wk, under Wd), 6 digits
# (../shared/reference/human-vibration.md section 1; the table of tests/signal_weighting.rs).
TABLE = [
    (0.5, 0.418246, 0.852821, 0.295744, 0.603035),
    (1.0, 0.482473, 1.011017, 0.341160, 0.714897),
    (2.0, 0.531411, 0.890243, 0.375764, 0.629497),
    (4.0, 0.967181, 0.511912, 0.683900, 0.361976),
    (5.0, 1.038826, 0.409135, 0.734561, 0.289302),
    (6.3, 1.054377, 0.323121, 0.745557, 0.228481),
    (8.0, 1.036366, 0.253125, 0.732822, 0.178987),
    (10.0, 0.988406, 0.201706, 0.698908, 0.142627),
    (16.0, 0.768699, 0.125408, 0.543552, 0.088677),
    (20.0, 0.635923, 0.100154, 0.449665, 0.070819),
    (31.5, 0.404751, 0.063242, 0.286202, 0.044719),
    (50.0, 0.245790, 0.038821, 0.173800, 0.027450),
    (80.0, 0.132372, 0.021060, 0.093601, 0.014892),
]
FREQS = np.array([row[0] for row in TABLE])

# ISO 2631-1 Table 3: nominal frequencies and factors x 1000.
NOMINAL_HZ = [
    0.1, 0.125, 0.16, 0.2, 0.25, 0.315, 0.4, 0.5, 0.63, 0.8, 1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0,
    5.0, 6.3, 8.0, 10.0, 12.5, 16.0, 20.0, 25.0, 31.5, 40.0, 50.0, 63.0, 80.0, 100.0, 125.0,
    160.0, 200.0, 250.0, 315.0, 400.0,
]  # fmt: skip
TABLE3_WK = [
    31.2, 48.6, 79.0, 121.0, 182.0, 263.0, 352.0, 418.0, 459.0, 477.0, 482.0, 484.0, 494.0,
    531.0, 631.0, 804.0, 967.0, 1039.0, 1054.0, 1036.0, 988.0, 902.0, 768.0, 636.0, 513.0, 405.0,
    314.0, 246.0, 186.0, 132.0, 88.7, 54.0, 28.5, 15.2, 7.9, 3.98, 1.95,
]  # fmt: skip
TABLE3_WD = [
    62.4, 97.3, 158.0, 243.0, 365.0, 530.0, 713.0, 853.0, 944.0, 992.0, 1011.0, 1008.0, 968.0,
    890.0, 776.0, 642.0, 512.0, 409.0, 323.0, 253.0, 212.0, 161.0, 125.0, 100.0, 80.0, 63.2,
    49.4, 38.8, 29.5, 21.1, 14.1, 8.63, 4.55, 2.43, 1.26, 0.64, 0.31,
]  # fmt: skip


def sine(freq_hz: float, fs_hz: float, duration_s: float, amplitude: float = 1.0) -> np.ndarray:
    n = round(duration_s * fs_hz)
    return amplitude * np.sin(2.0 * np.pi * freq_hz * np.arange(n) / fs_hz)


def test_magnitude_matches_the_six_digit_table() -> None:
    tol = 0.5e-6 + 1e-12
    wk = ws.weighting_magnitude("Wk", FREQS)
    wd = ws.weighting_magnitude("Wd", FREQS)
    for i, (f, mk, md, _, _) in enumerate(TABLE):
        assert abs(wk[i] - mk) <= tol, f"Wk {f} Hz"
        assert abs(wd[i] - md) <= tol, f"Wd {f} Hz"


def test_magnitude_matches_table_3_of_the_standard() -> None:
    # Printed to 3 figures (4 at >= 1000, 2 for 7.9, 0.64, 0.31): within max(0.3 %, half a unit
    # of the last printed digit). Wd at 10 Hz is a misprint (212 for 201.7): checked against the
    # 6-digit table instead.
    def printed_ulp(v: float) -> float:
        digits = 2 if v in (7.9, 0.64, 0.31) else 4 if v >= 1000 else 3
        return 10 ** (math.floor(math.log10(v)) - (digits - 1))

    freqs = np.array(NOMINAL_HZ)
    for name, table in (("Wk", TABLE3_WK), ("Wd", TABLE3_WD)):
        got = 1000.0 * ws.weighting_magnitude(name, freqs)
        for f, g, printed in zip(NOMINAL_HZ, got, table):
            if name == "Wd" and f == 10.0:
                printed = 201.706
            tol = max(0.003, 0.5 * printed_ulp(printed) / printed)
            assert abs(g / printed - 1.0) <= tol, f"{name} {f} Hz: {g} vs {printed}"


@pytest.mark.parametrize("weighting, column", [("Wk", 3), ("Wd", 4)])
def test_weighted_rms_of_a_sine_in_the_frequency_domain_is_w_over_sqrt2(
    weighting: str, column: int
) -> None:
    # 20 s at 1 kHz: every table frequency is on an FFT bin, so the frequency-domain weighting
    # is exact and a_w = |W(f)| / sqrt(2) for a 1 m/s2-peak sine.
    for row in TABLE:
        x = sine(row[0], 1000.0, 20.0)
        got = ws.weighted_rms(x, 1000.0, weighting, realisation="frequency_domain")
        assert abs(got - row[column]) <= 0.5e-6 + 1e-9, f"{weighting} {row[0]} Hz"


@pytest.mark.parametrize("design", ["matched", "bilinear"])
def test_biquads_weight_sines_within_half_a_percent_below_30_hz(design: str) -> None:
    # The filter from rest settles in 12 s (slowest pole: the 0.4 Hz high-pass); the next 20 s
    # hold whole periods of every frequency. ISO 8041-style acceptance: 0.5 % below 30 Hz.
    fs = 1000.0
    settle = int(12 * fs)
    for weighting, column in (("Wk", 3), ("Wd", 4)):
        for row in TABLE:
            f = row[0]
            y = ws.weight(sine(f, fs, 32.0), fs, weighting, design=design)
            got = float(np.sqrt(np.mean(y[settle:] ** 2)))
            tol = 0.005 if f < 30 else (0.01 if design == "matched" else 0.015)
            assert abs(got / row[column] - 1.0) <= tol, f"{weighting} {design} {f} Hz"


def test_comfort_metrics_of_a_sine() -> None:
    # A 5 Hz sine of amplitude A weighted exactly in the frequency domain:
    # a_w = A |Wk(5)| / sqrt2; class by the Annex C lower bounds (0.4 m/s2: a little).
    fs, f = 1000.0, 5.0
    amplitude = 0.4 * math.sqrt(2.0) / 1.038826
    m = ws.comfort_metrics(sine(f, fs, 20.0, amplitude), fs, "Wk", realisation="frequency_domain")
    assert abs(m.weighted_rms_mps2 - 0.4) < 1e-6
    assert m.comfort_class == "a little uncomfortable"
    assert m.duration_s == 20.0
    # A steady sine: crest factor sqrt 2 (the weighting shifts the phase, so the samples, 200 a
    # period, miss the peak by at most half a sample: cos(pi/200)), no additional method advised.
    assert math.sqrt(2.0) * math.cos(math.pi / 200.0) <= m.crest_factor <= math.sqrt(2.0) + 1e-9
    assert m.additional_methods_advised is False


def test_mtvv_linear_over_whole_periods_is_the_rms() -> None:
    # A 1 s window at 1 kHz holds 5 periods of 5 Hz: every window's mean square is A^2/2 exactly.
    x = sine(5.0, 1000.0, 10.0, amplitude=2.0)
    assert ws.mtvv(x, 1000.0, 1.0, "linear") == pytest.approx(2.0 / math.sqrt(2.0), rel=1e-12)
    r = ws.running_rms(x, 1000.0, 1.0, "linear")
    assert len(r) == len(x) - 1000 + 1
    np.testing.assert_allclose(r, math.sqrt(2.0), rtol=1e-10)


def test_mtvv_exponential_of_a_sine_matches_the_one_pole_ripple() -> None:
    # x^2 = A^2/2 (1 - cos(2 w t)); the exponential mean square ms[n] = d ms[n-1] + (1-d) x[n]^2
    # passes the constant with gain 1 and the cos at theta = 2 w / fs with gain
    # g = (1-d) / |1 - d e^{-i theta}|: after the start-up (40 tau) max ms = A^2/2 (1 + g).
    fs, f, amplitude, tau = 1000.0, 5.0, 1.5, 1.0
    d = math.exp(-1.0 / (fs * tau))
    theta = 2.0 * (2.0 * math.pi * f) / fs
    g = (1.0 - d) / abs(1.0 - d * complex(math.cos(theta), -math.sin(theta)))
    expected = amplitude / math.sqrt(2.0) * math.sqrt(1.0 + g)
    got = ws.mtvv(sine(f, fs, 40.0, amplitude), fs, tau)
    assert got == pytest.approx(expected, rel=1e-5)


def test_vdv_of_a_sine_over_whole_periods() -> None:
    # int_0^T (A sin)^4 dt = 3 A^4 T / 8; the rectangle rule is exact over whole periods.
    fs, f, amplitude, duration = 1000.0, 4.0, 0.8, 10.0
    got = ws.vdv(sine(f, fs, duration, amplitude), fs)
    assert got == pytest.approx((3.0 * amplitude**4 * duration / 8.0) ** 0.25, rel=1e-12)


def test_crest_factor_and_rms_of_a_sine_sampled_at_its_peaks() -> None:
    x = sine(5.0, 1000.0, 2.0, amplitude=3.0)  # 200 samples a period: the peaks are samples
    assert ws.rms(x) == pytest.approx(3.0 / math.sqrt(2.0), rel=1e-12)
    assert ws.crest_factor(x) == pytest.approx(math.sqrt(2.0), rel=1e-12)


def test_third_octave_bands_are_iec_61260_base_10() -> None:
    bands = ws.ThirdOctaveBands(0.1, 80.0)
    assert bands.labels[0] == "0.1" and bands.labels[-1] == "80"
    np.testing.assert_array_equal(bands.index, np.arange(-10, 20))
    np.testing.assert_allclose(bands.center_hz, 10.0 ** (bands.index / 10.0), rtol=1e-14)
    np.testing.assert_allclose(bands.upper_hz / bands.lower_hz, 10.0**0.1, rtol=1e-14)
    # The nominal labels are ISO 2631-1 Table 3's frequencies from 0.1 to 80 Hz.
    np.testing.assert_allclose(bands.nominal_hz, NOMINAL_HZ[: len(bands)], rtol=1e-12)
    assert len(bands) == 30


def test_band_rms_of_two_tones_by_fft() -> None:
    # 0.3 at 2 Hz (band 3: 1.78-2.24 Hz) and 2.0 at 20 Hz (band 13): exactly A/sqrt2 in their
    # bands (tones on bins of a 10 s record), nothing elsewhere.
    fs = 512.0
    x = sine(2.0, fs, 10.0, 0.3) + sine(20.0, fs, 10.0, 2.0)
    bands = ws.ThirdOctaveBands(0.5, 80.0)
    got = bands.rms(x, fs)
    expect = np.zeros(len(bands))
    expect[list(bands.index).index(3)] = 0.3 / math.sqrt(2.0)
    expect[list(bands.index).index(13)] = 2.0 / math.sqrt(2.0)
    np.testing.assert_allclose(got, expect, rtol=1e-10, atol=1e-10)


def test_band_rms_by_the_filter_bank_at_a_band_centre() -> None:
    # A 10 Hz tone (the exact centre of band 10): a Butterworth band-pass passes it with gain 1.
    fs = 1000.0
    bands = ws.ThirdOctaveBands(8.0, 12.5)
    got = bands.rms(sine(10.0, fs, 20.0), fs, method="filter_bank", settle_s=5.0)
    centre = list(bands.index).index(10)
    assert got[centre] == pytest.approx(1.0 / math.sqrt(2.0), rel=0.01)
    assert max(np.delete(got, centre)) < 0.5 * got[centre]


def test_abs_max_and_peak_envelope() -> None:
    p = ws.abs_max(np.array([0.0, -3.0, 2.0, 3.0]), 10.0, 1.0)
    assert (p.abs_value, p.value, p.index) == (3.0, -3.0, 1)
    assert p.time_s == pytest.approx(1.1)
    frames = np.array([[1.0, -5.0], [-2.0, 4.0], [0.5, 0.0]])
    peaks = ws.peak_envelope(frames, 2.0)
    assert [(q.value, q.index) for q in peaks] == [(-2.0, 1), (-5.0, 0)]
    assert peaks[0].time_s == 0.5


def test_ltr_and_lift_off() -> None:
    # LTR = (F_L - F_R) / (F_L + F_R): 3 and 1 N give 0.5; a windward wheel in tension (-1 N,
    # a linear tyre that would have lifted) gives (4 - -1) / (4 + -1) = 5/3 and a lift-off.
    np.testing.assert_allclose(ws.ltr(np.array([3.0, 1.0]), np.array([1.0, 1.0])), [0.5, 0.0])
    n, fs = 20, 100.0
    lee = np.full(n, 4.0)
    wind = np.full(n, 2.0)
    wind[5:10] = -1.0
    axles = ws.load_transfer(
        [("front_left", "front", "leeward", lee), ("front_right", "front", "windward", wind)],
        fs,
        position_m=np.arange(n) * 0.5,
    )
    assert [a.axle for a in axles] == ["front", "vehicle"]
    front = axles[0]
    assert front.max[0] == pytest.approx(5.0 / 3.0) and front.max[1] == 5
    assert front.max[3] == 2.5
    assert front.min[0] == pytest.approx(2.0 / 6.0)
    ((wheel, start, end, t0, duration, x0),) = front.lift_offs
    assert (wheel, start, end, x0) == ("front_right", 5, 10, 2.5)
    assert duration == pytest.approx(5 / fs) and t0 == pytest.approx(5 / fs)


def test_a_non_contiguous_array_gives_the_same_result() -> None:
    x = sine(3.0, 400.0, 10.0)
    strided = np.repeat(x, 2)[::2]
    assert not strided.flags.c_contiguous
    assert ws.weighted_rms(strided, 400.0) == ws.weighted_rms(x, 400.0)


def test_bad_input_raises_clear_exceptions() -> None:
    x = np.ones(100)
    x[2] = np.nan
    with pytest.raises(wvbi.SignalError, match=r"sample 2 is not finite \(NaN\)") as e:
        ws.weighted_rms(x, 100.0)
    assert isinstance(e.value, ValueError)
    with pytest.raises(wvbi.SignalError, match="sample rate must be a positive finite number"):
        ws.vdv(np.ones(4), 0.0)
    with pytest.raises(wvbi.SignalError, match="sample rate"):
        ws.mtvv(np.ones(4), float("nan"))
    with pytest.raises(TypeError, match=r"x_mps2: expected a 1-D numpy array of float64, got a "
                       r"1-D array of dtype int64 with shape \(3,\)"):  # fmt: skip
        ws.weighted_rms(np.array([1, 2, 3]), 100.0)
    with pytest.raises(TypeError, match=r"got a 2-D array of dtype float64 with shape \(2, 3\)"):
        ws.weighted_rms(np.zeros((2, 3)), 100.0)
    with pytest.raises(TypeError, match=r"got list \(convert with numpy.asarray"):
        ws.rms([1.0, 2.0])  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="weighting: unknown `Wz`"):
        ws.weighted_rms(np.ones(4), 100.0, "Wz")  # type: ignore[arg-type]
    with pytest.raises(wvbi.SignalError, match="lengths differ"):
        ws.ltr(np.ones(3), np.ones(4))
    with pytest.raises(wvbi.SignalError, match="f_max_hz"):
        ws.ThirdOctaveBands(10.0, 1.0)
    with pytest.raises(wvbi.SignalError, match="needs at least 1 samples, got 0"):
        ws.weighted_rms(np.zeros(0), 100.0)


def test_weighting_magnitude_rejects_non_finite_frequencies() -> None:
    # A NaN frequency used to come back as a NaN magnitude (and an infinite one as NaN too).
    for bad in (np.nan, np.inf, -np.inf):
        f = np.array([1.0, 4.0, bad])
        with pytest.raises(wvbi.SignalError, match=r"freq_hz at sample 2 is (NaN|inf|-inf): "
                           r"expected a finite frequency in Hz") as e:  # fmt: skip
            ws.weighting_magnitude("Wk", f)
        assert isinstance(e.value, ValueError)
    # A two-sided grid (numpy.fft.fftfreq) is fine: |W(-f)| = |W(f)|.
    f = np.fft.fftfreq(64, d=1.0 / 64.0)
    np.testing.assert_array_equal(
        ws.weighting_magnitude("Wd", f), ws.weighting_magnitude("Wd", np.abs(f))
    )


def test_non_finite_parameters_of_the_other_signal_functions() -> None:
    # Each of these ran through with NaN: a NaN peak time, a NaN vehicle position at the LTR
    # extremes, no lift-off ever detected (every comparison with a NaN threshold is false), a
    # settling time taken as 0.
    x = sine(2.0, 100.0, 4.0)
    with pytest.raises(wvbi.SignalError, match=r"invalid start_time_s = NaN: expected a finite"):
        ws.abs_max(x, 100.0, float("nan"))
    with pytest.raises(wvbi.SignalError, match=r"invalid start_time_s = inf"):
        ws.peak_envelope(np.ones((3, 2)), 100.0, float("inf"))
    lee, wind = np.full(10, 4.0), np.full(10, 2.0)
    wheels = [("l", "front", "leeward", lee), ("r", "front", "windward", wind)]
    position = np.arange(10.0)
    position[4] = np.nan
    with pytest.raises(wvbi.SignalError, match=r"position_m at sample 4 is NaN"):
        ws.load_transfer(wheels, 100.0, position_m=position)
    with pytest.raises(wvbi.SignalError, match=r"invalid lift_off_threshold_n = NaN"):
        ws.load_transfer(wheels, 100.0, lift_off_threshold_n=float("nan"))
    with pytest.raises(wvbi.SignalError, match=r"invalid start_time_s = NaN"):
        ws.load_transfer(wheels, 100.0, start_time_s=float("nan"))
    bands = ws.ThirdOctaveBands(1.0, 10.0)
    for settle in (float("nan"), -1.0):
        with pytest.raises(wvbi.SignalError, match=r"invalid settle_s = (NaN|-1): expected a "
                           r"finite number of seconds >= 0"):  # fmt: skip
            bands.rms(x, 100.0, method="filter_bank", settle_s=settle)
    # The functions that already refused NaN still do, naming the sample.
    xn = x.copy()
    xn[7] = np.nan
    for call in (
        lambda: ws.weight(xn, 100.0),
        lambda: ws.comfort_metrics(xn, 100.0),
        lambda: ws.running_rms(xn, 100.0),
        lambda: ws.mtvv(xn, 100.0, 1.0, "linear"),
        lambda: ws.vdv(xn, 100.0),
        lambda: ws.crest_factor(xn),
        lambda: ws.abs_max(xn, 100.0),
        lambda: bands.rms(xn, 100.0),
        lambda: bands.rms(xn, 100.0, method="filter_bank"),
    ):
        with pytest.raises(wvbi.SignalError, match=r"sample 7 is not finite \(NaN\)"):
            call()
    with pytest.raises(wvbi.SignalError, match=r"invalid integration time tau_s = NaN"):
        ws.mtvv(x, 100.0, float("nan"))
