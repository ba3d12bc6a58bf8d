"""Shapes: analytic areas, agreement with an independent reference, bad input."""

import math

import numpy as np
import pytest

import sesp
from reference import thick

TAU = 2 * math.pi


@pytest.mark.parametrize("t", [0.05, 0.1, 0.3])
def test_ring_area_is_2_pi_t(t):
    s = sesp.Shape.sesp(2, 0, t, tolerance=1e-6)
    assert s.closed
    assert s.area == pytest.approx(TAU * t, rel=1e-6)
    np.testing.assert_allclose(s.centroid, 0.0, atol=1e-12)
    # annulus polar moment: pi/2 (R^4 - r^4)
    ro, ri = 1 + t / 2, 1 - t / 2
    assert s.inertia == pytest.approx(math.pi / 2 * (ro**4 - ri**4), rel=1e-5)


@pytest.mark.parametrize("psi", [0.3, math.pi / 2, math.pi, 3 * math.pi / 2, 1.9 * math.pi])
def test_circular_arc_area_and_centroid(psi):
    t = 0.1
    s = sesp.Shape.sesp(2, psi, t, tolerance=1e-7)
    exact = t * (TAU - psi) + math.pi * (t / 2) ** 2
    assert s.area == pytest.approx(exact, rel=1e-6)
    # centroid of the band (annular sector) plus the two end caps (half disks at the tips)
    ro, ri = 1 + t / 2, 1 - t / 2
    span = TAU - psi  # the band covers polar angles psi/2..2pi-psi/2, centred on pi
    band_a = span / 2 * (ro**2 - ri**2)
    band_x = -(2 / 3) * (ro**3 - ri**3) * math.sin(span / 2) / band_a
    r = t / 2
    cap_a = math.pi * r**2 / 2
    # each cap: half disk on the tip at angle psi/2 (and its mirror), bulging along the tangent
    tip = np.array([math.cos(psi / 2), math.sin(psi / 2)])
    tangent_out = np.array([math.sin(psi / 2), -math.cos(psi / 2)])  # away from the arc
    cap_c = tip + tangent_out * (4 * r / (3 * math.pi))
    cx = (band_a * band_x + 2 * cap_a * cap_c[0]) / (band_a + 2 * cap_a)
    assert s.centroid[0] == pytest.approx(cx, abs=2e-6)
    assert abs(s.centroid[1]) < 1e-10


def test_rod_and_disk():
    d = sesp.Shape.disk(0.7)
    assert d.area == pytest.approx(math.pi * 0.49, rel=1e-14)
    assert d.inertia == pytest.approx(math.pi * 0.7**4 / 2, rel=1e-12)
    r = sesp.Shape.rod(2.0, 0.4)
    assert r.area == pytest.approx(2.0 * 0.4 + math.pi * 0.04, rel=1e-14)
    # stadium: rectangle 2 x 0.4 plus two half disks of radius 0.2
    rect = 2.0 * 0.4 * (2.0**2 + 0.4**2) / 12
    a_half = math.pi * 0.04 / 2
    dc = 4 * 0.2 / (3 * math.pi)
    i_half_own = (math.pi * 0.2**4 / 4) - a_half * dc**2  # about its own centroid (polar)
    i_half = i_half_own + a_half * (1.0 + dc) ** 2
    assert r.inertia == pytest.approx(rect + 2 * i_half, rel=1e-10)
    assert r.bounding_radius == pytest.approx(1.2)


N_GRID = [0.5, 1, 2, 4, 8, 20]
PSI_GRID = [0, math.pi / 2, math.pi, 3 * math.pi / 2, 1.9 * math.pi]
T_GRID = [0.05, 0.1, 0.3]


@pytest.mark.parametrize("n", N_GRID)
@pytest.mark.parametrize("psi", PSI_GRID)
def test_area_matches_shapely_at_default_tolerance(n, psi):
    for t in T_GRID:
        s = sesp.Shape.sesp(n, psi, t)
        ref = thick(n, psi, t, quad_segs=64).area
        assert s.area == pytest.approx(ref, rel=1e-4), (n, psi, t)


def test_outline_area_matches():
    s = sesp.Shape.sesp(0.5, math.pi / 2, 0.3)
    rings = s.outline(max_step=1e-3)
    signed = sum(
        0.5 * np.sum(r[:-1, 0] * r[1:, 1] - r[1:, 0] * r[:-1, 1])
        + 0.5 * (r[-1, 0] * r[0, 1] - r[0, 0] * r[-1, 1])
        for r in rings
    )
    assert signed == pytest.approx(s.area, rel=1e-5)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"n": 0, "psi": 0}, "n"),
        ({"n": -1, "psi": 0}, "n"),
        ({"n": float("nan"), "psi": 0}, "n"),
        ({"n": float("inf"), "psi": 0}, "n"),
        ({"n": 2, "psi": TAU}, "psi"),
        ({"n": 2, "psi": -0.1}, "psi"),
        ({"n": 2, "psi": float("nan")}, "psi"),
        ({"n": 2, "psi": 0, "thickness": 0}, "thickness"),
        ({"n": 2, "psi": 0, "thickness": float("nan")}, "thickness"),
        ({"n": 2, "psi": 0, "tolerance": 0}, "tolerance"),
        ({"n": 2, "psi": 0, "tolerance": -1e-3}, "tolerance"),
        ({"n": 2, "psi": 0, "aspect": 0}, "aspect"),
        ({"n": "two", "psi": 0}, "n"),
        ({"n": 2, "psi": "up"}, "psi"),
    ],
)
def test_bad_shape_input_names_the_parameter(kwargs, name):
    with pytest.raises(sesp.ParameterError) as info:
        sesp.Shape.sesp(**kwargs)
    assert isinstance(info.value, ValueError)
    assert str(info.value).startswith(name)


def test_angles_accept_degrees():
    a = sesp.Shape.sesp(2, "180deg")
    b = sesp.Shape.sesp(2, math.pi)
    assert a.area == b.area
    assert sesp.Shape.sesp(2, "pi/2").area == sesp.Shape.sesp(2, math.pi / 2).area


def test_bad_polyline_input():
    with pytest.raises(sesp.ParameterError, match="vertices"):
        sesp.Shape.polyline(np.zeros((3, 3)), 0.1)
    with pytest.raises(sesp.ParameterError, match="vertices"):
        sesp.Shape.polyline([[0, 0], [np.nan, 1]], 0.1)
    with pytest.raises(sesp.ParameterError, match="radius"):
        sesp.Shape.disk(0)
