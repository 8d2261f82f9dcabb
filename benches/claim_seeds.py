#!/usr/bin/env python3
"""How far one wind and road realisation decides a claim (issue 25): a shipped pipeline run at
several seeds (`--set sweep.seed=[k]`, each a whole other realisation of the grid, like the
paper's one), and per claim of its `paper_comparison` the measure at each seed and how many
seeds reproduce it. A ladder rung or an input that moves a claim by less than this spread has
not been shown to move it. Not a timing; each run's wall time is printed.

    cargo build --release
    python3 benches/claim_seeds.py pipelines/paper.toml --seeds 0 1 2 3 4 --out /tmp/claim_seeds
    python3 benches/claim_seeds.py pipelines/engineering.toml --seeds 0 1 2 3 4

Existing run folders under --out are reused (a finished folder is not run again).
"""
import argparse, pathlib, subprocess, sys, time

import pyarrow.parquet as pq

ROOT = pathlib.Path(__file__).resolve().parent.parent


def run(wvbi: str, pipeline: str, seed: int, out: pathlib.Path) -> pathlib.Path:
    folder = out / f"{pathlib.Path(pipeline).stem}_seed{seed}"
    table = folder / "tables/paper_comparison.parquet"
    if table.exists():
        return table
    start = time.monotonic()
    cmd = [wvbi, "run", pipeline, "--out", str(folder), "--set", f"sweep.seed=[{seed}]"]
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{done.stderr}")
    print(f"seed {seed}: {time.monotonic() - start:.1f} s wall", file=sys.stderr)
    return table


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("pipeline")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--out", default="/tmp/claim_seeds")
    ap.add_argument("--wvbi", default=str(ROOT / "target/release/wvbi"))
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    rows: dict[str, dict] = {}
    for seed in a.seeds:
        for r in pq.read_table(run(a.wvbi, a.pipeline, seed, out)).to_pylist():
            c = rows.setdefault(r["claim_id"], {"tolerance": r["tolerance"], "paper": r["paper_value"], "values": [], "flags": []})
            c["values"].append(r["wvbi_value"])
            c["flags"].append(bool(r["reproduced"]))
    n = len(a.seeds)
    print(f"{a.pipeline}, seeds {a.seeds}")
    print(f"{'claim':<48} {'tolerance':<22} {'reproduced':>10}  measure at each seed (min .. max)")
    for claim, c in rows.items():
        vals = [v for v in c["values"] if v is not None and v == v]
        span = f"{min(vals):.3g} .. {max(vals):.3g}" if vals else "-"
        each = " ".join("-" if v is None or v != v else f"{v:.3g}" for v in c["values"])
        print(f"{claim:<48} {c['tolerance']:<22} {sum(c['flags']):>5} of {n}  {each}  ({span})")
    totals = [sum(c["flags"][i] for c in rows.values()) for i in range(n)]
    print("claims reproduced per seed: " + ", ".join(f"seed {s} {t} of {len(rows)}" for s, t in zip(a.seeds, totals)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
