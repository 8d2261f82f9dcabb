"""No copy between wvbi's memory and what Python reads, checked by address.

- A table of >= 10^5 rows from a real run of the quick pipeline (`spectra` up to 125 Hz, four
  seeds): every buffer pyarrow holds after `pa.table(folder["spectra"])` is at the address of
  a buffer the Parquet reader decoded on the Rust side for that very export
  (`Table._exported_buffer_addresses()`), and pyarrow's memory pool does not grow by the table.
- numpy arrays of `wind_field` and `read_log`: the memory of the Rust vector handed over to
  numpy (the array's base is the vector's container, not numpy's allocation), the same object
  at every access, and a 2-D field a view of that vector.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

import wvbi

# The quick pipeline with the spectra up to the log's Nyquist frequency and four seeds:
# 32 runs, ~10^5 spectrum rows, a few seconds on 2 cores.
BIG = {"analysis.spectrum_max_hz": 125.0, "sweep.seed": [0, 1, 2, 3]}
STAGES = "simulate,analyze,aggregate"


@pytest.fixture(scope="module")
def big(tmp_path_factory: pytest.TempPathFactory, root: Path) -> wvbi.RunFolder:
    out = tmp_path_factory.mktemp("zero_copy") / "big"
    return wvbi.run(root / "pipelines/quick.toml", out=out, set=BIG, jobs=2, stages=STAGES)


def pyarrow_addresses(chunk: pa.Array) -> list[int]:
    """The addresses of a chunk's buffers (validity first when present, children after)."""
    return [b.address for b in chunk.buffers() if b is not None]


def test_pyarrow_reads_the_buffers_the_rust_side_decoded(big: wvbi.RunFolder) -> None:
    spectra = big["spectra"]
    assert len(spectra) >= 100_000
    before = pa.total_allocated_bytes()
    table = pa.table(spectra)  # through __arrow_c_stream__
    grown = pa.total_allocated_bytes() - before
    assert table.num_rows == len(spectra)
    # A copy into pyarrow's memory would allocate the table's bytes (several MB) in its pool.
    assert table.nbytes > 4_000_000
    assert grown < 0.01 * table.nbytes, (grown, table.nbytes)
    decoded = spectra._exported_buffer_addresses()
    assert len(decoded) == table.column(0).num_chunks > 1
    compared = 0
    for i, column in enumerate(table.columns):
        assert column.num_chunks == len(decoded), table.column_names[i]
        for b, chunk in enumerate(column.chunks):
            got = pyarrow_addresses(chunk)
            assert got == decoded[b][i], (table.column_names[i], b)
            compared += len(got)
    # Every column of every batch has its data buffer: at least one address each.
    assert compared >= table.num_columns * len(decoded)


def test_each_export_is_a_new_stream_of_new_buffers(big: wvbi.RunFolder) -> None:
    # The capsule is a stream of the file's batches, decoded anew at each export: the
    # addresses recorded are the current export's, which a stale list would not be.
    spectra = big["spectra"]
    first = pa.table(spectra)
    first_addresses = spectra._exported_buffer_addresses()
    reader = pa.RecordBatchReader.from_stream(spectra)
    batches = list(reader)
    second_addresses = spectra._exported_buffer_addresses()
    assert len(batches) == len(second_addresses)
    for batch, columns in zip(batches, second_addresses):
        assert [pyarrow_addresses(c) for c in batch.columns] == columns
    # Both tables alive at once: their buffers are distinct memory, the same values.
    assert first_addresses != second_addresses
    assert pa.Table.from_batches(batches).equals(first)


def owner(array: np.ndarray) -> object:
    """The object at the end of an array's chain of bases (the memory's owner)."""
    while isinstance(array.base, np.ndarray):
        array = array.base
    return array.base


def assert_rust_memory(array: np.ndarray) -> None:
    """The array's memory is a Rust vector moved into numpy (rust-numpy's container), not an
    allocation of numpy's that the values were copied into."""
    assert not array.flags.owndata
    assert type(owner(array)).__name__ == "PySliceContainer"
    root = array
    while isinstance(root.base, np.ndarray):
        root = root.base
    # A view of the whole vector, from its first element.
    assert array.__array_interface__["data"][0] == root.__array_interface__["data"][0]
    assert np.shares_memory(array, root)
    assert root.nbytes == array.nbytes


def test_wind_field_arrays_are_the_generated_vectors(root: Path) -> None:
    field = wvbi.wind_field(root / "data/wind/line53.toml")
    for name in ("u_mps", "v_mps", "w_mps"):
        array = getattr(field, name)
        assert array.shape == (53, 16384) and array.flags.c_contiguous
        assert_rust_memory(array)
        # The attribute is the array, not a fresh copy per access.
        again = getattr(field, name)
        assert again is array
        assert again.__array_interface__["data"][0] == array.__array_interface__["data"][0]
    for name in ("time_s", "freq_hz", "mean_speed_mps", "points_m", "sigma_mps"):
        assert_rust_memory(getattr(field, name))


def test_log_arrays_are_the_decoded_vectors(tmp_path: Path, wvbi_exe: Path, root: Path) -> None:
    import subprocess

    log_path = tmp_path / "line53.mcap"
    subprocess.run(
        [str(wvbi_exe), "wind", str(root / "data/wind/line53.toml"), "--out", str(log_path)],
        check=True,
        capture_output=True,
    )
    log = wvbi.read_log(log_path)
    channel = log["/wind/field/u"]
    values = channel["values"]
    assert values.shape == (16384, 53)
    for array in (values, channel.time_s, channel.time_ns, channel.x_m):
        assert array is not None
        assert_rust_memory(array)
    assert channel["values"] is values and channel.fields["values"] is values
    assert channel.time_s is channel.time_s
