"""Type stubs of the native module ``wvbi._wvbi`` (re-exported by ``wvbi`` and ``wvbi.signal``)."""

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any, Literal, final

import numpy as np
import numpy.typing as npt

F64 = npt.NDArray[np.float64]
WeightingName = Literal["Wk", "Wd", "Wc", "We", "Wb", "wk", "wd", "wc", "we", "wb"]
RealisationName = Literal["biquads", "frequency_domain"]
DesignName = Literal["matched", "bilinear"]
IntegrationName = Literal["exponential", "linear"]

__version__: str

# --- wind field -------------------------------------------------------------------------------

@final
class WindField:
    """A generated wind field; arrays are point-major (``u_mps[j, k]``: point j, time k)."""

    seed: int
    dt_s: float
    time_s: F64
    """Times of the steps, s (the field is periodic over steps x dt_s)."""
    freq_hz: F64
    """Frequencies of the synthesis, m / (steps dt_s), Hz."""
    points_m: F64
    """Point positions (x along the deck, y across, z up), m, shape (points, 3)."""
    mean_speed_mps: F64
    sigma_mps: F64
    """Target standard deviations (u, v, w) per point, m/s, shape (points, 3)."""
    length_scales_m: tuple[float, float, float]
    spectrum_a: tuple[float, float, float]
    """A_u, A_v, A_w of S(f) = sigma^2 A (L/U) / (1 + 1.5 A f L/U)^(5/3)."""
    u_mps: F64
    """Along-wind speed, mean plus turbulence, m/s, shape (points, steps)."""
    v_mps: F64
    """Across-wind turbulence, m/s, shape (points, steps)."""
    w_mps: F64
    """Vertical turbulence, m/s, shape (points, steps)."""
    fallbacks: list[tuple[str, float, float]]
    resolved_toml: str

def wind_field(config: str | os.PathLike[str] | Mapping[str, Any]) -> WindField:
    """The Veers wind field of a wind configuration (TOML path or dict), bit for bit the field
    ``wvbi wind`` writes. Raises ConfigError (with path, line, column, field) on a bad field,
    FileNotFoundError on a missing file."""

# --- road -------------------------------------------------------------------------------------

@final
class RoadProfile:
    """Two ISO 8608 road profiles (wheel tracks) on a regular grid, periodic over period_m."""

    seed: int
    step_m: float
    period_m: float
    x_m: F64
    track_1_m: F64
    track_2_m: F64
    period_track_1_m: F64
    """Track 1 over one whole period, m."""
    period_track_2_m: F64
    g_d_n0_m3: float
    """G_d(n0) of G_d(n) = G_d(n0) (n / n0)^-w, n0 = 0.1 cycle/m, m^3."""
    waviness: float
    band_cpm: tuple[float, float]
    track_spacing_m: float
    contact_length_m: float | None
    resolved_toml: str

def road_profile(config: str | os.PathLike[str] | Mapping[str, Any]) -> RoadProfile:
    """The two ISO 8608 wheel-track profiles of a road configuration (TOML path or dict), bit
    for bit those ``wvbi road`` writes."""

# --- logs ---------------------------------------------------------------------------------------

@final
class Channel:
    """One channel of a log: fields as arrays (one row per message), times and metadata."""

    topic: str
    message_type: str
    sample_rate_hz: float
    description: str
    labels: list[str]
    field_units: dict[str, str]
    entry_units: list[str] | None
    x_m: F64 | None
    y_m: F64 | None
    z_m: F64 | None
    metadata: dict[str, str]
    time_ns: npt.NDArray[np.uint64]
    """Log time of each message, ns since the Unix epoch."""
    time_s: F64
    """Simulation time of each message, s (log time minus ``Log.epoch_ns``)."""
    fields: dict[str, F64]
    """(messages, entries) for a per-entry field, (messages,) for a scalar one."""
    def __getitem__(self, name: str) -> F64: ...
    def __len__(self) -> int: ...

@final
class Log:
    """A run log: wvbi channels by topic, metadata records, attachments, run.toml."""

    path: os.PathLike[str]
    epoch_ns: int
    """Log time of simulation time 0, ns since the Unix epoch."""
    channels: dict[str, Channel]
    skipped: dict[str, str]
    metadata: dict[str, dict[str, str]]
    attachments: list[str]
    resolved_config: str | None
    truncation: str | None
    def __getitem__(self, topic: str) -> Channel: ...

def read_log(path: str | os.PathLike[str]) -> Log:
    """Reads a wvbi run log (MCAP), every wvbi channel decoded. Raises LogError on a file that
    is not MCAP or is damaged, FileNotFoundError on a missing one; warns (RuntimeWarning) on a
    truncated one."""

# --- bridge modes -------------------------------------------------------------------------------

@final
class Modes:
    """The lowest modes of a bridge."""

    frequency_hz: F64
    kind: list[str]
    effective_mass_fraction: F64
    """Shape (modes, 6), columns ``components``."""
    nodes: list[str]
    components: list[str]
    shapes: F64 | None
    """Mass-normalised shapes, shape (modes, nodes, 6), when ``shapes=True``."""
    def __len__(self) -> int: ...

def modes(
    bridge: str | os.PathLike[str],
    count: int | None = None,
    *,
    below_hz: float | None = None,
    shapes: bool = False,
) -> Modes:
    """The modal analysis of a bridge file: the ``count`` lowest modes (10 by default) or every
    mode below ``below_hz``."""

# --- sweeps -----------------------------------------------------------------------------------

@final
class Table:
    """One table of a run folder, exported through the Arrow PyCapsule interface."""

    name: str
    path: os.PathLike[str]
    num_rows: int
    def __arrow_c_stream__(self, requested_schema: object | None = None) -> object:
        """The Arrow C stream of the Parquet reader's record batches, decoded anew at each
        call; a consumer (pyarrow, polars, DuckDB) takes their buffers without a copy."""
    def _exported_buffer_addresses(self) -> list[list[list[int]]]:
        """For checking that no copy is made: per record batch the Parquet reader decoded for
        the last ``__arrow_c_stream__`` (up to where the consumer read), per column, its
        buffers' addresses as decoded (validity bitmap first when present, then data buffers,
        then children: the order of ``pyarrow.Array.buffers()``)."""
    def __len__(self) -> int: ...

@final
class RunFolder:
    """A run folder after :func:`run`: counts, failed runs and its tables by name."""

    path: os.PathLike[str]
    pipeline: str
    runs_planned: int
    runs_selected: int
    ok: int
    overturned: int
    failed: int
    simulated: int
    analysed: int
    skipped: int
    failed_runs: list[tuple[str, dict[str, str], str]]
    seconds: dict[str, float]
    tables: dict[str, Table]
    def __getitem__(self, name: str) -> Table: ...

def run(
    pipeline: str | os.PathLike[str] | None = None,
    *,
    out: str | os.PathLike[str] | None = None,
    set: Mapping[str, Any] | None = None,
    jobs: int | None = None,
    stages: str | None = None,
    replace: bool = False,
    progress: Callable[[str, int, int], object] | Literal["tqdm"] | bool | None = None,
) -> RunFolder:
    """Runs a sweep pipeline into a folder like ``wvbi run`` (``set`` as ``--set``); the embedded
    quick pipeline when ``pipeline`` is None. ``progress="tqdm"`` (or True) draws a tqdm bar
    per stage (``tqdm.auto``: the widget in Jupyter), ImportError before the sweep starts if
    tqdm is not installed; a callable ``progress(stage, done, total)`` is called from the
    worker threads as items finish; None or False shows nothing."""

# --- signal -------------------------------------------------------------------------------------

def weighting_magnitude(weighting: WeightingName, freq_hz: F64) -> F64:
    """|W(f)| of an ISO 2631-1 weighting at each frequency (Hz), analytic (Annex A);
    |W(-f)| = |W(f)|. A NaN or infinite frequency raises SignalError naming its index."""

def weight(
    x_mps2: F64,
    sample_rate_hz: float,
    weighting: WeightingName = "Wk",
    *,
    realisation: RealisationName = "biquads",
    design: DesignName = "matched",
) -> F64:
    """The weighted record: cascaded biquads from rest, or the analytic response applied to the
    spectrum (``realisation="frequency_domain"``, exact for a periodic record)."""

def weighted_rms(
    x_mps2: F64,
    sample_rate_hz: float,
    weighting: WeightingName = "Wk",
    *,
    realisation: RealisationName = "biquads",
    design: DesignName = "matched",
) -> float:
    """The weighted rms a_w of a raw acceleration record, m/s2 (ISO 2631-1 eq. 1)."""

@final
class ComfortMetrics:
    weighted_rms_mps2: float
    mtvv_mps2: float
    vdv_mps175: float
    crest_factor: float
    peak_mps2: float
    duration_s: float
    comfort_class: str
    additional_methods_advised: bool

def comfort_metrics(
    x_mps2: F64,
    sample_rate_hz: float,
    weighting: WeightingName = "Wk",
    *,
    tau_s: float = 1.0,
    integration: IntegrationName = "exponential",
    realisation: RealisationName = "biquads",
    design: DesignName = "matched",
) -> ComfortMetrics:
    """Every ISO 2631-1 clause 6 metric of a raw acceleration record, weighted first."""

def rms(x: F64) -> float:
    """sqrt(mean(x^2)); 0 for an empty record."""

def running_rms(
    weighted_mps2: F64,
    sample_rate_hz: float,
    tau_s: float = 1.0,
    integration: IntegrationName = "exponential",
) -> F64:
    """The running rms of a weighted record (ISO 2631-1 eqs. 2, 3)."""

def mtvv(
    weighted_mps2: F64,
    sample_rate_hz: float,
    tau_s: float = 1.0,
    integration: IntegrationName = "exponential",
) -> float:
    """The maximum transient vibration value of a weighted record, m/s2 (eq. 4)."""

def vdv(weighted_mps2: F64, sample_rate_hz: float) -> float:
    """The vibration dose value of a weighted record, m/s^1.75 (eq. 5)."""

def crest_factor(x: F64) -> float:
    """max|x| / rms(x)."""

@final
class ThirdOctaveBands:
    """One-third-octave bands (IEC 61260-1 base 10, band 0 at 1 Hz) from the band containing
    f_min_hz to the one containing f_max_hz."""

    def __init__(self, f_min_hz: float, f_max_hz: float) -> None: ...
    def __len__(self) -> int: ...
    @property
    def index(self) -> npt.NDArray[np.int32]: ...
    @property
    def center_hz(self) -> F64: ...
    @property
    def lower_hz(self) -> F64: ...
    @property
    def upper_hz(self) -> F64: ...
    @property
    def nominal_hz(self) -> F64: ...
    @property
    def labels(self) -> list[str]: ...
    def rms(
        self,
        x: F64,
        sample_rate_hz: float,
        *,
        method: Literal["fft", "filter_bank"] = "fft",
        settle_s: float = 0.0,
    ) -> F64:
        """The rms of ``x`` in each band (FFT-bin summation, or order-4 Butterworth filters
        with the first ``settle_s`` seconds left out: finite and >= 0, else SignalError)."""

@final
class Peak:
    abs_value: float
    value: float
    index: int
    time_s: float

def abs_max(x: F64, sample_rate_hz: float, start_time_s: float = 0.0) -> Peak:
    """The first sample of largest |x| (a non-finite sample or start_time_s: SignalError)."""

def peak_envelope(
    frames: npt.NDArray[np.float64], sample_rate_hz: float, start_time_s: float = 0.0
) -> list[Peak]:
    """The peak of each column of a 2-D (steps, points) array."""

def ltr(leeward_n: F64, windward_n: F64) -> F64:
    """LTR = (F_L - F_R) / (F_L + F_R) per sample (forces positive in compression)."""

@final
class AxleLtr:
    axle: str
    ltr: F64
    max: tuple[float, int, float, float | None]
    """(value, index, time_s, x_m)."""
    min: tuple[float, int, float, float | None]
    lift_offs: list[tuple[str, int, int, float, float, float | None]]
    """(wheel, start_index, end_index, start_time_s, duration_s, start_x_m)."""

def load_transfer(
    wheels: Sequence[tuple[str, str, Literal["leeward", "windward"], F64]],
    sample_rate_hz: float,
    start_time_s: float = 0.0,
    position_m: F64 | None = None,
    lift_off_threshold_n: float = 0.0,
) -> list[AxleLtr]:
    """LTR per axle and for the whole vehicle (last, "vehicle"), with extremes and lift-offs;
    ``wheels`` as (name, axle, side, vertical_n). Forces, positions, start time and threshold
    must be finite (SignalError naming the first that is not)."""
