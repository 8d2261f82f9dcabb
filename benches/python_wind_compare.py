"""wvbi.wind_field against PyConTurb 2.7.4 in the same Python process (issue 30, item 4), on
data/wind/line53.toml: 53 points x 3 components x 2^14 steps.

The PyConTurb case is benches/pyconturb_compare.py's (the same spectra, coherence and seed
handling, imported from it; see its docstring for what differs between the generators); there
each generator runs as its own process, here both are calls in this interpreter, the way a
notebook or an optimisation loop uses them. PyConTurb runs with OPENBLAS_NUM_THREADS=1 (set
before numpy loads: on 2 cores its default threads are many times slower); wvbi.wind_field
releases the GIL and uses one rayon thread per core. Prints the best of `--rounds` for each and
the ratio PyConTurb / wvbi.

    python3 -m pip install ./python pyconturb==2.7.4
    python3 benches/python_wind_compare.py [--rounds 3] [--config data/wind/line53.toml]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import wvbi  # noqa: E402

HERE = Path(__file__).resolve().parent


def process_bench():
    spec = importlib.util.spec_from_file_location("pyconturb_compare", HERE / "pyconturb_compare.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def pyconturb_field(bench, config: Path):
    """PyConTurb's field of the case, as pyconturb_compare.py's child process makes it."""
    from pyconturb import gen_spat_grid, gen_turb

    y, z, speed, dt_s, steps, seed = bench.case(config)
    sigma_u = speed / np.log(z / bench.Z0_M["II"])

    def sig_func(spat_df, **kwargs):
        k = spat_df.loc["k"].values.astype(int)
        return sigma_u * np.asarray(bench.INTENSITY_RATIOS)[k]

    def spec_func(f, spat_df, **kwargs):
        k = spat_df.loc["k"].values.astype(int)
        tau = (np.asarray(bench.LENGTH_SCALES_M)[k] / speed).reshape(1, -1)
        a = np.asarray(bench.SPECTRUM_A)[k].reshape(1, -1)
        f = np.reshape(f, (-1, 1))
        return (a * tau / (1.0 + 1.5 * a * f * tau) ** (5.0 / 3.0)) * (sigma_u**2)

    def coh_func(ic, freq, r, **kwargs):
        return np.where(freq > 0, np.exp(-bench.DECAY_ACROSS[ic] * freq * r / speed), 0.0)

    spat_df = gen_spat_grid(np.asarray(y), np.asarray([z]))
    return gen_turb(spat_df, T=dt_s * steps, nt=steps, coh_model=coh_func, sig_func=sig_func,
                    spec_func=spec_func, u_ref=speed, z_ref=z, seed=seed, nf_chunk=64)  # fmt: skip


def best_of(rounds: int, f):
    times, value = [], None
    for _ in range(rounds):
        t = time.perf_counter()
        value = f()
        times.append(time.perf_counter() - t)
    return min(times), value


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--config", type=Path, default=HERE.parent / "data/wind/line53.toml")
    args = p.parse_args()
    bench = process_bench()
    t_wvbi, field = best_of(args.rounds, lambda: wvbi.wind_field(args.config))
    t_pct, turb = best_of(args.rounds, lambda: pyconturb_field(bench, args.config))
    print(f"{args.config}: {field.u_mps.shape[0]} points x 3 x {field.u_mps.shape[1]} steps")
    print(f"  wvbi.wind_field   : {t_wvbi:.3f} s (best of {args.rounds})")
    print(f"  pyconturb.gen_turb: {t_pct:.3f} s (best of {args.rounds}, shape {turb.shape})")
    print(f"  ratio PyConTurb / wvbi: {t_pct / t_wvbi:.1f}")


if __name__ == "__main__":
    main()
