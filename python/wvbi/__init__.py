"""wvbi for Python: wind-vehicle-bridge interaction (the Rust library, not a reimplementation).

- :func:`wind_field`: a turbulent wind field (Veers) from a wind configuration file or dict;
- :func:`road_profile`: two ISO 8608 wheel-track profiles from a road configuration;
- :func:`read_log`: a run log's channels as numpy arrays with their times and metadata;
- :func:`modes`: the modes of a bridge file;
- :func:`run`: a sweep pipeline into a folder, its tables as Arrow streams read without a copy
  (``pyarrow.table(folder["comfort"])``, ``polars.DataFrame(...)``); ``progress="tqdm"`` for
  a bar per stage, or a callable ``progress(stage, done, total)``;
- :mod:`wvbi.signal`: ISO 2631-1 weightings and comfort metrics, one-third-octave bands,
  peaks and the load transfer ratio on numpy arrays;
- :mod:`wvbi.errors`: the exceptions, carrying wvbi's located messages.

Units are SI and named in every argument (``_mps2``, ``_hz``, ``_s``, ``_n``, ``_m``).
Long calls release the GIL.
"""

from __future__ import annotations

from . import errors, signal
from ._wvbi import (
    Channel,
    Log,
    Modes,
    RoadProfile,
    RunFolder,
    Table,
    WindField,
    __version__,
    modes,
    read_log,
    road_profile,
    run,
    wind_field,
)
from .errors import (
    ConfigError,
    ExcitationError,
    LogError,
    ModalError,
    PipelineError,
    SignalError,
    TableError,
    WvbiError,
)

__all__ = [
    "Channel",
    "ConfigError",
    "ExcitationError",
    "Log",
    "LogError",
    "ModalError",
    "Modes",
    "PipelineError",
    "RoadProfile",
    "RunFolder",
    "Table",
    "TableError",
    "SignalError",
    "WindField",
    "WvbiError",
    "__version__",
    "errors",
    "modes",
    "read_log",
    "road_profile",
    "run",
    "signal",
    "wind_field",
]
