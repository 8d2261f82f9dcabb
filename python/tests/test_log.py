"""wvbi.read_log on logs the CLI writes: `wvbi wind` writes the field that wvbi.wind_field
returns, so the log read back must hold the same numbers, times and metadata; damaged and
missing files raise clear exceptions."""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest

import wvbi


@pytest.fixture(scope="module")
def wind_log(tmp_path_factory: pytest.TempPathFactory, wvbi_exe: Path, root: Path) -> Path:
    out = tmp_path_factory.mktemp("log") / "field.mcap"
    subprocess.run(
        [str(wvbi_exe), "wind", str(root / "data/wind/example.toml"), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    return out


def test_the_cli_log_holds_the_field_of_wind_field(wind_log: Path, root: Path) -> None:
    field = wvbi.wind_field(root / "data/wind/example.toml")
    log = wvbi.read_log(wind_log)
    assert sorted(log.channels) == ["/wind/field/u", "/wind/field/v", "/wind/field/w"]
    steps = field.u_mps.shape[1]
    for name, values in (("u", field.u_mps), ("v", field.v_mps), ("w", field.w_mps)):
        ch = log[f"/wind/field/{name}"]
        assert ch.message_type == "wvbi_msgs/msg/FieldValues"
        assert len(ch) == steps
        assert ch.sample_rate_hz == pytest.approx(1.0 / field.dt_s)
        assert ch.labels == [f"p{j}" for j in range(5)]
        assert ch.field_units == {"values": "m/s"}
        # The log is time-major (one message per step): the transpose of the field, bit for bit.
        assert ch["values"].shape == (steps, 5)
        assert np.array_equal(ch["values"], values.T)
        # Stamped at the default epoch (2000-01-01T00:00:00Z) plus the step times.
        assert log.epoch_ns == 946_684_800 * 10**9
        step_ns = np.round(np.arange(steps) * field.dt_s * 1e9).astype(np.uint64)
        np.testing.assert_array_equal(ch.time_ns, np.uint64(log.epoch_ns) + step_ns)
        np.testing.assert_allclose(ch.time_s, field.time_s, atol=1e-12)
        assert ch.x_m is not None and ch.z_m is not None
        np.testing.assert_array_equal(ch.x_m, field.points_m[:, 0])
        np.testing.assert_array_equal(ch.z_m, field.points_m[:, 2])
    run = log.metadata["wvbi.run"]
    assert run["seed"] == "1" and run["solver"] == "veers"
    assert "run.toml" in log.attachments
    assert log.resolved_config == field.resolved_toml
    assert log.truncation is None and log.skipped == {}


def test_a_truncated_log_is_read_in_part_with_a_warning(wind_log: Path, tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    data = wind_log.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.warns(RuntimeWarning, match="truncated"):
        log = wvbi.read_log(cut)
    assert log.truncation is not None
    # The components are written one after the other: the cut falls inside v.
    v = log["/wind/field/v"]
    full = wvbi.read_log(wind_log)["/wind/field/v"]
    assert 0 < len(v) < len(full)
    assert np.array_equal(v["values"], full["values"][: len(v)])


def test_bad_files_raise_clear_exceptions(tmp_path: Path, wind_log: Path) -> None:
    with pytest.raises(FileNotFoundError, match="missing.mcap"):
        wvbi.read_log(tmp_path / "missing.mcap")
    text = tmp_path / "notes.mcap"
    text.write_text("not a log")
    with pytest.raises(wvbi.LogError, match="is not an MCAP file"):
        wvbi.read_log(text)
    with pytest.raises(KeyError, match="no channel `/vehicle/seat`"):
        wvbi.read_log(wind_log)["/vehicle/seat"]
