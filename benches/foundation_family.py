#!/usr/bin/env python3
"""Which model family reaches Table 2's L1 (issue 25 part 5): the shipped Wild Bridge with its
piers on footings (`[arch_bridge.pier_foundation]`), calibrated twice with `wvbi calibrate`.

1. Soil-bounded: the lateral rocking K_rx and sway K_y of a 6 x 4 m footing by Gazetas'
   surface-footing formulas (recalled: Gazetas 1991, Foundation Engineering Handbook ch. 15) at
   G = 200 MPa, nu = 0.3 (ASSUMED: dense gravel or weathered rock on the valley slopes), free
   between G = 50 MPa (stiff soil, ratio 0.25) and G = 2 GPa (rock, ratio 10); the footing's
   other DOFs rigid (they move the vertical modes, which the fixed base already matches).
2. The family's limit: the same two stiffnesses free down to 1e-6 of nominal, i.e. piers laterally
   hinged (bearings or a pinned base), which no soil under a bridge footing gives.

The bridge file is written to a temporary folder; nothing in the repository changes.

    cargo build --release && python3 benches/foundation_family.py
"""
import pathlib, subprocess, sys, tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
WVBI = ROOT / "target/release/wvbi"
SHIPPED = (ROOT / "data/bridges/wild_bridge.toml").read_text()
K_RX, K_Y = 1.16e10, 2.66e9  # Gazetas at G = 200 MPa: 6 m along x, 4 m across (see above)


def variant(min_ratio: float) -> str:
    text = SHIPPED.replace(
        "[deck]\nhalf_width_m",
        "[arch_bridge.pier_foundation]\n"
        f"translational_npm = [1e13, {K_Y:e}, 1e13]\n"
        f"rotational_nmprad = [{K_RX:e}, 1e14, 1e14]\n\n[deck]\nhalf_width_m",
    )
    extra = (
        f'  {{ path = "arch_bridge.pier_foundation.rotational_nmprad[0]", nominal = {K_RX:e}, min_ratio = {min_ratio}, max_ratio = 10.0, source = "Gazetas, G = 200 MPa" }},\n'
        f'  {{ path = "arch_bridge.pier_foundation.translational_npm[1]", nominal = {K_Y:e}, min_ratio = {min_ratio}, max_ratio = 10.0, source = "Gazetas, G = 200 MPa" }},\n'
    )
    marker = '  { path = "sections.pier.second_moment_z_m4"'
    at = text.index(marker)
    end = text.index("\n", at) + 1
    return text[:end] + extra + text[end:]


def main() -> int:
    for name, ratio in [("soil-bounded (G >= 50 MPa)", 0.25), ("laterally hinged piers (limit)", 1e-6)]:
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "wild_foundations.toml"
            path.write_text(variant(ratio))
            out = subprocess.run(
                [str(WVBI), "calibrate", str(path), "--targets", str(ROOT / "data/bridges/wild_bridge_modes.csv")],
                capture_output=True, text=True,
            )
            print(f"== {name}\n{out.stdout}{out.stderr}")
            if out.returncode != 0:
                return out.returncode
    return 0


if __name__ == "__main__":
    sys.exit(main())
