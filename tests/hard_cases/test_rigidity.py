"""Hard cases of the rigidity analysis (docs/hard_cases.md): degenerate graphs for the
pebble game, and a non-generic contact geometry it cannot see by counting."""

import math

import numpy as np

import sesp
from sesp.rigidity import pebble_game


def test_pebble_game_on_an_empty_graph():
    r = pebble_game(0, [])
    assert (r.floppy_modes, r.n_clusters, len(r.independent)) == (0, 0, 0)
    assert r.largest_cluster_fraction() == 0.0


def test_isolated_bodies_keep_all_their_freedoms():
    # five bodies, no bar: 3 freedoms each, no cluster, no body in one
    r = pebble_game(5, [])
    assert r.floppy_modes == 15 and r.n_clusters == 0
    assert (r.body_cluster == -1).all()
    # two of four bodies joined rigidly (3 bars), two left alone
    r = pebble_game(4, [[0, 1]] * 3)
    assert r.floppy_modes == 4 * 3 - 3
    assert r.body_cluster.tolist() == [0, 0, -1, -1] and r.cluster_sizes.tolist() == [2]


def test_ten_thousand_parallel_bars_between_two_bodies():
    # a body-bar pair needs 3 bars; the other 9997 are redundant, whatever their number
    r = pebble_game(2, np.tile([0, 1], (10_000, 1)))
    assert r.independent.sum() == 3 and r.redundant.sum() == 9_997
    assert r.floppy_modes == 3  # the pair's rigid motions
    assert r.cluster_sizes.tolist() == [2] and (r.bar_cluster == 0).all()


def _arc(radius, k=2049):
    p = np.linspace(math.pi / 2, 3 * math.pi / 2, k)
    return np.column_stack([radius * np.cos(p), radius * np.sin(p)])


def test_perfectly_nested_semicircles_are_not_rigid():
    # Concentric semicircular arcs, the outer one's inner face 1e-4 into the inner one's
    # outer face: a line contact along the whole arc whose normals all pass through the
    # common centre, so turning one inside the other about that centre costs nothing.
    # A generic count (the pebble game) cannot see this; what it is given must not
    # claim the pair rigid, and the contact must be stable as the pair turns.
    t, depth = 0.1, 1e-4
    inner = sesp.Shape.polyline(_arc(1.0), t)
    outer = sesp.Shape.polyline(_arc(1.0 + t - depth), t)
    for turn in (0.0, 0.1, 0.3, -0.2):
        c = sesp.contacts(outer, (0, 0, 0), inner, (0, 0, turn))
        assert len(c) >= 1
        assert np.isfinite(c.normals).all() and np.isfinite(c.points).all()
        # the polylines' chord sag (3e-7 at 2049 vertices) is the only depth error
        assert np.all(np.abs(c.depths - depth) < 2e-6), c.depths
        # radial normals, to the polyline's half segment angle (π / 4096): the relative
        # rotation about the centre is a zero mode of every contact constraint
        # n · (ω ẑ × p) = ω (p × n)
        cross = c.points[:, 0] * c.normals[:, 1] - c.points[:, 1] * c.normals[:, 0]
        assert np.all(np.abs(cross) < 1.1 * math.sin(math.pi / 4096)), cross
        r = pebble_game(2, [[0, 1]] * len(c))
        assert r.floppy_modes > 3, "the pebble game calls the nested pair rigid"


def test_matrix_rank_of_nearly_concurrent_normals_follows_tol():
    """Eight contacts on an open ring's arc (ψ = 0.2: a closed ring would be round, a
    disk to the matrix) whose normals miss its centre by `skew` radians:
    the relative rotation is held by a singular value ~ skew (over the largest), so the
    rank is 3 where skew is well above `tol` and 2 (the rotation a zero mode) well
    below it; the reported gap brackets the cut either way, and nothing is NaN."""
    import polars as pl

    from sesp.rigidity import analyse

    ring = sesp.Shape.sesp(2, 0.2, thickness=0.2)
    conf = sesp.Configuration([[5.0, 5.0, 0.0], [5.0, 7.3, 0.0]], ring, 20.0)
    for skew, rank in ((1e-3, 3), (1e-5, 3), (1e-11, 2), (0.0, 2)):
        rows = []
        for k, a in enumerate(np.linspace(0.3, math.pi - 0.3, 8)):
            d = a + skew * (-1) ** k
            rows.append(
                (
                    0,
                    1,
                    5 + 1.15 * math.cos(a),
                    5 + 1.15 * math.sin(a),
                    math.cos(d),
                    math.sin(d),
                    0.0,
                    2.3,
                )
            )
        table = pl.DataFrame(
            rows, schema=["i", "j", "x", "y", "nx", "ny", "bx", "by"], orient="row"
        )
        m = analyse(conf, table, method="matrix", tol=1e-8).game
        assert m.rank == rank, (skew, m.rank, m.gap)
        assert m.gap[0] <= 1e-8 < m.gap[1] and np.isfinite(m.gap).all()
        assert m.floppy_modes == 6 - rank
