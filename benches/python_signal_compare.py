"""wvbi.signal.weighted_rms against scipy on the same filter (issue 30, item 4).

The ISO 2631-1 Wk weighting of 10^7 samples at 1 kHz, realised the same way on both sides: the
four Annex A blocks (high-pass, low-pass, transition, step) each as one biquad by the bilinear
transform pre-warped at the block's frequency (wvbi's `design="bilinear"`), cascaded from rest,
then the rms. The scipy side builds the blocks from the standard's formulas here (not from wvbi)
and runs `scipy.signal.sosfilt` (C); the two results must agree to 1e-9 relative, which checks
the binding as well. Prints the times (best of 5) and their ratio.

    python3 -m pip install ./python scipy
    python3 benches/python_signal_compare.py
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.signal

import wvbi.signal as ws

FS_HZ = 1000.0
SAMPLES = 10_000_000
# Wk, ISO 2631-1 Table A.2: f1, f2 (band limits), f3, f4, Q4 (transition), f5, Q5, f6, Q6 (step).
F1, F2, F3, F4, Q4, F5, Q5, F6, Q6 = 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91


def wk_sos(fs_hz: float) -> np.ndarray:
    """The Wk blocks as second-order sections, each (num, den) in powers of s, bilinear with
    pre-warping at the block's own frequency (plain when it is at or above 0.45 fs)."""
    w = lambda f: 2.0 * math.pi * f  # noqa: E731
    w1, w2, w3, w4, w5, w6 = w(F1), w(F2), w(F3), w(F4), w(F5), w(F6)
    blocks = [
        # high-pass: s^2 / (s^2 + sqrt2 w1 s + w1^2)
        ([1.0, 0.0, 0.0], [1.0, math.sqrt(2.0) * w1, w1 * w1], F1),
        # low-pass: w2^2 / (s^2 + sqrt2 w2 s + w2^2)
        ([0.0, 0.0, w2 * w2], [1.0, math.sqrt(2.0) * w2, w2 * w2], F2),
        # transition: (1 + s/w3) w4^2 / (s^2 + w4/Q4 s + w4^2)
        ([0.0, w4 * w4 / w3, w4 * w4], [1.0, w4 / Q4, w4 * w4], F4),
        # step: (s^2 + w5/Q5 s + w5^2) / (s^2 + w6/Q6 s + w6^2)
        ([1.0, w5 / Q5, w5 * w5], [1.0, w6 / Q6, w6 * w6], math.sqrt(F5 * F6)),
    ]
    sos = []
    for num, den, f0 in blocks:
        if f0 < 0.45 * fs_hz:
            w0 = w(f0)
            k = w0 / math.tan(w0 / (2.0 * fs_hz))
        else:
            k = 2.0 * fs_hz
        # scipy's bilinear maps s = 2 fs' (z - 1) / (z + 1): fs' = k / 2 is the pre-warped map.
        b, a = scipy.signal.bilinear(num, den, fs=k / 2.0)
        sos.append(np.concatenate([b / a[0], a / a[0]]))
    return np.array(sos)


def best_of(n: int, f):
    times = []
    for _ in range(n):
        t = time.perf_counter()
        value = f()
        times.append(time.perf_counter() - t)
    return min(times), value


def main() -> None:
    rng = np.random.default_rng(1)
    x = rng.standard_normal(SAMPLES)
    sos = wk_sos(FS_HZ)
    t_wvbi, a_wvbi = best_of(5, lambda: ws.weighted_rms(x, FS_HZ, "Wk", design="bilinear"))
    t_scipy, a_scipy = best_of(
        5, lambda: float(np.sqrt(np.mean(scipy.signal.sosfilt(sos, x) ** 2)))
    )
    rel = abs(a_wvbi / a_scipy - 1.0)
    print(f"weighted rms (Wk, bilinear biquads) of {SAMPLES:.0e} samples at {FS_HZ:g} Hz")
    print(f"  wvbi.signal.weighted_rms : {t_wvbi:.4f} s  a_w = {a_wvbi:.12f} m/s2")
    print(f"  scipy.signal.sosfilt+rms : {t_scipy:.4f} s  a_w = {a_scipy:.12f} m/s2")
    print(f"  relative difference {rel:.1e}; scipy / wvbi time ratio {t_scipy / t_wvbi:.2f}")
    if rel > 1e-9:
        raise SystemExit(f"the two filters disagree: {rel:.3e}")


if __name__ == "__main__":
    main()
