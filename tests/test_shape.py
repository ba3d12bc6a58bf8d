"""Shapes: analytic areas, agreement with an independent reference, bad input."""

import math
import warnings

import numpy as np
import pytest

import sesp
from reference import moments, thick, thick_polyline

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


# -- fold-backs, spikes and n -> 0 (issue #31) ------------------------------------------

FOLD_BACKS = {
    # the issue's reproducers: the strip counted twice (0.157854, centroid x 0.3416)
    "back to the start": [[0, 0], [1, 0], [0, 0]],
    "back to the middle": [[0, 0], [1, 0], [0.5, 0]],  # had 0.132854
    "back to rounding": [[0, 0], [1, 0], [0, 1e-12]],
    "back past the start": [[0, 0], [1, 0], [-0.3, 0]],
    "zigzag on one line": [[0, 0], [1, 0], [0.2, 0], [0.8, 0], [0.5, 0.5]],
    "spike at a small angle": [[0, 0], [1, 0], [0, 0.02]],
    "spike out of a corner": [[0, 0], [1, 0], [1, 1], [1, 0.3], [0.4, 0.4]],
    "traced twice": [[0, 0], [1, 0], [1, 1], [0, 0], [1, 0], [1, 1]],
    # found by hypothesis: -0 and 0 kept two disks at the origin; sesp against GEOS's
    # buffer of the whole line, which lost a leg here (0.311 for 0.352)
    "back to minus zero": [[0, 0], [0, -1], [-0.0, 0], [0, 0]],
    "back over a leg": [[0, -0.0625], [-1, 0], [0, -0.125], [0, 0], [0, -0.0625]],
    # and disks 5e-324 apart (area 0)
    "subnormal step": [[0, 0], [0, 5e-324], [0, 0]],
}


@pytest.mark.parametrize("name", FOLD_BACKS)
def test_fold_backs_match_an_independent_union(name):
    v = FOLD_BACKS[name]
    s = sesp.Shape.polyline(v, 0.1)
    area, centroid, inertia = moments(thick_polyline(v, 0.1))
    # shapely's arcs are chords of 1024 per quarter turn: 3e-8 of a disk's area, less
    # of the shape's
    assert s.area == pytest.approx(area, rel=1e-6)
    np.testing.assert_allclose(s.centroid, centroid, atol=1e-6)
    assert s.inertia == pytest.approx(inertia, rel=1e-6)


def test_the_issue_fold_back_is_the_stadium():
    stadium = sesp.Shape.rod(1.0, 0.1)
    s = sesp.Shape.polyline([[0, 0], [1, 0], [0, 0]], 0.1)
    assert s.area == pytest.approx(stadium.area, rel=1e-12)  # 0.107854, not 0.157854
    np.testing.assert_allclose(s.centroid, [0.5, 0.0], atol=1e-12)
    assert s.inertia == pytest.approx(stadium.inertia, rel=1e-12)
    assert len(s.outline()) == 1


@pytest.mark.parametrize("n", [1e-4, 9e-4, 9.6e-4, 9.8e-4, 1e-3, 1e-2])
def test_a_sesp_of_tiny_n_is_the_cross_of_its_axes(n):
    # n -> 0 hugs the axes: arms up, left and down from the centre (psi = 1 opens +x),
    # each folding back on itself. The issue had 0.45178 for n <= 9.6e-4 (Monte Carlo:
    # 0.307 +- 0.002); shapely's union of the three arms is the reference.
    t = 0.1
    s = sesp.Shape.sesp(n, 1.0, t)
    cross = [[0, 1], [0, 0], [-1, 0], [0, 0], [0, -1]]
    area, centroid, inertia = moments(thick_polyline(cross, t))
    assert s.area == pytest.approx(area, rel=1e-6)
    assert s.area == pytest.approx(2 * t + (1 - t / 2) * t + 1.5 * math.pi * (t / 2) ** 2)
    np.testing.assert_allclose(s.centroid, centroid, atol=1e-6)
    assert s.inertia == pytest.approx(inertia, rel=1e-6)


def test_an_outline_that_does_not_fit_in_memory_is_refused():
    arc = sesp.Shape.sesp(2, math.pi)
    with pytest.raises(sesp.ParameterError, match=r"max_step = 1e-9 is out of range.*GB"):
        arc.outline(1e-9)  # 6e9 points: aborted the interpreter before
    assert len(arc.outline(0.01)) == 1


def test_a_slow_polyline_warns_with_its_estimate():
    # 8000 random vertices at thickness 0.3 test ~1.5e8 pairs: half a minute. The
    # warning comes before the build; as an error here, nothing is built.
    v = np.random.default_rng(0).random((8000, 2))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(UserWarning, match=r"about \d+ s on one core.*Ctrl-C"):
            sesp.Shape.polyline(v, 0.3)
    # a dense smooth curve is no warning
    phi = np.linspace(0, 3, 2000)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sesp.Shape.polyline(np.column_stack([np.cos(phi), np.sin(phi)]), 0.05)


@pytest.mark.slow
def test_ctrl_c_stops_a_slow_polyline():
    from subprocesses import interrupted

    code = (
        "import numpy as np, sesp, warnings; warnings.simplefilter('ignore'); "
        "v = np.random.default_rng(0).random((6000, 2)); print('start', flush=True); "
        "sesp.Shape.polyline(v, 0.3)"
    )
    rc, _, seconds = interrupted(code, after=1.0)
    assert rc != 0 and seconds < 5, (rc, seconds)


@pytest.mark.parametrize(
    "text", ["pi/0", "--1", ".", "e", "1e", "deg", "180 degrees", "pi/", "2pi/0.0"]
)
def test_bad_angle_strings_are_parameter_errors(text):
    with pytest.raises(sesp.ParameterError, match="psi"):
        sesp.Shape.sesp(2, text)


@pytest.mark.parametrize(
    ("d", "needle"),
    [
        ({"kind": "sesp", "psi": 1.0}, r"lacks \['n'\]"),
        ({"kind": "disk"}, r"lacks \['thickness'\]"),
        ({"kind": "disk", "thickness": 0.2, "radius": 5}, r"\['radius'\] are unknown"),
        ({"kind": "rod", "length": 1}, "lacks"),
        ({"kind": "polyline", "thickness": 0.1}, "vertices"),
        ({"n": 2, "psi": 1}, "kind = None"),
        ({"kind": "blob"}, "kind = 'blob'"),
        (5, "must be a table"),
    ],
)
def test_from_dict_names_the_missing_or_unknown_key(d, needle):
    with pytest.raises(sesp.ParameterError, match=needle):
        sesp.Shape.from_dict(d)


def test_polyline_vertices_must_be_real_numbers():
    with pytest.raises(sesp.ParameterError, match="complex"):
        sesp.Shape.polyline([[0, 0], [1, 1j]], 0.1)
    with pytest.raises(sesp.ParameterError, match="closed"):
        sesp.Shape.polyline([[0, 0], [1, 0]], 0.1, closed="no")
