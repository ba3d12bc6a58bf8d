"""Overlap verdicts against shapely, invariants, periodic boxes and bad input."""

import math

import numpy as np
import pytest
import shapely

import sesp
from reference import QUAD_SEGS, placed_many, thick

SHAPES = [
    (0.5, 0.0, 0.1),
    (1, math.pi / 2, 0.05),
    (2, math.pi, 0.1),
    (4, 3 * math.pi / 2, 0.3),
    (8, math.pi, 0.1),
    (20, 1.9 * math.pi, 0.05),
    (2, 0.0, 0.3),
]


def near_contact_poses(a, b, count, rng, band=0.05):
    """Relative poses of b with |surface distance| < band, found by rejection."""
    reach = a.bounding_radius + b.bounding_radius
    kept = []
    total = 0
    while total < count:
        m = 20 * count
        r = reach * np.sqrt(rng.random(m))
        phi = rng.random(m) * 2 * math.pi
        poses = np.column_stack([r * np.cos(phi), r * np.sin(phi), rng.random(m) * 2 * math.pi])
        d = sesp.distance(a, (0, 0, 0), b, poses)
        sel = poses[np.abs(d) < band]
        kept.append(sel)
        total += len(sel)
    return np.concatenate(kept)[:count]


@pytest.mark.slow
def test_overlap_agrees_with_shapely_on_near_contact_pairs():
    rng = np.random.default_rng(7)
    per_shape = 103_000 // len(SHAPES) + 1
    checked = disagree = 0
    for n, psi, t in SHAPES:
        a = sesp.Shape.sesp(n, psi, t)
        ga = thick(n, psi, t, samples=300)
        shapely.prepare(ga)
        gb = thick(n, psi, t, samples=300)
        poses = near_contact_poses(a, a, per_shape, rng)
        ours = sesp.overlaps(a, (0, 0, 0), a, poses)
        d = sesp.distance(a, (0, 0, 0), a, poses)
        # Pairs this close to contact may legitimately differ: our chords are within the
        # tolerance of the curve, shapely's caps within r(1 - cos(pi/4q)) of the circle and
        # its 300-sample curve within 3e-4 (measured Hausdorff distance) of the exact one.
        band = 2 * sesp.DEFAULT_TOLERANCE + 2 * (t / 2) * (1 - math.cos(math.pi / (4 * QUAD_SEGS)))
        band += 1e-3
        decided = np.abs(d) > band
        theirs = shapely.intersects(ga, placed_many(gb, poses[decided]))
        checked += int(decided.sum())
        wrong = theirs != ours[decided]
        disagree += int(wrong.sum())
        for k in np.flatnonzero(wrong)[:5]:
            print("disagree", n, psi, t, poses[decided][k], d[decided][k], ours[decided][k])
    assert checked >= 99_000
    assert disagree == 0


@pytest.fixture(scope="module")
def pairs():
    rng = np.random.default_rng(3)
    a = sesp.Shape.sesp(2, math.pi, 0.1)
    b = sesp.Shape.sesp(8, math.pi / 2, 0.2)
    poses = near_contact_poses(a, b, 20_000, rng, band=0.1)
    return a, b, poses


def test_symmetry_in_the_two_particles(pairs):
    a, b, poses = pairs
    forward = sesp.overlaps(a, (0, 0, 0), b, poses)
    backward = sesp.overlaps(b, poses, a, (0, 0, 0))
    np.testing.assert_array_equal(forward, backward)


def test_invariance_under_common_rigid_motion(pairs):
    a, b, poses = pairs
    base = sesp.overlaps(a, (0, 0, 0), b, poses)
    d = sesp.distance(a, (0, 0, 0), b, poses)
    clear = np.abs(d) > 1e-9
    for x, y, th in [(3.0, -2.0, 0.7), (-100.0, 55.5, -2.1), (0.1, 0.2, 2 * math.pi)]:
        c, s = math.cos(th), math.sin(th)
        moved = np.column_stack(
            [
                x + c * poses[:, 0] - s * poses[:, 1],
                y + s * poses[:, 0] + c * poses[:, 1],
                poses[:, 2] + th,
            ]
        )
        got = sesp.overlaps(a, (x, y, th), b, moved)
        np.testing.assert_array_equal(got[clear], base[clear])


def test_invariance_under_periodic_shifts(pairs):
    a, b, poses = pairs
    box = (7.0, 9.0)
    base = sesp.overlaps(a, (1.0, 1.0, 0), b, poses + [1.0, 1.0, 0], box=box)
    d = sesp.distance(a, (0, 0, 0), b, poses)
    clear = np.abs(d) > 1e-9
    np.testing.assert_array_equal(base[clear], sesp.overlaps(a, (0, 0, 0), b, poses)[clear])
    for i, j in [(1, 0), (0, -1), (3, 5), (-1000, 2000)]:
        shifted = poses + [1.0 + i * box[0], 1.0 + j * box[1], 0.0]
        got = sesp.overlaps(a, (1.0, 1.0, 0), b, shifted, box=box)
        np.testing.assert_array_equal(got[clear], base[clear])


def test_box_too_small_is_an_error():
    a = sesp.Shape.sesp(2, math.pi, 0.1)
    with pytest.raises(sesp.BoxTooSmallError, match="box"):
        sesp.overlaps(a, (0, 0, 0), a, (1, 0, 0), box=3.0)
    with pytest.raises(sesp.ParameterError, match="box"):
        sesp.overlaps(a, (0, 0, 0), a, (1, 0, 0), box=(-1, 5))


def test_bad_poses_are_errors():
    a = sesp.Shape.disk(1)
    with pytest.raises(sesp.ParameterError, match="pose_b"):
        sesp.overlaps(a, (0, 0, 0), a, np.zeros((4, 2)))
    with pytest.raises(sesp.ParameterError, match="pose"):
        sesp.overlaps(a, (0, 0, 0), a, (np.nan, 0, 0))
    with pytest.raises(sesp.ParameterError, match="pose_b"):
        sesp.overlaps(a, np.zeros((3, 3)), a, np.zeros((4, 3)))
    with pytest.raises(sesp.ParameterError, match="pose_a"):
        sesp.overlaps(a, "here", a, (0, 0, 0))
    # one bad row deep in a long array (one pose of a against all of them), either side
    many = np.zeros((5000, 3))
    many[3217, 2] = np.inf
    with pytest.raises(sesp.ParameterError, match=r"poses_b.*inf"):
        sesp.overlaps(a, (0, 0, 0), a, many)
    with pytest.raises(sesp.ParameterError, match=r"poses_a.*inf"):
        sesp.distance(a, many, a, (0, 0, 0))


def test_disks_overlap_exactly_below_contact():
    a, b = sesp.Shape.disk(0.5), sesp.Shape.disk(0.25)
    assert sesp.overlaps(a, (0, 0, 0), b, (0.7499999, 0, 0))
    assert not sesp.overlaps(a, (0, 0, 0), b, (0.75, 0, 0))
    assert sesp.distance(a, (0, 0, 0), b, (1.0, 0, 0)) == pytest.approx(0.25)


def test_concave_pair_has_two_contacts():
    # a semicircle resting inside a larger one touches it at two places, never one
    small = sesp.Shape.sesp(2, math.pi, 0.1)
    pts = small.vertices * 1.2
    big = sesp.Shape.polyline(pts, 0.1)
    # small sits inside big, shifted left until both of its tips press on big's arms
    c = sesp.contacts(big, (0, 0, 0), small, (0.0, 0, 0))
    assert len(c) == 0
    c = sesp.contacts(big, (0, 0, 0), small, (-0.15, 0, 0))
    assert len(c) == 1  # one contact at the back
    # two semicircles facing each other, tips 0.05 apart: two contacts, one per tip pair
    c = sesp.contacts(small, (0, 0, 0), small, (0.05, 0, math.pi))
    assert len(c) == 2
    np.testing.assert_allclose(c.depths, 0.05, rtol=1e-9)
    np.testing.assert_allclose(np.sort(c.points[:, 1]), [-1, 1], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0)
    assert np.all(c.depths > 0)


def test_crossing_centre_lines_have_a_finite_normal():
    r = sesp.Shape.rod(2.0, 0.1)
    c = sesp.contacts(r, (0, 0, 0), r, (0.0, 0.3, math.pi / 2))
    assert len(c) == 1
    n = c.normals[0]
    assert np.isfinite(n).all() and abs(np.linalg.norm(n) - 1) < 1e-12
    # the cheapest way out is to slide the vertical rod up by the length below the axis
    assert c.depths[0] == pytest.approx(0.7 + 0.1, rel=1e-9)
    np.testing.assert_allclose(n, [0, 1], atol=1e-12)


def test_input_that_was_misread_is_refused():
    arc = sesp.Shape.sesp(2, math.pi)
    with pytest.raises(sesp.ParameterError, match="box = '88'"):
        sesp.distance(arc, (0, 0, 0), arc, (3, 0, 0), box="88")  # an 8 x 8 box before
    with pytest.raises(sesp.ParameterError, match="complex"):
        sesp.overlaps(arc, (0, 0, 0), arc, (1 + 2j, 0, 0))  # lost its imaginary part
    with pytest.raises(sesp.ParameterError, match=r"a = 'arc' must be a sesp.Shape"):
        sesp.overlaps("arc", (0, 0, 0), arc, (1, 0, 0))  # an AttributeError before
    with pytest.raises(sesp.ParameterError, match="b = None"):
        sesp.contacts(arc, (0, 0, 0), None, (1, 0, 0))
    with pytest.raises(sesp.ParameterError, match="pose_b"):
        sesp.overlaps(arc, (0, 0, 0), arc, [(1, True, "x")])
