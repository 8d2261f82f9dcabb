"""Issue 14 part 4: wvbi's wind generator against PyConTurb 2.7.4 on data/wind/line53.toml, measured
back to back in the same run, as a ratio.

Run (from the repository root, after `pip install pyconturb==2.7.4` and a release build):
    python3 benches/pyconturb_compare.py [--wvbi PATH] [--rounds 3] [--nf-chunk 64] [--config TOML]

Each round runs both generators as whole processes, one after the other (the order alternates
between rounds so that a drifting machine load falls on both): `wvbi wind CONFIG --out OUT.mcap`
(the release binary; default: `release/wvbi` in cargo's target directory, which honours
CARGO_TARGET_DIR) and this script's child mode, `--pyconturb-child OUT.npy`, which imports
PyConTurb, generates the same case and saves the array with `np.save` (the cheapest output it
has). Wall time is taken around each process, CPU time (user + system) from
`resource.getrusage(RUSAGE_CHILDREN)` before and after; both generators also report the time of
their generation alone (wvbi with `--timings`, on stderr; the child around `gen_turb`). The
printed ratios are the medians of the per-round ratios PyConTurb / wvbi.

Threads: wvbi uses its default, a rayon pool of one thread per core (frequencies in parallel)
plus the log writer. PyConTurb is single-threaded Python whose numpy/scipy calls use OpenBLAS; it
runs twice per round: `pyconturb` with OpenBLAS's default (one thread per core) and
`pyconturb-1t` with OPENBLAS_NUM_THREADS=1, which on 2 cores is many times faster (its 159 x 159
factorisations are too small to split, and the threads spin for each other, worst on a loaded
machine). `--skip-default-threads` runs only the faster one.

The case (wvbi's defaults, mirrored here; the script refuses a config that sets [turbulence] or
[coherence]): points along the deck (bridge x), which is across the wind, so PyConTurb's lateral
y = bridge x and its z = the height; U = 30 m/s at every point (the reference height is the
points' height, so PyConTurb's power profile gives exactly u_ref); sigma_u = U I_u with
I_u = 1 / ln(z / z0) (EN 1991-1-4 with c_o = 1, terrain II: z0 = 0.05 m, src/excitation/mean_wind.rs),
sigma_v / sigma_u = 0.75, sigma_w / sigma_u = 0.5; the Kaimal-type spectrum
S(f) = sigma^2 A (L/U) / (1 + 1.5 A f L / U)^(5/3) with L = 100, 25, 10 m and A = 6.8, 9.4, 9.4
(src/excitation/spectrum.rs); Davenport coherence exp(-C f r / U) with the across-wind constants
C = 10, 6.5, 6.5 (src/excitation/coherence.rs), a custom `coh_model` callable in PyConTurb, where
r is the lateral separation (all points at one height).

What differs (none of it changes the work per frequency, except the first item):
- PyConTurb correlates all 3 x 53 = 159 series in one 159 x 159 matrix per frequency (zero
  coherence between components), wvbi factors three 53 x 53 matrices (and skips the leading
  coherences below 1e-20 of each row: an envelope Cholesky).
- PyConTurb rescales each spectrum so that the series' variance is sigma^2 exactly; wvbi keeps
  the band-limited variance sum_m S(f_m) df (reference/wind.md section 5).
- PyConTurb fills the Nyquist bin (a random sign); wvbi leaves it zero.
- Random phases: numpy's MT19937 (seed 1) against wvbi's ChaCha20 stream "wind".
- Output: wvbi writes an MCAP log (uncompressed chunks, its default: u with its mean, 24 MB with
  the messages' headers and the indexes), PyConTurb's array is saved with `np.save`
  (uncompressed, 21 MB).
`--nf-chunk` is PyConTurb's frequencies per coherence chunk: its default 1 is several times slower
(reference/wind.md section 5), 64 is the faster setting used for the comparison.
"""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

Z0_M = {"II": 0.05}  # EN 1991-1-4 Table 4.1 (the only category this script mirrors)
INTENSITY_RATIOS = (1.0, 0.75, 0.5)  # sigma_k / sigma_u, src/excitation/spectrum.rs
LENGTH_SCALES_M = (100.0, 25.0, 10.0)
SPECTRUM_A = (6.8, 9.4, 9.4)
DECAY_ACROSS = (10.0, 6.5, 6.5)  # Davenport, across-wind, src/excitation/coherence.rs


def case(config_path):
    """The line case of a wvbi wind config: (y_m, z_m, speed_mps, dt_s, steps, seed)."""
    with open(config_path, "rb") as f:
        cfg = tomllib.load(f)
    for section in ("turbulence", "coherence"):
        if section in cfg:
            sys.exit(f"{config_path}: [{section}] is set; this script mirrors only the defaults")
    line = cfg["points"]["line"]
    (x0, y0, z0), (dx, dy, dz) = line["start_m"], line["step_m"]
    if dy != 0 or dz != 0:
        sys.exit(f"{config_path}: points.line must run along the deck (step_m = [dx, 0, 0])")
    ref = cfg["mean_wind"]["reference"]
    if ref["height_m"] != z0 or cfg["mean_wind"]["terrain"] not in Z0_M:
        sys.exit(f"{config_path}: expected terrain II with the reference at the points' height")
    y = [x0 + i * dx for i in range(line["count"])]
    return y, z0, ref["speed_mps"], cfg["time"]["dt_s"], cfg["time"]["steps"], cfg["seed"]


def pyconturb_child(config_path, out_path, nf_chunk):
    """Generates the case with PyConTurb, saves it, prints the generation time as JSON."""
    import numpy as np
    from pyconturb import gen_turb, gen_spat_grid

    y, z, speed, dt_s, steps, seed = case(config_path)
    sigma_u = speed / np.log(z / Z0_M["II"])

    def sig_func(spat_df, **kwargs):
        k = spat_df.loc["k"].values.astype(int)
        return sigma_u * np.asarray(INTENSITY_RATIOS)[k]

    def spec_func(f, spat_df, **kwargs):
        k = spat_df.loc["k"].values.astype(int)
        tau = (np.asarray(LENGTH_SCALES_M)[k] / speed).reshape(1, -1)
        a = np.asarray(SPECTRUM_A)[k].reshape(1, -1)
        f = np.reshape(f, (-1, 1))
        return (a * tau / (1.0 + 1.5 * a * f * tau) ** (5.0 / 3.0)) * (sigma_u**2)

    def coh_func(ic, freq, r, **kwargs):
        # PyConTurb factors the f = 0 matrix too (its chunk 0), though its DC magnitude is zero
        # and the bin is never used: there full coherence would be singular, so it gets none.
        return np.where(freq > 0, np.exp(-DECAY_ACROSS[ic] * freq * r / speed), 0.0)

    spat_df = gen_spat_grid(np.asarray(y), np.asarray([z]))
    t0 = time.perf_counter()
    turb = gen_turb(spat_df, T=dt_s * steps, nt=steps, coh_model=coh_func, sig_func=sig_func,
                    spec_func=spec_func, u_ref=speed, z_ref=z, seed=seed, nf_chunk=nf_chunk)
    generation_s = time.perf_counter() - t0
    np.save(out_path, turb.values)
    try:
        from threadpoolctl import threadpool_info
        threads = sum(p["num_threads"] for p in threadpool_info())
    except ImportError:
        threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    print(json.dumps({"generation_s": generation_s, "blas_threads": threads,
                      "shape": list(turb.shape)}))


def default_wvbi():
    meta = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"],
                          check=True, capture_output=True, text=True).stdout
    return os.path.join(json.loads(meta)["target_directory"], "release", "wvbi")


def timed(cmd, env):
    """Runs `cmd` with `env`; returns (wall_s, cpu_s, stdout, stderr)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, done.stdout, done.stderr


def wvbi_generation_s(stderr):
    """The generation time wvbi prints with --timings (`timings: generation X s, ...`)."""
    for line in stderr.splitlines():
        if line.startswith("timings: generation "):
            return float(line.split()[2])
    return float("nan")


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--wvbi", help="the wvbi binary (default: cargo's target dir release/wvbi)")
    p.add_argument("--config", default="data/wind/line53.toml")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--nf-chunk", type=int, default=64)
    p.add_argument("--skip-default-threads", action="store_true",
                   help="run PyConTurb with one BLAS thread only (its default is much slower)")
    p.add_argument("--pyconturb-child", metavar="OUT_NPY", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.pyconturb_child:
        return pyconturb_child(args.config, args.pyconturb_child, args.nf_chunk)
    wvbi = args.wvbi or default_wvbi()
    tmp = tempfile.mkdtemp()
    child = [sys.executable, os.path.abspath(__file__), "--config", args.config,
             "--nf-chunk", str(args.nf_chunk),
             "--pyconturb-child", os.path.join(tmp, "pyconturb.npy")]
    one_thread = {**os.environ, **{v: "1" for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS",
                                                    "MKL_NUM_THREADS")}}
    runs = {
        "wvbi": ([wvbi, "wind", args.config, "--out", os.path.join(tmp, "wvbi.mcap"),
                  "--timings"], dict(os.environ)),
        "pyconturb": (child, dict(os.environ)),
        "pyconturb-1t": (child, one_thread),
    }
    if args.skip_default_threads:
        del runs["pyconturb"]
    print(f"{args.config}: wvbi = {wvbi} (rayon: one thread per core, {os.cpu_count()} cores); "
          f"PyConTurb nf_chunk = {args.nf_chunk}, BLAS threads: default (pyconturb) and 1 "
          f"(pyconturb-1t); load average {os.getloadavg()[0]:.2f}")
    print(f"{'round':>5} {'tool':>13} {'wall s':>8} {'cpu s':>8} {'gen s':>8} {'blas':>6}")
    ratios = {(peer, key): [] for peer in runs if peer != "wvbi"
              for key in ("wall", "cpu", "generation")}
    for r in range(args.rounds):
        order = list(runs) if r % 2 == 0 else list(reversed(runs))
        got = {}
        for tool in order:
            wall, cpu, out, err = timed(*runs[tool])
            if tool == "wvbi":
                gen, blas = wvbi_generation_s(err), "-"
            else:
                report = json.loads(out.strip().splitlines()[-1])
                gen, blas = report["generation_s"], report["blas_threads"]
            got[tool] = (wall, cpu, gen)
            print(f"{r + 1:5} {tool:>13} {wall:8.3f} {cpu:8.3f} {gen:8.3f} {blas!s:>6}",
                  flush=True)
        for peer, key in ratios:
            i = ("wall", "cpu", "generation").index(key)
            ratios[peer, key].append(got[peer][i] / got["wvbi"][i])
    print(f"load average now {os.getloadavg()[0]:.2f}")
    for (peer, key), values in ratios.items():
        shown = " ".join(f"{v:.1f}" for v in values)
        print(f"ratio {peer} / wvbi, {key}: median {statistics.median(values):.1f}x "
              f"(rounds: {shown})")


if __name__ == "__main__":
    main()
