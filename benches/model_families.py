#!/usr/bin/env python3
"""Which model family reaches Table 2's L1 (issue 25 part 5): the shipped Wild Bridge's
calibration, with more of what no source gives set free, calibrated with `wvbi calibrate`.

0. The geometry: the approach piers' heights (each +-20 %, the valley following them through
   `[site] pier_footings_m`), the arch rise (0.7-1 of 18 m: the crown meets the deck at most) and
   the rib spacing (3-12 m), on top of the shipped section parameters; fixed bases.
1. Piers on footings (`[arch_bridge.pier_foundation]`), soil-bounded: the lateral rocking K_rx and sway K_y of a 6 x 4 m footing by Gazetas'
   surface-footing formulas (recalled: Gazetas 1991, Foundation Engineering Handbook ch. 15) at
   G = 200 MPa, nu = 0.3 (ASSUMED: dense gravel or weathered rock on the valley slopes), free
   between G = 50 MPa (stiff soil, ratio 0.25) and G = 2 GPa (rock, ratio 10); the footing's
   other DOFs rigid (they move the vertical modes, which the fixed base already matches).
2. The footing family's limit: the same two stiffnesses free down to 1e-6 of nominal, i.e. piers laterally
   hinged (bearings or a pinned base), which no soil under a bridge footing gives.
3. Both unknowns at once: the geometry of 0 free on the soil-bounded footings of 1.
4. The abutment bearings as the paper states them (l. 125-128: four elastomeric bearings "that
   allow vertical and horizontal displacements", linear springs both ways, EN 1337-3): the
   lateral spring the EN 1337-3 shear stiffness the longitudinal one already has (4 x 0.984
   MN/m) instead of the shipped file's ASSUMED rigid lateral guide (1e10 N/m).
5. The lateral bearing free between that shear stiffness and the rigid guide (ratio 1-2540).
6. The geometry free on soil-bounded footings and the paper's bearings: 3 and 4 at once.

The geometry family's identifiability (`wvbi calibrate --identifiability` at the shipped values:
the sensitivity of the six frequencies to its 15 parameters, singular values, correlations) is
printed after the calibrations.

The bridge file is written to a temporary folder; nothing in the repository changes.

    cargo build --release && python3 benches/model_families.py [FAMILY ...]

(FAMILY: the numbers above, to run only those; all of them and the identifiability without.)
"""
import pathlib, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
WVBI = ROOT / "target/release/wvbi"
SHIPPED = (ROOT / "data/bridges/wild_bridge.toml").read_text()
K_RX, K_Y = 1.16e10, 2.66e9  # Gazetas at G = 200 MPa: 6 m along x, 4 m across (see above)


MARKER = '  { path = "sections.pier.second_moment_z_m4"'


def with_parameters(text: str, lines: list[str]) -> str:
    at = text.index(MARKER)
    end = text.index("\n", at) + 1
    return text[:end] + "".join(f"  {line},\n" for line in lines) + text[end:]


def geometry() -> str:
    piers = [
        f'{{ path = "arch_bridge.pier_heights_m[{i}]", nominal = {h}, min_ratio = 0.8, max_ratio = 1.2, source = "ASSUMED approach pier height" }}'
        for i, h in [(0, 7.0), (1, 12.0), (4, 12.0), (5, 7.0)]
    ]
    return with_parameters(
        SHIPPED,
        piers
        + [
            '{ path = "arch_bridge.arch_rise_m", nominal = 18.0, min_ratio = 0.7, max_ratio = 1.0, source = "ASSUMED rise" }',
            '{ path = "arch_bridge.rib_spacing_m", nominal = 6.0, min_ratio = 0.5, max_ratio = 2.0, source = "ASSUMED rib spacing" }',
        ],
    )


def footings(min_ratio: float, base: str = SHIPPED) -> str:
    text = base.replace(
        "[deck]\nhalf_width_m",
        "[arch_bridge.pier_foundation]\n"
        f"translational_npm = [1e13, {K_Y:e}, 1e13]\n"
        f"rotational_nmprad = [{K_RX:e}, 1e14, 1e14]\n\n[deck]\nhalf_width_m",
    )
    return with_parameters(
        text,
        [
            f'{{ path = "arch_bridge.pier_foundation.rotational_nmprad[0]", nominal = {K_RX:e}, min_ratio = {min_ratio}, max_ratio = 10.0, source = "Gazetas, G = 200 MPa" }}',
            f'{{ path = "arch_bridge.pier_foundation.translational_npm[1]", nominal = {K_Y:e}, min_ratio = {min_ratio}, max_ratio = 10.0, source = "Gazetas, G = 200 MPa" }}',
        ],
    )


GUIDE = "translational_npm = [3937500.0, 10000000000.0, 809400000.0]"
K_H = 3937500.0  # 4 bearings x G A / t = 0.984 MN/m (the shipped file's derivation)


def paper_bearings(base: str = SHIPPED, free: bool = False) -> str:
    assert GUIDE in base, "the shipped abutment springs moved: update GUIDE"
    text = base.replace(GUIDE, f"translational_npm = [{K_H}, {K_H}, 809400000.0]")
    if not free:
        return text
    return with_parameters(
        text,
        [f'{{ path = "arch_bridge.abutment_bearing.translational_npm[1]", nominal = {K_H}, min_ratio = 1.0, max_ratio = 2540.0, source = "EB shear (paper l. 125-128) up to a rigid guide" }}'],
    )


def main() -> int:
    families = [
        ("the geometry free (fixed bases)", geometry()),
        ("footings, soil-bounded (G >= 50 MPa)", footings(0.25)),
        ("footings to their limit (laterally hinged piers)", footings(1e-6)),
        ("the geometry free on soil-bounded footings", footings(0.25, geometry())),
        ("the paper's abutment bearings (no lateral guide)", paper_bearings()),
        ("the lateral bearing free (EB shear to a rigid guide)", paper_bearings(free=True)),
        ("the geometry on footings and the paper's bearings", paper_bearings(footings(0.25, geometry()))),
    ]
    only = [int(a) for a in sys.argv[1:]]
    runs = [(name, text, []) for k, (name, text) in enumerate(families) if not only or k in only]
    if not only:
        runs.append(("identifiability of the geometry family", geometry(), ["--identifiability"]))
    for name, text, flags in runs:
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "wild_family.toml"
            path.write_text(text)
            out = subprocess.run(
                [str(WVBI), "calibrate", str(path), "--targets", str(ROOT / "data/bridges/wild_bridge_modes.csv"), *flags],
                capture_output=True, text=True,
            )
            print(f"== {name}\n{out.stdout}{out.stderr}")
            if out.returncode != 0:
                return out.returncode
    return 0


if __name__ == "__main__":
    sys.exit(main())
