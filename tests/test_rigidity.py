"""The pebble game against known frameworks and the rank of generic rigidity matrices.

The rank reference is numpy's SVD of the rigidity matrix of a random (generic)
realisation: for bar-joint frameworks (2, 3), a row per bar with the bar direction at
its two joints; for body-bar frameworks (3, 3), a row per bar with its line (a random
point and direction) acting on the two bodies' (x, y, rotation). Laman's and Tay's
theorems say the generic rank is the number of independent bars.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sesp
from sesp.rigidity import pebble_game


def rank(m: np.ndarray) -> int:
    if m.size == 0:
        return 0
    s = np.linalg.svd(m, compute_uv=False)
    return int(np.sum(s > 1e-9 * s[0]))


def bar_joint_matrix(n, bars, pos):
    m = np.zeros((len(bars), 2 * n))
    for r, (i, j) in enumerate(bars):
        d = pos[i] - pos[j]
        m[r, 2 * i : 2 * i + 2] = d
        m[r, 2 * j : 2 * j + 2] = -d
    return m


def body_bar_matrix(n, bars, rng):
    """Generic body-bar rows: a random line per bar, bodies at random centres."""
    centre = rng.normal(size=(n, 2))
    m = np.zeros((len(bars), 3 * n))
    for r, (i, j) in enumerate(bars):
        p = rng.normal(size=2)
        t = rng.normal(size=2)
        t /= np.linalg.norm(t)
        for body, sign in ((i, -1.0), (j, 1.0)):
            arm = p - centre[body]
            m[r, 3 * body : 3 * body + 3] = sign * np.array(
                [t[0], t[1], arm[0] * t[1] - arm[1] * t[0]]
            )
    return m


def count(r) -> int:
    return int(r.independent.sum())


@pytest.mark.parametrize(
    "bars,independent,floppy,cluster", [(2, 2, 4, -1), (3, 3, 3, 0), (4, 3, 3, 0)]
)
def test_two_bodies(bars, independent, floppy, cluster):
    r = pebble_game(2, [[0, 1]] * bars)
    assert count(r) == independent and r.floppy_modes == floppy
    assert set(r.bar_cluster.tolist()) == {cluster}
    assert list(r.body_cluster) == ([0, 0] if cluster == 0 else [-1, -1])


def test_triangles_of_bodies():
    one = [[0, 1], [1, 2], [2, 0]]
    r = pebble_game(3, one)
    assert (count(r), r.floppy_modes, r.n_clusters) == (3, 6, 0)
    r = pebble_game(3, one * 2)
    assert (count(r), r.floppy_modes) == (6, 3)
    assert list(r.cluster_sizes) == [3] and set(r.bar_cluster.tolist()) == {0}
    r = pebble_game(3, one * 3)
    assert count(r) == 6 and r.redundant.sum() == 3


def test_two_rigid_pairs_joined():
    pairs = [[0, 1]] * 3 + [[2, 3]] * 3
    r = pebble_game(4, pairs + [[1, 2], [0, 3]])
    assert r.floppy_modes == 12 - 8 and list(r.cluster_sizes) == [2, 2]
    assert set(r.bar_cluster[-2:].tolist()) == {-1}
    r = pebble_game(4, pairs + [[1, 2], [0, 3], [1, 3]])
    assert r.floppy_modes == 3 and list(r.cluster_sizes) == [4]
    assert list(r.body_cluster) == [0, 0, 0, 0]


def henneberg(n, rng):
    """A Laman graph by vertex additions of degree 2 (type I moves)."""
    bars = [[0, 1]]
    for v in range(2, n):
        a, b = rng.choice(v, 2, replace=False)
        bars += [[int(a), v], [int(b), v]]
    return bars


def test_laman_graphs_and_one_bar_short():
    rng = np.random.default_rng(0)
    for n in (5, 12, 40):
        bars = henneberg(n, rng)
        r = pebble_game(n, bars, 2, 3)
        assert count(r) == 2 * n - 3 and r.floppy_modes == 3
        assert list(r.cluster_sizes) == [n]
        short = [b for k, b in enumerate(bars) if k != len(bars) // 2]
        r = pebble_game(n, short, 2, 3)
        assert r.floppy_modes == 4 and r.cluster_sizes[0] < n


def clusters_by_rank(n, bars, k, rng):
    """Pairs of vertices that are mutually rigid, from rank tests on a realisation."""
    if k == 2:
        pos = rng.normal(size=(n, 2))
        base = rank(bar_joint_matrix(n, bars, pos))

        def rigid(i, j):
            return rank(bar_joint_matrix(n, bars + [[i, j]], pos)) == base
    else:
        seed = int(rng.integers(1 << 30))

        def mat(extra):
            return body_bar_matrix(n, bars + extra, np.random.default_rng(seed))

        base = rank(mat([]))

        def rigid(i, j):  # a weld: three generic bars between the two bodies
            return rank(mat([[i, j]] * 3)) == base

    return base, {(i, j) for i in range(n) for j in range(i + 1, n) if rigid(i, j)}


def clusters_by_game(n, bars, r):
    together = set()
    lab = r.bar_cluster
    for c in range(r.n_clusters):
        verts = sorted({v for (a, b), x in zip(bars, lab, strict=True) if x == c for v in (a, b)})
        together |= {(a, b) for ia, a in enumerate(verts) for b in verts[ia + 1 :]}
    return together


@pytest.mark.parametrize("k,l", [(2, 3), (3, 3)])
def test_random_multigraphs_match_generic_rank(k, l):  # noqa: E741
    rng = np.random.default_rng(7 + k)
    for trial in range(12):
        n = int(rng.integers(4, 11))
        e = int(rng.integers(n, k * n + 3))
        bars = [[int(a), int(b)] for a, b in (rng.choice(n, 2, replace=False) for _ in range(e))]
        r = pebble_game(n, bars, k, l)
        base, mutual = clusters_by_rank(n, bars, k, rng)
        assert count(r) == base, (trial, n, bars)
        assert r.floppy_modes == k * n - base
        assert clusters_by_game(n, bars, r) == mutual, (trial, n, bars)
        # the order of the bars changes which are redundant, not the counts or clusters
        perm = rng.permutation(len(bars))
        shuffled = [bars[p] for p in perm]
        r2 = pebble_game(n, shuffled, k, l)
        assert count(r2) == count(r) and list(r2.cluster_sizes) == list(r.cluster_sizes)
        assert clusters_by_game(n, shuffled, r2) == clusters_by_game(n, bars, r)


def test_large_contact_graphs_match_generic_rank():
    """Random geometric body-bar graphs big enough that rigid clusters form, grow and
    merge mid-game (each is contracted as it is found): the independent count is the
    generic rank, and reordering the bars changes neither the count nor the clusters."""
    rng = np.random.default_rng(11)
    for n, degree in ((120, 5.0), (150, 7.0), (150, 9.0)):
        side = math.sqrt(n)
        p = rng.random((n, 2)) * side
        d = p[:, None] - p[None]
        d -= side * np.round(d / side)
        i, j = np.nonzero(np.triu((d**2).sum(-1) < degree / math.pi, 1))
        bars = np.repeat(np.column_stack([i, j]), rng.integers(1, 4, len(i)), axis=0)
        bars = bars[rng.permutation(len(bars))].tolist()
        r = pebble_game(n, bars)
        assert count(r) == rank(body_bar_matrix(n, bars, rng)), (n, degree)
        assert r.cluster_sizes[0] > 10  # clusters did form
        perm = rng.permutation(len(bars))
        shuffled = [bars[q] for q in perm]
        r2 = pebble_game(n, shuffled)
        assert count(r2) == count(r)
        assert clusters_by_game(n, shuffled, r2) == clusters_by_game(n, bars, r)


def triangular_lattice(side):
    idx = np.arange(side * side).reshape(side, side)
    r, c = np.meshgrid(np.arange(side), np.arange(side), indexing="ij")
    bars = []
    for dr, dc in ((0, 1), (1, 0), (1, -1)):
        r2, c2 = r + dr, c + dc
        ok = (r2 < side) & (c2 >= 0) & (c2 < side)
        bars.append(np.column_stack([idx[r[ok], c[ok]], idx[r2[ok], c2[ok]]]))
    return np.vstack(bars), c.ravel()


def spans(res, bars, column, side) -> bool:
    for k in range(res.n_clusters):
        verts = np.unique(bars[res.bar_cluster == k])
        if column[verts].min() == 0 and column[verts].max() == side - 1:
            return True
    return False


@pytest.mark.slow
def test_rigidity_percolation_on_the_triangular_lattice():
    """Bond-diluted triangular lattice, (2, 3): the bond fraction at which a rigid
    cluster first spans (bisection on a fixed random bond order, open boundaries)
    averages to p_c = 0.660 (Jacobs & Thorpe 1995); L = 96 sits within 0.01."""
    side = 96
    bars, column = triangular_lattice(side)
    rng = np.random.default_rng(0)
    found = []
    for _ in range(16):
        u = rng.random(len(bars))
        order = np.argsort(u)
        b, u = bars[order], u[order]
        lo, hi = 0.5, 0.85
        for _ in range(10):
            p = 0.5 * (lo + hi)
            sel = b[u < p]
            if spans(pebble_game(side * side, sel, 2, 3), sel, column, side):
                hi = p
            else:
                lo = p
        found.append(0.5 * (lo + hi))
    assert abs(np.mean(found) - 0.660) < 0.01, np.mean(found)


def test_bad_input_names_the_parameter():
    with pytest.raises(sesp.ParameterError, match="bars"):
        pebble_game(2, [[0, 0]])
    with pytest.raises(sesp.ParameterError, match="bars"):
        pebble_game(2, [[0, 5]])
    with pytest.raises(sesp.ParameterError, match="bars"):
        pebble_game(2, [[0, -1]])
    with pytest.raises(sesp.ParameterError, match="bars"):
        pebble_game(2, [[0.5, 1]])
    with pytest.raises(sesp.ParameterError, match="l"):
        pebble_game(2, [[0, 1]], k=2, l=4)
    with pytest.raises(sesp.ParameterError, match="n_bodies"):
        pebble_game(-1, [[0, 1]])
    assert pebble_game(3, np.zeros((0, 2), dtype=int)).floppy_modes == 9
    assert math.isclose(pebble_game(1, []).largest_cluster_fraction(), 0.0)
    # an OverflowError from the binding before (issue #31)
    with pytest.raises(sesp.ParameterError, match=r"k = 1099511627776 is out of range: 1 <= k"):
        pebble_game(2, [[0, 1]], k=2**40)
    with pytest.raises(sesp.ParameterError, match="l = 1099511627776"):
        pebble_game(2, [[0, 1]], l=2**40)
    with pytest.raises(sesp.ParameterError, match="k = True"):
        pebble_game(2, [[0, 1]], k=True)
    # 4e9 bodies: half a terabyte of state, refused with the estimate before allocating
    with pytest.raises(sesp.ParameterError, match=r"n_bodies = 4294967290 is out of range.*B each"):
        pebble_game(2**32 - 6, [[0, 1]])
