"""Property-based tests over the valid parameter space (hypothesis)."""

import math

import numpy as np
import pytest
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


# -- issue #31: fold-backs, damaged files, scenes of anything -----------------------------


@st.composite
def folded_polylines(draw):
    """Random polylines with fold-backs: a stretch walked back over exactly, to rounding
    (1e-12) or at a small angle (a spike), vertices repeated, and sometimes closed."""
    k = draw(st.integers(2, 6))
    v = [np.array(draw(st.tuples(st.floats(-1, 1), st.floats(-1, 1)))) for _ in range(k)]
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(v) - 1))
        j = draw(st.integers(0, len(v) - 1))
        kind = draw(st.sampled_from(["exact", "rounding", "spike", "repeat", "partway"]))
        if kind == "exact":  # walk back from vertex i to vertex j
            step = 1 if j >= i else -1
            v += [v[m].copy() for m in range(i, j + step, step)]
        elif kind == "rounding":
            v += [v[j] + np.array([0.0, 1e-12]), v[i].copy()]
        elif kind == "spike":
            ang = draw(st.floats(1e-6, 0.2))
            d = v[i] - v[-1]
            c, s = math.cos(ang), math.sin(ang)
            v += [v[i].copy(), v[-1] + np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])]
        elif kind == "repeat":
            v.insert(i, v[i].copy())
        else:  # back part of the way along the last segment
            f = draw(st.floats(0.05, 1.5))
            v.append(v[-1] + f * (v[-2] - v[-1]) if len(v) > 1 else v[-1])
    closed = draw(st.booleans()) and len(v) > 2
    t = draw(st.floats(0.02, 0.3))
    return np.array(v), t, closed


@settings(max_examples=80, deadline=None)
@given(folded_polylines())
def test_folded_polylines_match_an_independent_union(case):
    from reference import moments, thick_polyline

    v, t, closed = case
    s = sesp.Shape.polyline(v, t, closed=closed)
    area, centroid, inertia = moments(thick_polyline(v, t, closed, quad_segs=512))
    # shapely's chords (512 a quarter turn) and its buffer's own input simplification
    # (features below 1 % of the distance, e.g. a 1e-12 offset) move its answer by
    # ~1e-7 of the area; sesp's band for collinear sides by 1e-9
    assert s.area == pytest.approx(area, rel=2e-6, abs=1e-9)
    np.testing.assert_allclose(s.centroid, centroid, atol=2e-6 * (1 + np.abs(v).max()))
    assert s.inertia == pytest.approx(inertia, rel=1e-5, abs=1e-9)


def _readers(tmp):
    """Every reader of a file sesp writes, with a small file of its kind."""
    from sesp.packing import _read_checkpoint
    from sesp.study import read_task

    arc = sesp.Shape.sesp(2, math.pi, 0.2)
    conf = sesp.disperse(arc, 9, max_failures=100, seed=0)
    pair = sesp.pairwise(arc, 2000, keep="all")
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    ck = tmp / "run.ckpt"
    run = sesp.pack(disks, [8, 8], phi_max=0.2, checkpoint=ck, progress=False)
    scene = sesp.Scene("pairwise", [arc], observables=["excluded_area"], accuracy={"samples": 500})
    task = sesp.scene.run_replica(scene, 0).to_bytes()
    conf.write_gsd(tmp / "c.gsd")
    params = run.parameters
    params = {k: v for k, v in params.items() if k != "seconds"}
    return {
        "configuration": (conf.to_parquet_bytes(), sesp.Configuration.read_parquet),
        "pairwise": (pair.to_parquet_bytes(), sesp.PairResult.read_parquet),
        "gsd": ((tmp / "c.gsd").read_bytes(), sesp.exchange.read_gsd),
        "checkpoint": (ck.read_bytes(), lambda p: _read_checkpoint(p, params, disks)),
        "task": (task, read_task),
        "scene": (scene.to_toml().encode(), lambda p: sesp.Scene.from_toml(p).validate()),
    }


_READERS: dict = {}


@settings(max_examples=120, deadline=None)
@given(
    st.sampled_from(["configuration", "pairwise", "gsd", "checkpoint", "task", "scene"]),
    st.one_of(
        st.tuples(st.just("flip"), st.integers(0, 2**40), st.integers(1, 4)),
        st.tuples(st.just("cut"), st.integers(0, 2**40), st.just(0)),
        st.tuples(st.just("random"), st.binary(max_size=600), st.just(0)),
    ),
)
def test_every_reader_gives_the_data_or_a_sesp_error(tmp_path_factory, kind, damage):
    from damage import flipped

    if not _READERS:
        _READERS.update(_readers(tmp_path_factory.mktemp("readers")))
    data, read = _READERS[kind]
    how, arg, count = damage
    if how == "flip":
        rng = np.random.default_rng(arg)
        bad = data
        for bit in rng.integers(0, 8 * len(data), count):
            bad = flipped(bad, int(bit))
    elif how == "cut":
        bad = data[: arg % max(len(data), 1)]
    else:
        bad = arg
    path = tmp_path_factory.mktemp("damaged") / f"file.{kind}"
    path.write_bytes(bad)
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            read(path)
        except sesp.SespError:
            pass  # refused: fine. Anything else propagates and fails the test.


toml_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**70), 2**70)
    | st.floats(allow_nan=True)
    | st.text(max_size=8),
    lambda inner: (
        st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3)
    ),
    max_leaves=6,
)
scene_keys = st.sampled_from(
    [
        "protocol",
        "shapes",
        "counts",
        "observables",
        "box",
        "target_fraction",
        "stiffness",
        "relaxer",
        "friction",
        "rotation",
        "preset",
        "accuracy",
        "seed",
        "replicas",
        "name",
    ]
)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(["pairwise", "dispersion", "packing"]),
    st.dictionaries(scene_keys, toml_values, max_size=6),
    st.dictionaries(st.sampled_from(list(sesp.scene.ACCURACY_KNOBS)), toml_values, max_size=3),
    st.sampled_from(
        [
            [{"kind": "disk", "thickness": 1.0}],
            [{"kind": "sesp", "n": 2, "psi": 3.14}],
            [{"kind": "disk", "radius": 1.0}],
            [{"kind": "sesp", "n": "2", "psi": 1}],
            [],
        ]
    ),
)
def test_random_scenes_validate_or_name_the_problem(protocol, fields, knobs, shapes):
    # whatever a TOML file holds, a scene is built and validated or refused with a
    # ParameterError: never a TypeError, a KeyError or a ZeroDivisionError (issue #31)
    d = {"protocol": protocol, "shapes": shapes, "observables": ["gofr"]}
    d.update(fields)
    if knobs:
        d["accuracy"] = knobs
    try:
        scene = sesp.Scene.from_dict(d)
        scene.validate()
        scene.stages(), scene.until(), scene.effects()
    except sesp.ParameterError:
        pass
