"""sesp against LAMMPS on the same packing: the same start dispersion, compressed until
the jamming onset (P / k > 1e-7 at rest), by ``sesp.pack`` (FIRE, the default; L-BFGS;
and for disks overdamped, the relaxation LAMMPS runs) and by the script ``sesp.lammps``
writes (rigid disc chains, viscous damping, bisection by decompression). Both single-threaded, in
the same run. Prints one row per case and seed: onset φ and seconds of each, and the
time ratio LAMMPS / sesp. With ``--budget S`` LAMMPS is stopped after S seconds; the
row then gives the states it had relaxed and the ratio as a lower bound (≥).

    RAYON_NUM_THREADS=1 python scripts/bench_lammps.py [--quick] [--out table.parquet]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import tempfile
import time

import polars as pl

import sesp
from sesp import lammps

CASES = {
    "disks N=64": ([sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [32, 32]),
    "disks N=256": ([sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [128, 128]),
    "semicircles N=32": ([sesp.Shape.sesp(2.0, math.pi, 0.2)], [32]),
    # the reference: 500 arcs, LAMMPS with relaxations cut short (--max-steps)
    "semicircles N=500": ([sesp.Shape.sesp(2.0, math.pi, 0.2)], [500]),
}
PROTOCOL = {"phi_step": 0.02, "precision": 1e-3, "onset_pressure": 1e-7}


def one(name: str, shapes, counts, seed: int, spacing: float, max_steps: int, budget) -> dict:
    row: dict = {"case": name, "seed": seed, "spacing": spacing, "max_steps": max_steps}
    # overdamped relaxation of semicircles costs 40-65x FIRE (docs/accuracy_packing.md): disks only
    for relaxer in ("fire", "lbfgs", "overdamped") if len(shapes) > 1 else ("fire", "lbfgs"):
        t = time.perf_counter()
        # to the onset, LAMMPS's end state: nothing past it is simulated
        run = sesp.pack(
            shapes,
            counts,
            seed=seed,
            rigidity=False,
            relaxer=relaxer,
            progress=False,
            until="onset",
            **PROTOCOL,
        )
        row[f"sesp_{relaxer}_s"] = time.perf_counter() - t
        row[f"sesp_{relaxer}_onset"] = run.onset
    with tempfile.TemporaryDirectory() as d:
        meta = lammps.write_lammps(d, run.frames["start"], spacing, max_steps=max_steps, **PROTOCOL)
        got = lammps.run(d, budget=budget)
    cap = meta["protocol"]["max_steps"]
    done = got.table.filter(pl.col("steps") < cap) if len(got.table) else got.table
    row |= {
        "lammps_s": got.seconds,
        "lammps_onset": got.onset,
        "lammps_stopped": got.stopped,
        "lammps_states": len(got.table),
        "lammps_unrested": len(got.table) - len(done),
        # the densest state LAMMPS relaxed to rest (before its budget ran out)
        "lammps_phi_rested": float(done["phi"].max()) if len(done) else math.nan,
        "atoms": meta["atoms"],
        "chain_area_error": meta["area_error"][0],
    }
    row["ratio_fire"] = row["lammps_s"] / row["sesp_fire_s"]
    row["ratio_lbfgs"] = row["lammps_s"] / row["sesp_lbfgs_s"]
    row["ratio_overdamped"] = row["lammps_s"] / row.get("sesp_overdamped_s", math.nan)
    return row


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one seed, no N=256")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--seed", type=int, action="append", help="only these seeds (repeatable)")
    ap.add_argument("--case", action="append", help="only these cases (default: all but N=500)")
    ap.add_argument("--spacing", type=float, action="append", help="disc spacings of chains")
    ap.add_argument(
        "--max-steps", type=int, default=200_000, help="LAMMPS relaxation steps at most"
    )
    ap.add_argument(
        "--budget", type=float, default=None, help="stop LAMMPS after this many seconds"
    )
    ap.add_argument("--out", default=None, help="Parquet file for the rows")
    a = ap.parse_args()
    print(
        f"# {platform.node()}, sesp {sesp.__version__}, threads {sesp.num_threads()}, "
        f"RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS')}"
    )
    rows = []
    for name, (shapes, counts) in CASES.items():
        if a.case and name not in a.case or not a.case and "500" in name:
            continue
        if a.quick and "256" in name:
            continue
        for seed in a.seed or range(1 if a.quick else a.seeds):
            spacings = (a.spacing or [0.5, 0.25]) if "semi" in name else [0.5]
            for spacing in spacings:
                r = one(name, shapes, counts, seed, spacing, a.max_steps, a.budget)
                rows.append(r)
                od = r.get("sesp_overdamped_onset", math.nan)
                print(
                    f"{name:18s} seed {seed} spacing {spacing}: onset sesp"
                    f" {r['sesp_fire_onset']:.4f} (L-BFGS {r['sesp_lbfgs_onset']:.4f},"
                    f" overdamped {od:.4f}) LAMMPS {r['lammps_onset']:.4f};"
                    f" seconds sesp {r['sesp_fire_s']:.2f} / {r['sesp_lbfgs_s']:.2f}"
                    f" / {r.get('sesp_overdamped_s', math.nan):.2f}, LAMMPS {r['lammps_s']:.2f}"
                    f" ({r['lammps_unrested']} of {r['lammps_states']} states cut at max_steps"
                    + (
                        f", stopped at the budget, densest state at rest"
                        f" φ = {r['lammps_phi_rested']:.4f}"
                        if r["lammps_stopped"]
                        else ""
                    )
                    + f"); LAMMPS / sesp {'≥' if r['lammps_stopped'] else '='}"
                    f" {r['ratio_fire']:.1f} (FIRE), {r['ratio_lbfgs']:.1f} (L-BFGS),"
                    f" {r['ratio_overdamped']:.1f} (overdamped)",
                    flush=True,
                )
    if a.out:
        pl.DataFrame(rows).write_parquet(a.out)


if __name__ == "__main__":
    main()
