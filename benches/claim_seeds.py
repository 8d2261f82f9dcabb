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

On the ladder (pipelines/ladder.toml, a `replication_ladder` table in each folder) it also
prints every rung x claim at each seed, and each rung's shift of a claim from the rung before it,
paired by seed (the rungs of one seed share its wind and road realisation): a rung has moved a
claim when its shift has one sign at every seed (by chance, with a symmetric effect of the seed
alone, at 2 of 2^n sign patterns: 1 in 16 for five seeds), and by how much against the spread of
the claim's value over the seeds on the rung before.

    python3 benches/claim_seeds.py pipelines/ladder.toml --seeds 0 1 2 3 4 --out /tmp/ladder_seeds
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
    ladders = [out / f"{pathlib.Path(a.pipeline).stem}_seed{s}/tables/replication_ladder.parquet" for s in a.seeds]
    if all(t.exists() for t in ladders):
        ladder_spread([pq.read_table(t).to_pylist() for t in ladders], a.seeds)
    return 0


def finite(v) -> bool:
    return v is not None and v == v


def ladder_spread(per_seed: list[list[dict]], seeds: list[int]) -> None:
    """Every rung x claim over the seeds, and each rung's shift from the rung before it, paired
    by seed: of one sign at every seed where both are measured, or not."""
    cells: dict[tuple, dict] = {}
    for rows in per_seed:
        for r in rows:
            c = cells.setdefault((r["rung_index"], r["claim_id"]), {"rung": r["rung"], "values": [], "flags": []})
            c["values"].append(r["value"])
            c["flags"].append(r["reproduced"])
    n = len(seeds)
    print(f"\nladder, seeds {seeds}: rung, claim, reproduced, value at each seed; shift from the rung before, paired by seed")
    for (i, claim), c in sorted(cells.items()):
        each = " ".join(f"{v:.3g}" if finite(v) else "-" for v in c["values"])
        yes = sum(1 for f in c["flags"] if f)
        line = f"{i} {c['rung']:<30} {claim:<44} {yes} of {n}  {each}"
        before = cells.get((i - 1, claim))
        if before is not None:
            shifts = [v - b for v, b in zip(c["values"], before["values"]) if finite(v) and finite(b)]
            if shifts:
                lo, hi = min(shifts), max(shifts)
                moved = "one sign at every seed" if (lo > 0 or hi < 0) else "its sign varies by seed"
                line += f"  | shift {lo:+.3g} .. {hi:+.3g} ({moved})"
        print(line)
    rungs = sorted({i for i, _ in cells})
    for i in rungs:
        per = [sum(1 for (j, _), c in cells.items() if j == i and c["flags"][k]) for k in range(n)]
        name = next(c["rung"] for (j, _), c in cells.items() if j == i)
        print(f"rung {i} {name}: reproduced per seed " + ", ".join(map(str, per)))


if __name__ == "__main__":
    sys.exit(main())
