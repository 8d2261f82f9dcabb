"""wvbi.modes against Euler-Bernoulli: a simply supported steel beam (planar, 10 elements),
f_n = n^2 pi / (2 L^2) sqrt(E I / m), as tests/fe_oracles.rs; errors located in the file."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import wvbi

E, G, RHO, A, IY, IZ, J, L = 210e9, 81e9, 7850.0, 0.02, 4e-5, 1e-5, 2e-5, 10.0


def beam(n: int) -> str:
    lines = [
        f"[materials.steel]\nelastic_modulus_pa = {E:e}\nshear_modulus_pa = {G:e}\n"
        f"density_kgpm3 = {RHO}\n",
        f"[sections.s]\narea_m2 = {A}\nsecond_moment_y_m4 = {IY:e}\n"
        f"second_moment_z_m4 = {IZ:e}\ntorsion_constant_m4 = {J:e}\n",
    ]
    for i in range(n + 1):
        lines.append(f'[[nodes]]\nid = "n{i}"\nx_m = {L * i / n}\ny_m = 0.0\nz_m = 0.0\n')
    for i in range(n):
        lines.append(
            f'[[members]]\nid = "e{i}"\nnodes = ["n{i}", "n{i + 1}"]\nsection = "s"\n'
            'material = "steel"\n'
        )
    # Planar (x-z) bending: uy, rx, rz fixed everywhere; pinned at n0, roller at the far end.
    for i in range(n + 1):
        lines.append(f'[[supports]]\nnode = "n{i}"\nfixed = ["uy", "rx", "rz"]\n')
    lines.append('[[supports]]\nnode = "n0"\nfixed = ["ux", "uz"]\n')
    lines.append(f'[[supports]]\nnode = "n{n}"\nfixed = ["uz"]\n')
    return "\n".join(lines)


def test_simply_supported_beam_within_half_a_percent(tmp_path: Path) -> None:
    path = tmp_path / "beam.toml"
    path.write_text(beam(10))
    modes = wvbi.modes(path, count=3, shapes=True)
    exact = [k * k * math.pi / (2 * L * L) * math.sqrt(E * IY / (RHO * A)) for k in (1, 2, 3)]
    np.testing.assert_allclose(modes.frequency_hz, exact, rtol=0.005)
    assert modes.kind == ["vertical"] * 3
    assert modes.nodes == [f"n{i}" for i in range(11)]
    assert modes.components == ["ux", "uy", "uz", "rx", "ry", "rz"]
    assert modes.effective_mass_fraction.shape == (3, 6)
    # The first mode's shape is a half sine in uz: zero at the supports, largest mid-span.
    assert modes.shapes is not None and modes.shapes.shape == (3, 11, 6)
    uz = modes.shapes[0, :, 2]
    assert uz[0] == 0.0 and uz[-1] == 0.0
    np.testing.assert_allclose(uz / uz[5], np.sin(np.pi * np.arange(11) / 10), atol=1e-3)
    below = wvbi.modes(path, below_hz=exact[1] * 1.01)
    assert len(below) == 2


def test_bridge_errors_are_located(tmp_path: Path) -> None:
    path = tmp_path / "beam.toml"
    path.write_text(beam(2).replace('section = "s"', 'section = "t"', 1))
    with pytest.raises(wvbi.ConfigError) as e:
        wvbi.modes(path)
    assert e.value.field.startswith("members[0]")
    assert e.value.line is not None and "`t`" in str(e.value)
    with pytest.raises(ValueError, match="count = 0 asks for no modes"):
        wvbi.modes(path, count=0)
    with pytest.raises(FileNotFoundError, match="cannot read"):
        wvbi.modes(tmp_path / "none.toml")
