"""Frictional contacts into bars (`analyse(..., friction=True)`), by both methods: a
contact that does not slide is a hinge (two bars), a sliding one a single bar."""

from __future__ import annotations

import math

import polars as pl
import pytest

import sesp
from sesp.rigidity import analyse


def triangle(sliding):
    """Three disks of radius 0.5 touching pairwise, contacts at the midpoints."""
    h = math.sqrt(3) / 2
    pos = [(1.0, 1.0), (2.0, 1.0), (1.5, 1.0 + h)]
    conf = sesp.Configuration([(x, y, 0.0) for x, y in pos], sesp.Shape.disk(0.5), 10.0)
    rows = []
    for (i, j), s in zip(((0, 1), (1, 2), (0, 2)), sliding, strict=True):
        bx, by = pos[j][0] - pos[i][0], pos[j][1] - pos[i][1]
        x, y = pos[i][0] + bx / 2, pos[i][1] + by / 2
        rows.append((i, j, x, y, bx, by, bx, by, s))
    table = pl.DataFrame(
        rows, schema=["i", "j", "x", "y", "nx", "ny", "bx", "by", "sliding"], orient="row"
    )
    return conf, table


@pytest.mark.parametrize("method", ["pebble", "matrix"])
def test_stuck_triangle_is_rigid_and_a_sliding_contact_frees_it(method):
    """Stuck contacts are hinges and three hinged bodies in a triangle are rigid: 6 bars,
    3 zero modes (the plane's rigid motions), one cluster of 3. One sliding contact
    leaves 5 bars and one internal mechanism: 4 zero modes, no cluster. Frictionless,
    each disk has 2 contacts, fewer than the 3 a frictionless disk needs: all rattlers."""
    conf, table = triangle([False, False, False])
    r = analyse(conf, table, method=method, friction=True)
    assert len(r.bars) == 6 and not r.rattler.any()
    assert r.game.floppy_modes == 3 and list(r.game.cluster_sizes) == [3]
    # without the column no contact slides
    same = analyse(conf, table.drop("sliding"), method=method, friction=True)
    assert same.game.floppy_modes == 3
    conf, table = triangle([False, True, False])
    r = analyse(conf, table, method=method, friction=True)
    assert len(r.bars) == 5 and r.game.floppy_modes == 4 and r.game.n_clusters == 0
    free = analyse(conf, table, method=method)
    assert free.rattler.all() and len(free.bars) == 0


def test_friction_flag_is_checked():
    conf, table = triangle([False] * 3)
    with pytest.raises(sesp.errors.ParameterError, match="friction"):
        analyse(conf, table, friction="yes")
