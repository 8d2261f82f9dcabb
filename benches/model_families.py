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
7. Shear deformation (Timoshenko members), as Abaqus' B31/B32 beams of the paper's model have
   by default (l. 117: "three-dimensional beam elements" in Abaqus): the shear areas of each
   section (the slab 5/6 A both ways; the boxes their walls parallel to the shear, 2 b t; the
   blade pier 5/6 A), on family 3 (the geometry free on soil-bounded footings).
8. Twin-column piers (`pier_column_spacing_m`, free 2-10 m about an ASSUMED 6 m) on family 7:
   each column half the blade (0.6 m across x 4.0 m along: the same area and longitudinal I as
   the pier), tied to the deck by a rigid link, so the piers restrain the deck's torsion by their
   axial stiffness and its lateral sway by frame action.
9. The paper's abutment bearings (4) on 8.
10. Family 8 with the deck's lateral I free down to 0.2 of the solid slab's (the shipped bound is
   0.5): how far below the bound the deck's lateral stiffness must go for all six.
11. The shipped parameters alone, recalibrated (with the geometry's rotary inertia, as all).
12. Twin-column piers (8's) on the shipped file: no shear, footings or free geometry.
13. Twin-column piers with shear areas (7's) on the shipped file.
14. 13 on soil-bounded footings (1's).
15. 14 with the arch rise and the rib spacing free (0's without the approach piers' heights,
   which stay at their assumed values and their declared uncertainty).

The geometry family's identifiability (`wvbi calibrate --identifiability` at the shipped values:
the sensitivity of the six frequencies to its 15 parameters, singular values, correlations) is
printed after the calibrations.

Every family turns with the rotary inertia of its sections' geometry (`mass_polar_moment_m4`,
added by `geometric_inertia` to the shipped file, which does not state it): the shipped file's
rotary inertia is rho (I_y + I_z) of its calibrated second moments, so its deck turns with 1.79e5
kg m2/m instead of the 13 m slab's 3.17e5 (benches/README.md, 2026-12-25 session 23).
`--calibrated-inertia` runs the families as measured before that (the shipped file's inertia).

The bridge file is written to a temporary folder; nothing in the repository changes.

    cargo build --release && python3 benches/model_families.py [FAMILY ...]

(FAMILY: the numbers above, to run only those; all of them and the identifiability without.
`--write DIR` keeps each calibrated file as DIR/family_K.toml, `--max-evaluations N` is passed
on, default 1500.)
"""
import argparse, pathlib, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
WVBI = ROOT / "target/release/wvbi"
SHIPPED_AS_IS = (ROOT / "data/bridges/wild_bridge.toml").read_text()

# (the line a section's mass polar moment follows, its geometry's I_y + I_z): the sections'
# nominal geometry of the shipped file's comments and [calibration] (13.0 x 0.601 m slab,
# 1.6 x 0.8 m and 0.8 x 0.8 m boxes with 60 mm walls, the 1.2 x 4.0 m blade).
POLAR_MOMENTS = [
    ("nonstructural_rotary_inertia_kgm2pm = 39546.0\n", 0.23517 + 110.033),
    ("second_moment_z_m4 = 0.0446971\ntorsion_constant_m4 = 0.0684\n", 0.029487 + 0.089365),
    ("second_moment_z_m4 = 0.00884339\ntorsion_constant_m4 = 0.0243\n", 2 * 0.016316),
    ("second_moment_z_m4 = 0.288002\ntorsion_constant_m4 = 1.869\n", 6.4 + 0.576),
]


def geometric_inertia(base: str) -> str:
    for line, polar in POLAR_MOMENTS:
        assert base.count(line) == 1, f"the shipped section `{line.strip()}` moved: update POLAR_MOMENTS"
        base = base.replace(line, f"{line}mass_polar_moment_m4 = {polar:.6g}\n")
    return base


# The families' starting file (main() swaps in SHIPPED_AS_IS under --calibrated-inertia).
BASE = {"file": geometric_inertia(SHIPPED_AS_IS)}
K_RX, K_Y = 1.16e10, 2.66e9  # Gazetas at G = 200 MPa: 6 m along x, 4 m across (see above)


MARKER = '  { path = "sections.pier.second_moment_z_m4"'


def with_parameters(text: str, lines: list[str]) -> str:
    at = text.index(MARKER)
    end = text.index("\n", at) + 1
    return text[:end] + "".join(f"  {line},\n" for line in lines) + text[end:]


RISE_AND_RIBS = [
    '{ path = "arch_bridge.arch_rise_m", nominal = 18.0, min_ratio = 0.7, max_ratio = 1.0, source = "ASSUMED rise" }',
    '{ path = "arch_bridge.rib_spacing_m", nominal = 6.0, min_ratio = 0.5, max_ratio = 2.0, source = "ASSUMED rib spacing" }',
]


def rise_and_ribs() -> str:
    return with_parameters(BASE["file"], RISE_AND_RIBS)


def geometry() -> str:
    piers = [
        f'{{ path = "arch_bridge.pier_heights_m[{i}]", nominal = {h}, min_ratio = 0.8, max_ratio = 1.2, source = "ASSUMED approach pier height" }}'
        for i, h in [(0, 7.0), (1, 12.0), (4, 12.0), (5, 7.0)]
    ]
    return with_parameters(
        BASE["file"],
        piers + RISE_AND_RIBS,
    )


def footings(min_ratio: float, base: str | None = None) -> str:
    base = BASE["file"] if base is None else base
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


def paper_bearings(base: str | None = None, free: bool = False) -> str:
    base = BASE["file"] if base is None else base
    assert GUIDE in base, "the shipped abutment springs moved: update GUIDE"
    text = base.replace(GUIDE, f"translational_npm = [{K_H}, {K_H}, 809400000.0]")
    if not free:
        return text
    return with_parameters(
        text,
        [f'{{ path = "arch_bridge.abutment_bearing.translational_npm[1]", nominal = {K_H}, min_ratio = 1.0, max_ratio = 2540.0, source = "EB shear (paper l. 125-128) up to a rigid guide" }}'],
    )


# (line of the section's torsion constant, shear areas along local y and z): see family 7.
SHEAR_AREAS = [
    ("torsion_constant_m4 = 1.06564\n", 6.5108, 6.5108),  # deck slab 13.0 x 0.601: 5/6 A
    ("torsion_constant_m4 = 0.0684\n", 0.192, 0.096),  # arch box 1.6 (y) x 0.8 (z), t = 0.06
    ("torsion_constant_m4 = 0.0243\n", 0.096, 0.096),  # column box 0.8 x 0.8, t = 0.06
    ("torsion_constant_m4 = 1.869\n", 4.0, 4.0),  # blade pier 1.2 x 4.0: 5/6 A
]


def timoshenko(base: str) -> str:
    for line, a_y, a_z in SHEAR_AREAS:
        assert base.count(line) == 1, f"the shipped section `{line.strip()}` moved: update SHEAR_AREAS"
        base = base.replace(line, f"{line}shear_area_y_m2 = {a_y}\nshear_area_z_m2 = {a_z}\n")
    return base


BLADE_POLAR = f"mass_polar_moment_m4 = {6.4 + 0.576:.6g}\n"  # the blade's, from geometric_inertia
BLADE = "area_m2 = 4.8\nsecond_moment_y_m4 = 3.20011\nsecond_moment_z_m4 = 0.288002\ntorsion_constant_m4 = 1.869\n"


def twin_columns(base: str) -> str:
    """Each column 0.6 m across x 4.0 m along (half the blade): A = 2.4 m2, I_y = 3.2 m4,
    I_z = 4.0 * 0.6^3 / 12 = 0.072 m4, J = 4.0 * 0.6^3 (1/3 - 0.21 * 0.6 / 4.0) = 0.26078 m4
    (until 2026-12-25 0.2653, an arithmetic slip: the families measured before used it)."""
    assert base.count(BLADE) == 1, "the shipped pier section moved: update BLADE"
    text = base.replace(BLADE, "area_m2 = 2.4\nsecond_moment_y_m4 = 1.6\nsecond_moment_z_m4 = 0.072\ntorsion_constant_m4 = 0.26078\n")
    if BLADE_POLAR in text:  # each column's own geometry: 3.2 + 0.072
        text = text.replace(BLADE_POLAR, "mass_polar_moment_m4 = 3.272\n")
    text = text.replace("shear_area_y_m2 = 4.0\nshear_area_z_m2 = 4.0\n", "shear_area_y_m2 = 2.0\nshear_area_z_m2 = 2.0\n")
    text = text.replace('{ path = "sections.pier.second_moment_y_m4", nominal = 6.4,', '{ path = "sections.pier.second_moment_y_m4", nominal = 3.2,')
    text = text.replace('{ path = "sections.pier.second_moment_z_m4", nominal = 0.576,', '{ path = "sections.pier.second_moment_z_m4", nominal = 0.072,')
    text = text.replace("pier_elements = 4\n", "pier_elements = 4\npier_column_spacing_m = 6.0\n")
    return with_parameters(
        text,
        ['{ path = "arch_bridge.pier_column_spacing_m", nominal = 6.0, min_ratio = 0.3333, max_ratio = 1.6667, source = "ASSUMED twin columns under the deck, 2-10 m apart" }'],
    )


DECK_LATERAL = '{ path = "sections.deck.second_moment_z_m4", nominal = 110.033,'


def deck_lateral_free(base: str, min_ratio: float) -> str:
    assert base.count(DECK_LATERAL) == 1, "the deck's lateral I parameter moved: update DECK_LATERAL"
    return base.replace(DECK_LATERAL, f"{DECK_LATERAL} min_ratio = {min_ratio},")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("family", type=int, nargs="*")
    parser.add_argument("--write", type=pathlib.Path)
    parser.add_argument("--max-evaluations", type=int, default=1500)
    parser.add_argument("--calibrated-inertia", action="store_true")
    args = parser.parse_args()
    if args.calibrated_inertia:
        BASE["file"] = SHIPPED_AS_IS
    families = [
        ("the geometry free (fixed bases)", geometry()),
        ("footings, soil-bounded (G >= 50 MPa)", footings(0.25)),
        ("footings to their limit (laterally hinged piers)", footings(1e-6)),
        ("the geometry free on soil-bounded footings", footings(0.25, geometry())),
        ("the paper's abutment bearings (no lateral guide)", paper_bearings()),
        ("the lateral bearing free (EB shear to a rigid guide)", paper_bearings(free=True)),
        ("the geometry on footings and the paper's bearings", paper_bearings(footings(0.25, geometry()))),
        ("shear deformation on the geometry and footings", timoshenko(footings(0.25, geometry()))),
        ("twin-column piers on 7", twin_columns(timoshenko(footings(0.25, geometry())))),
        ("the paper's abutment bearings on 8", paper_bearings(twin_columns(timoshenko(footings(0.25, geometry()))))),
        ("8 with the deck's lateral I down to 0.2", deck_lateral_free(twin_columns(timoshenko(footings(0.25, geometry()))), 0.2)),
        ("the shipped parameters alone", BASE["file"]),
        ("twin-column piers on the shipped file", twin_columns(BASE["file"])),
        ("twin-column piers and shear areas on the shipped file", twin_columns(timoshenko(BASE["file"]))),
        ("13 on soil-bounded footings", twin_columns(timoshenko(footings(0.25)))),
        ("14 with the arch rise and rib spacing free", twin_columns(timoshenko(footings(0.25, rise_and_ribs())))),
    ]
    runs = [
        (name, text, ["--max-evaluations", str(args.max_evaluations)]
         + (["--write", str(args.write.resolve() / f"family_{k}.toml"), "--accept-bounds"] if args.write else []))
        for k, (name, text) in enumerate(families)
        if not args.family or k in args.family
    ]
    if args.write:
        args.write.mkdir(parents=True, exist_ok=True)
    if not args.family:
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
