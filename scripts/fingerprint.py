"""Fingerprint of sesp's results: a hash of every table of a fixed set of small runs.

A refactoring must not change results. This runs pairwise Monte Carlo, a dispersion,
disk and arc packings (frictionless and frictional), a rigidity analysis and a
one-shape quick study, and prints one SHA-256 per table (columns holding seconds or
wall time left out, since they differ from run to run) and one over all of them.
Run it before and after a change and compare the lines:

    python scripts/fingerprint.py > before.txt
    ... change ...
    python scripts/fingerprint.py | diff before.txt -

Results are thread-count independent by design; run with the same sesp settings
(the defaults) on both sides. Takes about a minute.
"""

from __future__ import annotations

import hashlib
import math
import sys
import tempfile

import numpy as np
import polars as pl

import sesp

#: columns whose values are timings, not results
TIMING = ("seconds", "time", "elapsed")


def table_hash(df: pl.DataFrame) -> str:
    """SHA-256 over the column names, dtypes and values (timing columns left out)."""
    h = hashlib.sha256()
    for name in df.columns:
        if any(t in name for t in TIMING):
            continue
        col = df[name]
        h.update(f"{name}:{col.dtype}\n".encode())
        if col.dtype.is_numeric() or col.dtype == pl.Boolean:
            h.update(np.ascontiguousarray(col.to_numpy()).tobytes())
        else:
            h.update("\x00".join(map(repr, col.to_list())).encode())
    return h.hexdigest()


def array_hash(*arrays: np.ndarray) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def runs() -> dict[str, str]:
    out: dict[str, str] = {}
    arc = sesp.Shape.sesp(2, math.pi, 0.2)
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]

    pair = sesp.pairwise(arc, 20_000, seed=3, progress=False)
    out["pairwise.excluded_area"] = array_hash(np.array([pair.excluded_area]))
    out["pairwise.by_orientation"] = table_hash(pair.excluded_area_by_orientation())
    out["pairwise.by_radius"] = table_hash(pair.allowed_fraction_by_radius())

    conf = sesp.disperse(arc, 12.0, max_failures=2_000, seed=4, progress=False)
    out["disperse.poses"] = array_hash(conf.poses, conf.species)

    for label, shapes, counts, kw in (
        ("pack.disks", disks, [12, 12], {}),
        ("pack.arcs", arc, 16, {}),
        ("pack.disks_friction", disks, [10, 10], {"friction": 0.5}),
    ):
        run = sesp.pack(shapes, counts, seed=5, progress=False, **kw)
        out[f"{label}.table"] = table_hash(run.table)
        out[f"{label}.transitions"] = array_hash(np.array([run.onset, run.rlp, run.rcp]))
        for frame in sorted(run.contacts):
            out[f"{label}.contacts[{frame}]"] = table_hash(run.contacts[frame])
        if label == "pack.disks":
            frame = "rlp" if "rlp" in run.frames else "last"
            r = sesp.rigidity.analyse(run.frames[frame], run.contacts[frame])
            out["rigidity.rattlers"] = array_hash(np.asarray(r.rattler))
            out["rigidity.largest"] = array_hash(np.array([r.largest_cluster_fraction()]))

    grid = {"n": (2.0,), "psi": (math.pi,)}
    with tempfile.TemporaryDirectory() as d:
        tables = sesp.study(d, quick=True, grid=grid, progress=False)["tables"]
        for name in sorted(tables):
            out[f"study.{name}"] = table_hash(tables[name])
    return out


def main() -> int:
    hashes = runs()
    total = hashlib.sha256()
    for key in sorted(hashes):
        print(f"{key} {hashes[key]}")
        total.update(f"{key} {hashes[key]}\n".encode())
    print(f"all {total.hexdigest()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
