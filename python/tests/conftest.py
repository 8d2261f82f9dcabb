"""Shared fixtures: the repository root and the `wvbi` CLI (for logs the CLI writes)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root() -> Path:
    return ROOT


@pytest.fixture(scope="session")
def wvbi_exe() -> Path:
    """The CLI binary: $WVBI_EXE, else target/release/wvbi, built if missing."""
    given = os.environ.get("WVBI_EXE")
    if given:
        return Path(given)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "wvbi"
    if not exe.exists():
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "wvbi"], cwd=ROOT, check=True
        )
    return exe
