"""wvbi.run: one run of the quick pipeline from Python gives the same tables as `wvbi run`
with the same --set, value for value, read through the Arrow PyCapsule interface by pyarrow
(and polars); errors name the override."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import wvbi

# One wind speed, one vehicle speed, no baseline: one run; no report (figures: slow, not tables).
SET = {
    "sweep.basic_wind_speed_mps": [10.0],
    "sweep.vehicle_speed_kmh": [80.0],
    "baseline.no_wind": False,
}
STAGES = "simulate,analyze,aggregate"


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory, wvbi_exe: Path, root: Path):
    base = tmp_path_factory.mktemp("run")
    folder = wvbi.run(
        root / "pipelines/quick.toml", out=base / "py", set=SET, jobs=2, stages=STAGES
    )
    cli = base / "cli"
    subprocess.run(
        [
            str(wvbi_exe), "run", str(root / "pipelines/quick.toml"), "--out", str(cli),
            "--jobs", "2", "--stages", STAGES, "--quiet",
            "--set", "sweep.basic_wind_speed_mps=[10.0]",
            "--set", "sweep.vehicle_speed_kmh=[80.0]",
            "--set", "baseline.no_wind=false",
        ],
        check=True, capture_output=True,
    )  # fmt: skip
    return folder, cli


def test_the_run_is_the_cli_run(folders) -> None:
    folder, cli = folders
    assert (folder.runs_planned, folder.ok, folder.failed) == (1, 1, 0)
    assert folder.simulated == 1 and folder.failed_runs == []
    names = sorted(p.stem for p in (cli / "tables").glob("*.parquet"))
    assert sorted(folder.tables) == names and "comfort" in names
    for name in names:
        mine = pa.table(folder[name])  # through __arrow_c_stream__
        assert len(folder[name]) == mine.num_rows
        theirs = pq.read_table(cli / "tables" / f"{name}.parquet")
        assert mine.schema.equals(theirs.schema, check_metadata=False), name
        assert mine.equals(theirs), name


def test_polars_reads_a_table_through_the_capsule(folders) -> None:
    polars = pytest.importorskip("polars")
    folder, _ = folders
    frame = polars.DataFrame(folder["comfort"])
    assert frame.height == len(folder["comfort"]) > 0
    assert "weighted_rms_mps2" in frame.columns


def test_a_second_call_resumes(folders, root: Path) -> None:
    folder, _ = folders
    again = wvbi.run(root / "pipelines/quick.toml", out=folder.path, set=SET, jobs=1, stages=STAGES)
    assert (again.skipped, again.simulated) == (1, 0)


def test_progress_is_reported_per_stage(tmp_path: Path, root: Path) -> None:
    calls: list[tuple[str, int, int]] = []
    folder = wvbi.run(
        root / "pipelines/quick.toml",
        out=tmp_path / "p",
        set=SET,
        jobs=2,
        stages=STAGES,
        progress=lambda stage, done, total: calls.append((stage, done, total)),
    )
    simulate = [c for c in calls if c[0] == "simulate"]
    assert simulate[0] == ("simulate", 0, 1) and simulate[-1] == ("simulate", 1, 1)
    assert folder.ok == 1

    def broken(stage: str, done: int, total: int) -> None:
        raise RuntimeError("the progress bar broke")

    with pytest.raises(RuntimeError, match="the progress bar broke"):
        wvbi.run(
            root / "pipelines/quick.toml", out=tmp_path / "q", set=SET, jobs=1,
            stages=STAGES, progress=broken,
        )  # fmt: skip


def test_progress_tqdm_draws_one_bar_per_stage(
    tmp_path: Path, root: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import tqdm  # noqa: F401  (in .ci/requirements.txt: this test must not be skipped in CI)

    for i, progress in enumerate(("tqdm", True)):
        folder = wvbi.run(
            root / "pipelines/quick.toml", out=tmp_path / f"t{i}", set=SET, jobs=2,
            stages=STAGES, progress=progress,
        )  # fmt: skip
        assert folder.ok == 1
        err = capsys.readouterr().err
        # tqdm's bars on stderr, each closed at its total: "simulate: 100%|#####| 1/1 [...]".
        for stage in ("simulate", "analyze", "aggregate"):
            done = re.findall(rf"{stage}: 100%\|[^|]*\| (\d+)/(\d+) ", err)
            assert done and done[-1][0] == done[-1][1], (stage, err)
        assert re.search(r"simulate: 100%\|[^|]*\| 1/1 ", err), err
    # False is no progress at all.
    wvbi.run(
        root / "pipelines/quick.toml", out=tmp_path / "quiet", set=SET, jobs=1,
        stages=STAGES, progress=False,
    )  # fmt: skip
    assert "simulate" not in capsys.readouterr().err


def test_progress_tqdm_without_tqdm_is_a_clear_error(
    tmp_path: Path, root: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    # As if tqdm were not installed: importing it raises ImportError.
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    for progress in ("tqdm", True):
        with pytest.raises(ImportError, match=r"progress=\"tqdm\" needs the tqdm package "
                           r"\(python3 -m pip install tqdm\)"):  # fmt: skip
            wvbi.run(root / "pipelines/quick.toml", out=tmp_path / "n", set=SET, progress=progress)
        # Refused before the sweep starts: no folder written.
        assert not (tmp_path / "n").exists()
    with pytest.raises(ValueError, match=r"progress: unknown `bars`"):
        wvbi.run(root / "pipelines/quick.toml", out=tmp_path / "n", set=SET, progress="bars")
    with pytest.raises(TypeError, match=r"progress: expected a callable .* got int"):
        wvbi.run(root / "pipelines/quick.toml", out=tmp_path / "n", set=SET, progress=5)
    assert not (tmp_path / "n").exists()


def test_run_errors(tmp_path: Path, root: Path) -> None:
    with pytest.raises(wvbi.WvbiError, match="simulation.solver"):
        wvbi.run(
            root / "pipelines/quick.toml",
            out=tmp_path / "x",
            set={"simulation.solver": "nope"},
        )
    with pytest.raises(ValueError, match="jobs must be at least 1"):
        wvbi.run(out=tmp_path / "y", jobs=0)
    with pytest.raises(FileNotFoundError, match="missing.toml"):
        wvbi.run(tmp_path / "missing.toml", out=tmp_path / "z")
