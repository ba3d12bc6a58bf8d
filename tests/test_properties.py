"""Property-based tests over the valid parameter space (hypothesis)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import sesp

shapes = st.builds(
    lambda n, psi, t: sesp.Shape.sesp(n, psi, t, tolerance=1e-4),
    st.floats(0.3, 60),
    st.floats(0, 2 * math.pi, exclude_max=True),
    st.floats(1e-3, 0.6),
)
poses = st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-10, 10))


@settings(max_examples=60, deadline=None)
@given(shapes)
def test_shapes_are_finite_and_positive(s):
    assert s.area > 0 and s.inertia > 0
    assert np.isfinite(s.vertices).all()
    assert s.bounding_radius >= s.thickness / 2


@settings(max_examples=150, deadline=None)
@given(shapes, shapes, poses, poses)
def test_overlap_symmetric_and_consistent_with_distance(a, b, pa, pb):
    ab = sesp.overlaps(a, pa, b, pb)
    ba = sesp.overlaps(b, pb, a, pa)
    d = sesp.distance(a, pa, b, pb)
    assert math.isfinite(d)
    if abs(d) > 1e-9:
        assert ab == ba == (d < 0)
    c = sesp.contacts(a, pa, b, pb)
    assert (len(c) > 0) == ab or abs(d) < 1e-9
    assert np.isfinite(c.normals).all() and np.all(c.depths > 0)


@settings(max_examples=100, deadline=None)
@given(shapes, poses, poses, st.floats(-50, 50), st.floats(-50, 50), st.floats(-7, 7))
def test_overlap_invariant_under_rigid_motion(s, pa, pb, x, y, th):
    d = sesp.distance(s, pa, s, pb)
    c, sn = math.cos(th), math.sin(th)

    def move(p):
        return (x + c * p[0] - sn * p[1], y + sn * p[0] + c * p[1], p[2] + th)

    d2 = sesp.distance(s, move(pa), s, move(pb))
    assert abs(d - d2) < 1e-9
