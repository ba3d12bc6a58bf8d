"""Hard cases of the geometry, one per test; docs/hard_cases.md lists them with what can
go wrong numerically. Each must return finite, correct values and never panic."""

import math

import numpy as np
import pytest

import sesp
from reference import thick

TAU = 2 * math.pi


def finite_shape(s):
    assert np.isfinite(s.vertices).all()
    for v in (s.area, s.inertia, s.arc_length, s.bounding_radius, *s.centroid):
        assert math.isfinite(v)
    assert s.area > 0


def test_cusps_n_0_5():
    # the tube's two arms overlap near each cusp: the union area is below the tube formula
    s = sesp.Shape.sesp(0.5, 0, 0.3)
    finite_shape(s)
    assert s.area < s.thickness * s.arc_length
    # cusp tips sit exactly on the axes
    assert [1.0, 0.0] in s.vertices.tolist()
    assert sesp.overlaps(s, (0, 0, 0), s, (2.2, 0, math.pi))  # tip to tip, 0.2 gap < t
    assert not sesp.overlaps(s, (0, 0, 0), s, (2.31, 0, math.pi))


def test_near_square_corners_n_50():
    s = sesp.Shape.sesp(50, 0, 0.1)
    finite_shape(s)
    # |x|^50 + |y|^50 = 1 is within 1.4% of the unit square: corner at polar angle pi/4
    corner = 2 ** (-1 / 50)
    v = s.vertices
    assert np.max(np.abs(v).min(axis=1)) == pytest.approx(corner, abs=1e-5)
    # flat sides: a rod laid along x = 1 + t touches only when within reach
    rod = sesp.Shape.rod(1.0, 0.1)
    assert sesp.overlaps(s, (0, 0, 0), rod, (1.0999, 0, math.pi / 2))
    assert not sesp.overlaps(s, (0, 0, 0), rod, (1.1001, 0, math.pi / 2))


@pytest.mark.parametrize("n", [2, 8, 50])
def test_rounding_zero_of_cos_keeps_symmetry(n):
    # cos(pi/2) = 6e-17 in floating point and |cos|^(2/8) turns that into 1e-4: sesp must
    # not. The top point is (0, 1) exactly and the shape is mirror symmetric to the bit.
    s = sesp.Shape.sesp(n, math.pi, 0.1)
    v = s.vertices
    assert v[0].tolist() == [0.0, 1.0] or v[0][0] == 0.0
    np.testing.assert_array_equal(v[::-1, 0], v[:, 0])
    np.testing.assert_array_equal(v[::-1, 1], -v[:, 1])
    ring = sesp.Shape.sesp(n, 0, 0.1).vertices
    assert np.any(np.all(ring == [0.0, 1.0], axis=1))
    assert np.any(np.all(ring == [-1.0, 0.0], axis=1))


def test_psi_tiny_caps_touch_across_the_gap():
    s = sesp.Shape.sesp(2, 1e-9, 0.1, tolerance=1e-6)
    finite_shape(s)
    assert not s.closed
    # the two caps overlap across a 1e-9 gap: the area is the ring's plus almost nothing
    assert s.area == pytest.approx(TAU * 0.1, rel=1e-5)


def test_psi_almost_two_pi_is_a_tiny_particle():
    s = sesp.Shape.sesp(2, TAU - 1e-6, 0.1)
    finite_shape(s)
    # a sliver of arc 1e-6 long: essentially a disk of radius t/2
    assert s.area == pytest.approx(math.pi * 0.05**2 + 1e-6 * 0.1, rel=1e-6)
    assert sesp.overlaps(s, (0, 0, 0), s, (-1 + 0.0999, 1.0, 0.0)) is False
    assert sesp.overlaps(s, (0, 0, 0), s, (0.0999, 0, 0))


@pytest.mark.parametrize("t", [1e-4, 0.9])
def test_extreme_thickness(t):
    s = sesp.Shape.sesp(8, math.pi / 2, t)
    finite_shape(s)
    ref = thick(8, math.pi / 2, t, quad_segs=256).area
    assert s.area == pytest.approx(ref, rel=1e-4)
    if t > 0.5:
        # the corners of n = 8 are tighter than the half-width 0.45: the tube overlaps
        # itself on the inside and the tube formula overcounts
        assert s.area < t * s.arc_length + math.pi * (t / 2) ** 2 - 1e-3


def test_aspect_ten():
    s = sesp.Shape.sesp(2, 0, 0.1, aspect=10)
    finite_shape(s)
    v = s.vertices
    assert np.abs(v[:, 0]).max() == pytest.approx(10.0)
    assert np.abs(v[:, 1]).max() == pytest.approx(1.0)
    # ellipse perimeter (Ramanujan) x thickness
    a, b = 10, 1
    h = ((a - b) / (a + b)) ** 2
    per = math.pi * (a + b) * (1 + 3 * h / (10 + math.sqrt(4 - 3 * h)))
    assert s.area == pytest.approx(0.1 * per, rel=1e-4)


def test_nearly_parallel_touching_segments():
    r = sesp.Shape.rod(2.0, 0.1)
    for eps in (1e-12, 1e-9, 1e-6):
        assert sesp.overlaps(r, (0, 0, 0), r, (0.5, 0.1 - 1e-9, eps))
        assert not sesp.overlaps(r, (0, 0, 0), r, (0.5, 0.1 + 1e-6, eps * 1e-3))
        c = sesp.contacts(r, (0, 0, 0), r, (0.5, 0.1 - 1e-9, eps))
        assert len(c) == 1 and np.isfinite(c.normals).all()


def test_identical_poses():
    for s in (sesp.Shape.sesp(2, math.pi, 0.1), sesp.Shape.sesp(0.5, 0, 0.1), sesp.Shape.disk(1)):
        assert sesp.overlaps(s, (0.3, 0.3, 1.0), s, (0.3, 0.3, 1.0))
        c = sesp.contacts(s, (0.3, 0.3, 1.0), s, (0.3, 0.3, 1.0))
        assert len(c) >= 1
        assert np.isfinite(c.normals).all() and np.isfinite(c.depths).all()
        np.testing.assert_allclose(np.linalg.norm(c.normals, axis=1), 1.0)
        assert sesp.distance(s, (0, 0, 0), s, (0, 0, 0)) == pytest.approx(-s.thickness)


def test_huge_coordinates_in_a_periodic_box():
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    box = (10.0, 10.0)
    base = (0.3, 0.2, 0.0)
    other = np.array([2.08, 0.2, math.pi])  # semicircles facing each other, tips 1.78 apart
    ref = sesp.overlaps(s, base, s, other, box=box)
    for shift in (1e6, -1e6 + 3):
        far = other + [round(shift) * box[0], round(shift) * box[1], 0]
        assert sesp.overlaps(s, base, s, far, box=box) == ref
        assert sesp.distance(s, base, s, far, box=box) == pytest.approx(
            sesp.distance(s, base, s, other, box=box), abs=1e-9
        )
    # a box barely larger than the pair works; one slightly smaller is refused
    need = 4 * s.bounding_radius
    assert sesp.overlaps(s, (0, 0, 0), s, (need / 2, 0, 0), box=need) is False
    with pytest.raises(sesp.BoxTooSmallError):
        sesp.overlaps(s, (0, 0, 0), s, (1, 0, 0), box=need * 0.999)
