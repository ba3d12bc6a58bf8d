"""The rigidity-matrix method (`analyse(..., method="matrix")`) against known answers:
it agrees with the pebble game where geometry is generic, and finds the motion a count
misses where every contact normal passes through one point."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest

import sesp
from sesp.rigidity import MatrixResult, analyse

# a three-quarter circle: normals through its centre, but not round (a closed ring is
# a disk to both methods)
ARC = sesp.Shape.sesp(2, math.pi / 2, thickness=0.2)


def table(rows):
    """Contacts (i, j, point, normal) between bodies at `pos` into a contact table."""
    return pl.DataFrame(
        rows, schema=["i", "j", "x", "y", "nx", "ny", "bx", "by"], orient="row"
    ).with_columns(pl.col("i").cast(pl.Int64), pl.col("j").cast(pl.Int64))


def test_normals_through_one_point_leave_a_rotation_the_count_misses():
    """Two bodies touching at 4 points: the (3, 3) count calls them one rigid cluster.
    If all four normals pass through body 0's centre (contacts on a circular arc, pushed
    radially), body 1 can still turn about that centre: the matrix finds rank 2 (only
    the relative translation is blocked), 4 zero modes, no cluster. With the normals
    turned off the radial direction the matrix agrees with the count (rank 3)."""
    conf = sesp.Configuration([[5.0, 5.0, 0.0], [5.0, 7.3, 0.0]], ARC, 20.0)
    c0 = np.array([5.0, 5.0])
    b = (0.0, 2.3)
    angles = np.deg2rad([60, 80, 100, 120])
    radial = [
        (0, 1, *(c0 + 1.15 * np.array([math.cos(a), math.sin(a)])), math.cos(a), math.sin(a), *b)
        for a in angles
    ]
    peb = analyse(conf, table(radial))
    mat = analyse(conf, table(radial), method="matrix")
    assert isinstance(mat.game, MatrixResult)
    assert (peb.game.floppy_modes, peb.game.n_clusters) == (3, 1)
    assert (mat.game.rank, mat.game.floppy_modes, mat.game.n_clusters) == (2, 4, 0)
    assert mat.game.gap[0] < 1e-12 < 1e-3 < mat.game.gap[1]  # a clear rank
    assert mat.game.motion_gap[0] == 0.0 and mat.game.motion_gap[1] > 1e-2
    skew = [
        (0, 1, x, y, math.cos(a + 0.3 * k), math.sin(a + 0.3 * k), *b)
        for k, (a, (_, _, x, y, _, _, _, _)) in enumerate(zip(angles, radial, strict=True))
    ]
    mat = analyse(conf, table(skew), method="matrix")
    assert (mat.game.rank, mat.game.floppy_modes, mat.game.n_clusters) == (3, 3, 1)


def test_jammed_disks_agree_with_the_pebble_game(tmp_path):
    """Frictionless disks are generic enough: at RCP of 32 bidisperse disks both methods
    find the same largest cluster spanning the box, and the matrix has one zero mode
    fewer (the torus has 2 trivial motions, the count 3)."""
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    run = sesp.pack(disks, [16, 16], seed=1, progress=False)
    p = run.rigidity("rcp")
    m = run.rigidity("rcp", method="matrix")
    assert p.spans == m.spans and any(m.spans)
    assert m.game.floppy_modes == p.game.floppy_modes - 1
    assert m.largest_cluster_fraction() == pytest.approx(p.largest_cluster_fraction())
    assert np.array_equal(m.rattler, p.rattler)
    assert m.game.gap[1] > 1e-4 and m.game.gap[0] < 1e-12
    assert m.game.motion_gap[0] < 1e-10 and m.game.motion_gap[1] > 1e-3
    # the clusters as a figure: one patch colour per body (and per periodic image)
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import to_rgba

    ax = sesp.plot.rigid_clusters(run.frames["rcp"], m)
    ax.figure.savefig(tmp_path / "clusters.png")
    faces = {tuple(c) for c in ax.collections[0].get_facecolors()}
    assert to_rgba("tab:red") in faces and "matrix" in ax.get_title()
    with pytest.raises(sesp.errors.ParameterError, match="one per particle"):
        run.frames["rcp"].plot(color_by=["red"])


def test_matrix_method_checks_its_input():
    conf = sesp.Configuration([[5.0, 5.0, 0.0], [5.0, 7.3, 0.0]], ARC, 20.0)
    contacts = table([(0, 1, 5.0, 6.15, 0.0, 1.0, 0.0, 2.3)] * 4)
    with pytest.raises(sesp.errors.ParameterError, match="method"):
        analyse(conf, contacts, method="svd")
    with pytest.raises(sesp.errors.ParameterError, match="tol"):
        analyse(conf, contacts, method="matrix", tol=0.0)
    bad = contacts.with_columns(pl.lit(0.0).alias("nx"), pl.lit(0.0).alias("ny"))
    with pytest.raises(sesp.errors.ParameterError, match="bars"):
        analyse(conf, bad, method="matrix")
    many = sesp.Configuration(np.zeros((3001, 3)), ARC, 400.0)
    with pytest.raises(sesp.errors.ParameterError, match="n_bodies.*pebble"):
        analyse(many, contacts, method="matrix")
