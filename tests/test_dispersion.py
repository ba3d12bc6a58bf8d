"""Random sequential addition against known results, and the Configuration type."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import shapely
from scipy.spatial import cKDTree
from subprocesses import interrupted

import sesp
from reference import QUAD_SEGS

RSA_DISK_LIMIT = 0.547069  # Hinrichsen, Feder & Jøssang (1986); Torquato et al. (2006)


def candidate_pairs(conf: sesp.Configuration) -> np.ndarray:
    """Pairs whose origins are closer than the largest reach (periodic), by a k-d tree."""
    reach = 2 * max(s.bounding_radius for s in conf.shapes)
    tree = cKDTree(np.mod(conf.poses[:, :2], conf.box), boxsize=conf.box)
    return np.array(sorted(tree.query_pairs(reach)), dtype=np.int64).reshape(-1, 2)


def assert_no_overlaps(conf: sesp.Configuration) -> int:
    pairs = candidate_pairs(conf)
    for a in range(len(conf.shapes)):
        for b in range(len(conf.shapes)):
            sel = (conf.species[pairs[:, 0]] == a) & (conf.species[pairs[:, 1]] == b)
            p = pairs[sel]
            if len(p):
                hit = sesp.overlaps(
                    conf.shapes[a],
                    conf.poses[p[:, 0]],
                    conf.shapes[b],
                    conf.poses[p[:, 1]],
                    box=conf.box,
                )
                assert not hit.any(), p[hit][:5]
    return len(pairs)


@pytest.mark.slow
def test_disk_saturation_approaches_the_rsa_limit():
    """Coverage at large failure budgets, and its extrapolation in F^(-1/3): at
    saturation the acceptance rate falls as t^(-3/2) while the deficit falls as
    t^(-1/2) (Feder's law), so the deficit at stop goes as F^(-1/3)."""
    d = sesp.Shape.disk(0.5)
    budgets = [1e5, 1e6, 1e7]
    mean = []
    for f in budgets:
        phis = [
            sesp.disperse(d, 25, max_failures=f, seed=s, progress=False).packing_fraction
            for s in range(4)
        ]
        mean.append(np.mean(phis))
    assert mean[-1] >= 0.540
    assert mean[0] < mean[1] < mean[2] < RSA_DISK_LIMIT + 0.003
    slope, limit = np.polyfit([f ** (-1 / 3) for f in budgets], mean, 1)
    assert slope < 0
    assert abs(limit - RSA_DISK_LIMIT) < 0.005, limit


def test_disk_coverage_at_a_moderate_budget():
    c = sesp.disperse(sesp.Shape.disk(0.5), 25, max_failures=1e5, seed=3, progress=False)
    assert c.stop_reason == "saturated"
    assert 0.525 < c.packing_fraction < RSA_DISK_LIMIT
    assert_no_overlaps(c)


def test_closed_ring_places_like_its_outer_disk():
    """Equal rings cannot nest, so a ring (n=2, psi=0) is excluded exactly where a disk
    of its outer radius is: with the same seed the two runs make the same decisions
    (up to placements within the polyline tolerance, 1e-5, of touching)."""
    ring = sesp.Shape.sesp(2, 0, 0.1)
    disk = sesp.Shape.disk(1.05)
    a = sesp.disperse(ring, 30, max_failures=1e4, seed=5, progress=False)
    b = sesp.disperse(disk, 30, max_failures=1e4, seed=5, progress=False)
    assert abs(a.n - b.n) <= 1
    k = min(a.n, b.n) - 5
    assert np.allclose(a.poses[:k, :2], b.poses[:k, :2])
    cover = a.n * math.pi * 1.05**2 / 900
    assert cover == pytest.approx(b.packing_fraction, abs=0.005)


def test_no_pair_overlaps_in_a_dense_mixture():
    shapes = [
        sesp.Shape.sesp(2, math.pi, 0.1),
        sesp.Shape.sesp(0.5, 0, 0.15),
        sesp.Shape.sesp(8, math.pi / 2, 0.1),
    ]
    c = sesp.disperse(shapes, (14, 11), max_failures=3000, seed=2, progress=False)
    assert set(np.unique(c.species)) == {0, 1, 2}
    assert assert_no_overlaps(c) > 3 * c.n  # many close pairs were actually checked


def test_no_overlaps_by_shapely():
    """Independent check: shapely's buffer lies inside the exact thick polyline, so
    sesp's 'no overlap' must be shapely's too, periodic images included."""
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    c = sesp.disperse(s, 10, max_failures=3000, seed=8, progress=False)
    v = s.vertices
    base = shapely.LineString(v).buffer(s.thickness / 2, quad_segs=QUAD_SEGS)
    pairs = candidate_pairs(c)
    assert len(pairs) > c.n
    for i, j in pairs:
        xi, yi, ai = c.poses[i]
        xj, yj, aj = c.poses[j]
        d = np.array([xj - xi, yj - yi])
        d -= np.round(d / c.box) * c.box
        gi = shapely.affinity.rotate(base, ai, origin=(0, 0), use_radians=True)
        gj = shapely.affinity.translate(
            shapely.affinity.rotate(base, aj, origin=(0, 0), use_radians=True), *d
        )
        assert not gi.intersects(gj), (i, j)


def test_target_fraction_stops_at_the_first_particle_reaching_it():
    s = sesp.Shape.sesp(4, math.pi / 2, 0.2)
    c = sesp.disperse(s, 20, target_fraction=0.15, seed=1, progress=False)
    assert c.stop_reason == "target"
    assert c.packing_fraction >= 0.15
    assert c.packing_fraction - s.area / 400 < 0.15


def test_counts_and_budgets():
    shapes = [sesp.Shape.disk(0.3), sesp.Shape.disk(0.5)]
    c = sesp.disperse(shapes, 15, counts=[40, 20], seed=1)
    assert c.stop_reason == "counts" and list(c.counts) == [40, 20]
    c = sesp.disperse(shapes, 15, max_attempts=1000, max_failures=1e9, seed=1)
    assert c.stop_reason == "attempts" and c.attempts == 1000
    c1 = sesp.disperse(shapes, 15, max_failures=500, seed=4)
    c2 = sesp.disperse(shapes, 15, max_failures=500, seed=4)
    assert np.array_equal(c1.poses, c2.poses) and np.array_equal(c1.species, c2.species)
    assert np.all((c1.poses[:, :2] >= 0) & (c1.poses[:, :2] < 15))


@pytest.mark.parametrize(
    "kwargs,err,name",
    [
        ({"box": 0}, sesp.ParameterError, "box"),
        ({"box": (10, float("nan"))}, sesp.ParameterError, "box"),
        ({"box": 10, "target_fraction": 1.0}, sesp.ParameterError, "target_fraction"),
        ({"box": 10, "target_fraction": 0}, sesp.ParameterError, "target_fraction"),
        ({"box": 3}, sesp.BoxTooSmallError, "box"),
        ({"box": 10, "counts": [10_000]}, sesp.ParameterError, "counts"),
        ({"box": 10, "counts": [1, 2]}, sesp.ParameterError, "counts"),
        ({"box": 10, "counts": [-1]}, sesp.ParameterError, "counts"),
        ({"box": 10, "max_failures": 0}, sesp.ParameterError, "max_failures"),
        ({"box": 10, "max_attempts": 0.5}, sesp.ParameterError, "max_attempts"),
        # read as an 8 x 8 box before (issue #31)
        ({"box": "88"}, sesp.ParameterError, "box = '88' must be"),
        ({"box": [8, "8"]}, sesp.ParameterError, "box"),
        ({"box": 10, "counts": [2**64]}, sesp.ParameterError, r"counts\[0\]"),
        ({"box": 10, "counts": ["a"]}, sesp.ParameterError, r"counts\[0\] = 'a'"),
        ({"box": 10, "counts": True}, sesp.ParameterError, "counts = True"),
        ({"box": 10, "counts": [True]}, sesp.ParameterError, "counts"),
        ({"box": 10, "seed": True}, sesp.ParameterError, "seed"),
        # 3e10 semicircles fit: 4 TB of poses, refused before placing the first (it
        # grew by 20 MB/s)
        ({"box": 1e5}, sesp.ParameterError, r"box = \(100000, 100000\) .*at most"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, err, name):
    with pytest.raises(err, match=name):
        sesp.disperse(sesp.Shape.sesp(2, math.pi), **kwargs)


def test_parquet_round_trip_and_plot(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    shapes = [sesp.Shape.sesp(2, math.pi, 0.1), sesp.Shape.rod(0.8, 0.1)]
    c = sesp.disperse(shapes, (12, 9), max_failures=500, seed=6)
    path = c.write_parquet(tmp_path / "c.parquet")
    back = sesp.Configuration.read_parquet(path)
    assert np.array_equal(back.poses, c.poses) and np.array_equal(back.species, c.species)
    assert back.shapes == c.shapes and back.box == c.box
    assert back.provenance == c.provenance
    assert back.packing_fraction == pytest.approx(c.packing_fraction, rel=1e-15)
    assert back.provenance["sesp_version"] == sesp.__version__
    ax = c.plot()
    drawn = sum(len(coll.get_paths()) for coll in ax.collections)
    assert drawn > c.n  # every particle, plus the images of those on an edge
    with pytest.raises(sesp.ParameterError, match="species"):
        sesp.Configuration(c.poses, shapes[:1], c.box, c.species)


@pytest.mark.parametrize(
    ("poses", "needle"),
    [
        ([[1.0, float("nan"), 0.0]], r"poses\[0\] = \[1.0, nan, 0.0\]: every pose must be finite"),
        ([[1.0, 2.0, float("inf")]], "finite"),
        ([[1.0, 2.0 + 1j, 0.0]], "complex"),  # lost its imaginary part before
        ([["1", "2", "3"]], "real numbers"),
    ],
)
def test_a_configuration_refuses_poses_that_are_no_poses(poses, needle):
    with pytest.raises(sesp.ParameterError, match=needle):
        sesp.Configuration(poses, sesp.Shape.disk(0.5), 10)


def test_a_damaged_configuration_file_is_refused(tmp_path):
    # of 200 single-bit flips, 127 read back as silently different poses (one pose sum
    # was -9.5e294) and one raised a polars PanicException (issue #31)
    from damage import flip_bits

    c = sesp.disperse(sesp.Shape.sesp(2, math.pi), 12, max_failures=300, seed=2)
    data = c.to_parquet_bytes()
    counts = flip_bits(
        data,
        tmp_path / "flip.parquet",
        sesp.Configuration.read_parquet,
        lambda b: np.array_equal(b.poses, c.poses) and b.provenance == c.provenance,
    )
    # the rest hit bytes that hold no data (padding, statistics, the writer's name)
    assert counts["refused"] > 100, counts
    # a valid file whose poses lie far outside the box (written by hand)
    far = sesp.Configuration([[1e6, 0.0, 0.0]], sesp.Shape.disk(0.5), 10)
    far.write_parquet(tmp_path / "far.parquet")
    with pytest.raises(sesp.ParameterError, match="outside the box"):
        sesp.Configuration.read_parquet(tmp_path / "far.parquet")
    with pytest.raises(sesp.ParameterError, match="folder"):
        c.write_parquet(tmp_path / "missing" / "c.parquet")


CTRL_C = """
import sys, sesp
print("start", flush=True)
try:
    sesp.disperse(sesp.Shape.disk(0.01), 100, max_failures=10**15, progress=False)
except sesp.Interrupted as stop:
    c = stop.partial
    print("interrupted", c.n, c.stop_reason, flush=True)
    sys.exit(7)
"""


def test_ctrl_c_keeps_what_was_placed():
    rc, rest, waited = interrupted(CTRL_C)
    word, n, reason = rest.split()
    assert rc == 7 and word == "interrupted" and int(n) > 0 and reason == "interrupted"
    assert waited < 1.0, waited


def test_cli_disperse(tmp_path):
    out = tmp_path / "disp.parquet"
    png = tmp_path / "disp.png"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "sesp",
            "disperse",
            "--n",
            "2",
            "--psi",
            "180deg",
            "--box",
            "12",
            "--max-failures",
            "1e3",
            "--out",
            str(out),
            "--plot",
            str(png),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "stopped: saturated" in res.stdout and png.stat().st_size > 10_000
    c = sesp.Configuration.read_parquet(out)
    assert c.n > 20 and c.provenance["max_failures"] == 1000
