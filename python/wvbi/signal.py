"""ISO 2631-1 weightings and comfort metrics, one-third-octave bands, peaks and the load
transfer ratio on numpy float64 arrays: the functions of the Rust crate's ``wvbi::signal``.

Arrays are 1-D ``numpy.float64`` (contiguous ones are read without a copy); a sample rate is
``sample_rate_hz``. Bad input raises :class:`wvbi.errors.SignalError` (a NaN or an infinity
names its sample: in a record, a frequency array, a position array; or its parameter: a start
time, a threshold, a settling time), a wrong dtype or shape :class:`TypeError`.

Typical use::

    import numpy as np, wvbi.signal as ws
    a_w = ws.weighted_rms(seat_mps2, 200.0, "Wk")
    bands = ws.ThirdOctaveBands(0.5, 80.0)
    band_rms = bands.rms(seat_mps2, 200.0)
"""

from __future__ import annotations

from ._wvbi import (
    AxleLtr,
    ComfortMetrics,
    Peak,
    ThirdOctaveBands,
    abs_max,
    comfort_metrics,
    crest_factor,
    load_transfer,
    ltr,
    mtvv,
    peak_envelope,
    rms,
    running_rms,
    vdv,
    weight,
    weighted_rms,
    weighting_magnitude,
)

#: The built-in weightings of ISO 2631-1 (Wb: BS 6841 / ISO 2631-4).
WEIGHTINGS = ("Wk", "Wd", "Wc", "We", "Wb")

__all__ = [
    "WEIGHTINGS",
    "AxleLtr",
    "ComfortMetrics",
    "Peak",
    "ThirdOctaveBands",
    "abs_max",
    "comfort_metrics",
    "crest_factor",
    "load_transfer",
    "ltr",
    "mtvv",
    "peak_envelope",
    "rms",
    "running_rms",
    "vdv",
    "weight",
    "weighted_rms",
    "weighting_magnitude",
]
