"""Packings by quasi-static compression: jamming of bidisperse disks, API, determinism."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

import sesp

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]  # 1 : 1.4


@pytest.mark.slow
def test_bidisperse_disks_jam_at_084_with_z_4():
    """Frictionless bidisperse disks (1:1.4, 50:50, N = 256) jam at φ_J ≈ 0.84 with an
    isostatic contact network, z → 4 without rattlers (O'Hern et al. 2003)."""
    run = sesp.pack(DISKS, [128, 128], seed=0, progress=False)
    assert abs(run.rlp - 0.84) < 0.01, run.rlp
    assert abs(run._z_at(run.rlp) - 4.0) < 0.2
    assert run.rcp > run.rlp
    assert run.table["converged"].all()


def test_small_disk_packing_and_table():
    run = sesp.pack(DISKS, [16, 16], seed=1, progress=False)
    t = run.table
    assert {"phi", "z", "z_nonrattler", "pressure", "max_overlap", "steps"} <= set(t.columns)
    assert t["phi"].is_sorted() and t["phi"][0] == pytest.approx(0.1)
    assert 0.75 < run.rlp < 0.9 and 3.5 < run._z_at(run.rlp) < 4.5
    below = t.filter(t["phi"] < run.rlp)
    assert (below["pressure"] / 1.0 <= 1e-7).all()  # unjammed states carry no load
    assert set(run.frames) >= {"start", "rlp", "rcp", "last"}
    f = run.frames["rlp"]
    assert f.packing_fraction == pytest.approx(run.rlp, rel=1e-9)
    assert len(run.contacts["rlp"]) > 0
    assert run.table.filter(t["phi"] <= run.rcp)["max_overlap"].max() <= 0.05


DETERMINISM = """
import sesp
run = sesp.pack([sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [12, 12], seed=3,
                progress=False, phi_max=0.6)
t = run.table.drop("seconds")
print(sesp.num_threads(), t.hash_rows().sum(), repr(run.frames["last"].poses.sum()))
"""


def test_same_run_on_one_and_two_threads():
    out = []
    for n in ("1", "2"):
        res = subprocess.run(
            [sys.executable, "-c", DETERMINISM],
            capture_output=True,
            text=True,
            check=True,
            env=dict(os.environ, RAYON_NUM_THREADS=n),
        )
        out.append(res.stdout.split())
    assert [o[0] for o in out] == ["1", "2"] and out[0][1:] == out[1][1:]


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"phi_start": 0.7}, "phi_start"),
        ({"stiffness": 0}, "stiffness"),
        ({"stiffness": -1}, "stiffness"),
        ({"relaxer": "verlet"}, "relaxer"),
        ({"counts": [3]}, "counts"),
        ({"phi_step": 0}, "phi_step"),
        ({"tolerance": float("nan")}, "tolerance"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"shapes": DISKS, "counts": [8, 8], "progress": False}
    args.update(kwargs)
    with pytest.raises(sesp.ParameterError, match=name):
        sesp.pack(**args)


def test_write_parquet(tmp_path):
    import json

    import polars as pl

    run = sesp.pack(DISKS, [8, 8], seed=2, progress=False, phi_max=0.5)
    path = run.write_parquet(tmp_path / "pack.parquet")
    meta = json.loads(pl.read_parquet_metadata(path)["sesp"])
    assert meta["kind"] == "packing" and meta["parameters"]["seed"] == 2
    assert np.allclose(meta["frames"]["last"]["poses"], run.frames["last"].poses)
    assert pl.read_parquet(path).equals(run.table)


def test_cli_pack(tmp_path):
    out = tmp_path / "pack.parquet"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "sesp",
            "pack",
            "--disks",
            "--count",
            "24",
            "--quiet",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert res.stdout.startswith("RLP (pressure onset)") and out.stat().st_size > 1000


def test_jammed_disks_have_a_spanning_rigid_cluster():
    """At the jamming onset the non-rattlers form a rigid cluster that wraps the box
    both ways ((2, 3) game on the centres), with z_nr near the isostatic 4."""
    run = sesp.pack(DISKS, [32, 32], seed=0, progress=False)
    r = run.rigidity("rlp")
    assert r.spans == (True, True)
    assert r.largest_cluster_fraction() > 0.8
    assert r.rattler.sum() == round(
        run.table.filter(run.table["phi"] == run.rlp)["rattler_fraction"][0] * 64
    )
    last = run.rigidity("last")
    assert last.spans == (True, True)
