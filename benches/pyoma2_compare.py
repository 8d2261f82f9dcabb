"""Issue 27 part 5: wvbi's operational modal analysis against pyOMA-2 (1.4.3) on the same records,
side by side, with the wall-time ratio.

Run (from the repository root, after a release build and `pip install pyOMA-2==1.4.3`):
    python3 benches/pyoma2_compare.py [--wvbi PATH] [--seeds 27 1 2] [--seconds 1200]

The records: the chain of tests/chain_oracle/mod.rs (5 masses of 1000 kg, springs giving
f_1 = 1 Hz, fixed-free, Rayleigh damping 2 % on modes 1 and 5, closed-form modes), its response
to a white force on every mass simulated exactly (zero-order hold per mode, the formulas of the
Rust oracle), 20 Hz, 2 % sensor noise, numpy's PCG64 seeded per record. Each record is written
once as an MCAP log (JSON, topic /deck/accel, fields a1..a5) with a channel map; then:
- wvbi: `wvbi identify LOG --map MAP --out DIR --min-frequency-hz 0.8 --max-frequency-hz 9
  --block-rows 32 --max-order 60` as a whole process (reading the log, SSI-COV, diagram,
  automatic selection, FDD, writing both tables), wall time around the process;
- pyoma2, in this process on the same array: SingleSetup, SSI(method="cov", br=32, ordmax=60,
  step=2), FDD(nxseg=2048, method_SD="per", pov=0.5), run_all, the automatic "Reynders"
  clustering (freqlim 0.8-9 Hz), and mpe at the exact frequencies (an operator picking the
  columns of the diagram) for SSI and FDD; wall time around those calls (the array is already
  in memory: reading the log is not counted for pyoma2).
Printed per record: the exact modes, wvbi's (frequency, its spread, damping, MAC with the exact
shape), pyoma2's picked and clustered ones (nan: no cluster within 5 %), and the ratio
pyoma2 / wvbi of the wall times.

Measured 2026-12-23 (this 2-core machine shared with two builds, load average 6; both tools under
the same nice 19; seeds 27, 1, 2): wvbi found all five modes in every record, 0.13-0.20 s per
whole process; pyoma2 6.1-9.1 s; ratio median 44.7x (36.9-45.9x). wvbi and pyoma2's picked SSI
agree within 0.2 % in frequency and 0.001 in damping ratio (the same algorithm and block rows);
both within 0.5 % of the exact frequencies, MAC >= 0.999. pyoma2's automatic "Reynders"
clustering missed mode 1 in all three records (oma.md section 3 saw it miss modes too).
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

MASSES = 5
MASS_KG = 1000.0
RATE_HZ = 20.0


def chain():
    n = MASSES
    s1 = math.sin(math.pi / (2 * (2 * n + 1)))
    k = MASS_KG * (2 * math.pi / (2 * s1)) ** 2
    omegas, shapes = [], []
    for j in range(1, n + 1):
        a = (2 * j - 1) * math.pi / (2 * n + 1)
        omegas.append(2 * math.sqrt(k / MASS_KG) * math.sin(a / 2))
        phi = np.array([math.sin(i * a) for i in range(1, n + 1)])
        shapes.append(phi / math.sqrt(MASS_KG * phi @ phi))
    b = 2 * 0.02 / (omegas[0] + omegas[-1])
    a_r = b * omegas[0] * omegas[-1]
    zetas = [a_r / (2 * w) + b * w / 2 for w in omegas]
    return np.array(omegas), np.array(zetas), np.array(shapes)


def simulate(omegas, zetas, shapes, seconds, noise, seed):
    """Exact ZOH response, accelerations at the masses (n_samples, MASSES)."""
    rng = np.random.default_rng(seed)
    h = 1.0 / RATE_HZ
    steps = int(seconds * RATE_HZ)
    force = 1000.0 * rng.standard_normal((steps, MASSES))
    modal = force @ shapes.T  # (steps, modes)
    acc = np.zeros((steps, MASSES))
    for j, (w, z) in enumerate(zip(omegas, zetas)):
        sig, wd = z * w, w * math.sqrt(1 - z * z)
        s, c, e = math.sin(wd * h), math.cos(wd * h), math.exp(-sig * h)
        ad = np.array([[e * (c + sig / wd * s), e * s / wd], [-e * w * w / wd * s, e * (c - sig / wd * s)]])
        bd = np.array([-2 * z / w * ad[0, 1] - (ad[1, 1] - 1) / (w * w), ad[0, 1]])
        x = np.zeros(2)
        qdd = np.empty(steps)
        u = modal[:, j]
        for k in range(steps):
            qdd[k] = u[k] - 2 * z * w * x[1] - w * w * x[0]
            x = ad @ x + bd * u[k]
        acc += np.outer(qdd, shapes[j])
    rms = np.sqrt((acc ** 2).mean(axis=0))
    return acc + noise * rms * rng.standard_normal(acc.shape)


def write_log(path, data):
    from mcap.writer import Writer

    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        ch = w.register_channel(topic="/deck/accel", message_encoding="json", schema_id=0)
        for k, row in enumerate(data):
            t = 1_766_000_000_000_000_000 + round(k * 1e9 / RATE_HZ)
            body = json.dumps({f"a{i + 1}": float(v) for i, v in enumerate(row)})
            w.add_message(channel_id=ch, log_time=t, publish_time=t, data=body.encode(), sequence=k)
        w.finish()


MAP = "".join(
    f'[[signal]]\ntopic = "/deck/accel"\nfield = "a{i}"\nlocation = "mass_{i}"\nkind = "deck"\n'
    f'axis = "vertical"\nunit = "m/s2"\n\n'
    for i in range(1, MASSES + 1)
)


def mac(a, b):
    a, b = np.asarray(a, complex), np.asarray(b, complex)
    return abs(np.vdot(a, b)) ** 2 / (np.vdot(a, a).real * np.vdot(b, b).real)


def run_wvbi(wvbi, log, map_path, out):
    t0 = time.perf_counter()
    subprocess.run(
        [wvbi, "identify", log, "--map", map_path, "--out", out, "--min-frequency-hz", "0.8",
         "--max-frequency-hz", "9", "--block-rows", "32", "--max-order", "60"],
        check=True, capture_output=True,
    )
    seconds = time.perf_counter() - t0
    import pyarrow.parquet as pq

    t = pq.read_table(os.path.join(out, "tables", "identified_modes.parquet")).to_pylist()
    modes = {}
    for r in t:
        m = modes.setdefault(r["mode"], {"f": r["frequency_hz"], "f_sd": r["frequency_sd_hz"],
                                         "z": r["damping_ratio"], "z_sd": r["damping_ratio_sd"], "shape": []})
        m["shape"].append(complex(r["shape"], r["shape_imag"]))
    return [modes[k] for k in sorted(modes)], seconds


def run_pyoma2(data, exact_hz):
    from pyoma2.algorithms import FDD, SSI
    from pyoma2.algorithms.data.run_params import Clustering
    from pyoma2.setup.single import SingleSetup

    t0 = time.perf_counter()
    ss = SingleSetup(data, fs=RATE_HZ)
    ssi = SSI(name="cov", method="cov", br=32, ordmax=60, step=2)
    fdd = FDD(name="fdd", nxseg=2048, method_SD="per", pov=0.5)
    ss.add_algorithms(ssi, fdd)
    ss.run_all()
    ssi.add_clustering(Clustering(name="rey", quick="Reynders", freqlim=(0.8, 9.0)))
    ssi.run_all_clustering()
    ss.mpe("cov", sel_freq=list(exact_hz), order_in="find_min")
    ss.mpe("fdd", sel_freq=list(exact_hz), DF=0.1)
    seconds = time.perf_counter() - t0
    clustered = ssi.result.clustering_results["rey"]
    return {
        "f": np.asarray(ssi.result.Fn), "z": np.asarray(ssi.result.Xi), "phi": np.asarray(ssi.result.Phi),
        "auto_f": np.sort(np.asarray(clustered.Fn)), "fdd_f": np.asarray(fdd.result.Fn),
    }, seconds


def nearest(values, f):
    """The value nearest f, NaN when none lies within 5 % (the mode was not found)."""
    values = np.asarray(values)
    if not len(values):
        return float("nan")
    v = values[np.argmin(abs(values - f))]
    return v if abs(v - f) <= 0.05 * f else float("nan")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    target = os.environ.get("CARGO_TARGET_DIR", "target")
    ap.add_argument("--wvbi", default=os.path.join(target, "release", "wvbi"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[27, 1, 2])
    ap.add_argument("--seconds", type=float, default=1200.0)
    args = ap.parse_args()
    omegas, zetas, shapes = chain()
    exact_hz = omegas / (2 * math.pi)
    ratios = []
    for seed in args.seeds:
        data = simulate(omegas, zetas, shapes, args.seconds, 0.02, seed)
        with tempfile.TemporaryDirectory() as d:
            log, map_path = os.path.join(d, "chain.mcap"), os.path.join(d, "map.toml")
            write_log(log, data)
            with open(map_path, "w") as f:
                f.write(MAP)
            ours, t_ours = run_wvbi(args.wvbi, log, map_path, os.path.join(d, "out"))
        theirs, t_theirs = run_pyoma2(data, exact_hz)
        ratios.append(t_theirs / t_ours)
        print(f"\nseed {seed}: {args.seconds:.0f} s at {RATE_HZ:.0f} Hz, {MASSES} channels, 2 % noise; "
              f"wvbi {len(ours)} modes in {t_ours:.2f} s (whole process), pyoma2 {t_theirs:.2f} s; "
              f"ratio {t_theirs / t_ours:.1f}x")
        print("mode  f_exact  f_wvbi (sd)       f_pyoma2  f_pyoma2_auto  f_fdd_pyoma2 | zeta_exact  "
              "zeta_wvbi (sd)    zeta_pyoma2 | MAC_wvbi  MAC_pyoma2")
        for j, f in enumerate(exact_hz):
            m = min(ours, key=lambda m: abs(m["f"] - f)) if ours else None
            print(f"{j + 1:>4}  {f:7.4f}  "
                  + (f"{m['f']:7.4f} ({m['f_sd']:.4f})" if m else "   -   " + " " * 9)
                  + f"  {theirs['f'][j]:8.4f}  {nearest(theirs['auto_f'], f):13.4f}  {theirs['fdd_f'][j]:12.4f}"
                  + f" | {zetas[j]:10.4f}  "
                  + (f"{m['z']:.4f} ({m['z_sd']:.4f})" if m else " " * 15)
                  + f"   {theirs['z'][j]:11.4f} | "
                  + (f"{mac(m['shape'], shapes[j]):8.5f}" if m else "    -   ")
                  + f"  {mac(theirs['phi'][:, j], shapes[j]):10.5f}")
    print(f"\nwall time pyoma2 / wvbi: median {np.median(ratios):.1f}x over {len(ratios)} records "
          f"(goal of issue 27: at least 20x)")


if __name__ == "__main__":
    sys.exit(main())
