"""Pairwise Monte Carlo against known excluded areas, and its API.

Tolerances: a Monte Carlo estimate is compared with an exact value within 4 of its
standard errors (a false alarm in 1 of ~16 000 runs per check; with fixed seeds the
tests are deterministic anyway). The shape's polyline is within 1e-5 of the exact
curve, which moves A_ex by < 1e-4 relative, below the statistical error at 1e6 samples
(~5e-4 relative).
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import polars as pl
import pytest
import shapely
from scipy.special import gamma
from subprocesses import interrupted, outputs_by_threads

import sesp
from reference import exact_curve


def convex_a_ex(area: float, perimeter: float) -> float:
    """Excluded area of two identical convex bodies averaged over orientation."""
    return 2 * area + perimeter**2 / (2 * math.pi)


def thick_ring_outer(n: float, t: float) -> tuple[float, float]:
    """Area and perimeter of the outer outline of the exact Lamé ring |x|^n+|y|^n=1
    thickened by t: the parallel body at distance t/2 (Steiner's formula)."""
    area = 4 * gamma(1 + 1 / n) ** 2 / gamma(1 + 2 / n)
    pts, _ = exact_curve(n, 0.0, 200_000)
    closed = np.vstack([pts, pts[:1]])
    perim = float(np.hypot(*np.diff(closed, axis=0).T).sum())
    r = t / 2
    return area + perim * r + math.pi * r * r, perim + 2 * math.pi * r


def within(result: sesp.PairResult, exact: float, k: float = 4.0) -> bool:
    return abs(result.excluded_area - exact) < k * result.excluded_area_stderr


@pytest.mark.parametrize("n", [1.0, 2.0, 4.0])
def test_closed_convex_rings(n):
    """Two identical closed convex rings overlap iff their filled outlines do."""
    t = 0.1
    a, p = thick_ring_outer(n, t)
    exact = convex_a_ex(a, p)
    if n == 2.0:
        assert exact == pytest.approx(4 * math.pi * 1.05**2, rel=1e-9)  # 13.8544
    r = sesp.pairwise(sesp.Shape.sesp(n, 0, t), 1_000_000, seed=11, keep="none")
    assert within(r, exact), (r.excluded_area, r.excluded_area_stderr, exact)
    assert r.excluded_area_stderr / exact < 1e-3


def test_rods():
    length, t = 1.5, 0.2
    area = length * t + math.pi * t * t / 4
    perim = 2 * length + math.pi * t
    r = sesp.pairwise(sesp.Shape.rod(length, t), 1_000_000, seed=5, keep="none")
    assert within(r, convex_a_ex(area, perim))


def test_two_different_disks():
    r = sesp.pairwise(sesp.Shape.disk(0.3), 1_000_000, other=sesp.Shape.disk(0.7), keep="none")
    assert within(r, math.pi * (0.3 + 0.7) ** 2)
    assert r.reach == pytest.approx(1.0)


def test_stratified_is_unbiased_and_tighter():
    s = sesp.Shape.sesp(2, 0, 0.1)
    exact = 4 * math.pi * 1.05**2
    rnd = sesp.pairwise(s, 500_000, seed=2, keep="none")
    st = sesp.pairwise(s, 500_000, seed=2, keep="none", sampler="stratified")
    assert within(st, exact) and within(rnd, exact)
    assert st.excluded_area_stderr < 0.6 * rnd.excluded_area_stderr


def test_stratified_error_bar_is_honest():
    """The spread of 12 independent stratified estimates matches their error bar."""
    s = sesp.Shape.disk(0.5)
    runs = [
        sesp.pairwise(s, 8 * 4096, seed=k, keep="none", sampler="stratified") for k in range(12)
    ]
    a = np.array([r.excluded_area for r in runs])
    e = np.array([r.excluded_area_stderr for r in runs])
    ratio = a.std(ddof=1) / e.mean()
    # the sample sd of 12 normals is within a factor ~1.6 of the truth 99 % of the time
    assert 0.55 < ratio < 1.7, ratio
    assert abs(a.mean() - math.pi) < 4 * e.mean() / math.sqrt(len(a))


def hull_a_ex(s: sesp.Shape) -> float:
    rings = s.outline()
    hull = shapely.MultiPoint(np.vstack(rings)).convex_hull
    return convex_a_ex(hull.area, hull.length)


@pytest.mark.parametrize("n,psi", [(2, math.pi), (0.5, 0.0), (4, math.pi / 2)])
def test_non_convex_below_hull(n, psi):
    s = sesp.Shape.sesp(n, psi, 0.1)
    r = sesp.pairwise(s, 400_000, seed=3, keep="none")
    assert r.excluded_area + 4 * r.excluded_area_stderr < hull_a_ex(s)
    assert r.excluded_area > 2 * s.area  # overlapping includes every placement on top


def symmetric_z(table: pl.DataFrame) -> float:
    """Largest |z| between A_ex(dtheta) and A_ex(-dtheta) bins."""
    a = table["excluded_area"].to_numpy()
    e = table["stderr"].to_numpy()
    b, eb = a[::-1], e[::-1]
    return float(np.max(np.abs(a - b) / np.hypot(e, eb)))


def test_orientation_profile_symmetry():
    """Shapes symmetric about the x axis: A_ex(dtheta) = A_ex(-dtheta), also for two
    different shapes (mirror y -> -y maps one placement to the other)."""
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    o = sesp.Shape.sesp(8, math.pi / 2, 0.2)
    for other in (None, o):
        r = sesp.pairwise(s, 1_000_000, seed=4, other=other, keep="none")
        t = r.excluded_area_by_orientation(36)
        assert len(t) == 36
        assert symmetric_z(t) < 4.5
        # the bins' mean is the total (equal bins, equal expected counts)
        w = t["samples"].to_numpy()
        assert np.sum(t["excluded_area"].to_numpy() * w) / w.sum() == pytest.approx(
            r.excluded_area, rel=1e-12
        )
    # and the profile is not flat for a half ring: parallel halves nest
    assert t["excluded_area"].max() - t["excluded_area"].min() > 10 * t["stderr"].max()


def test_radial_profile():
    r = sesp.pairwise(sesp.Shape.disk(0.5), 500_000, seed=1, keep="none")
    t = r.allowed_fraction_by_radius(10)
    f = t["allowed_fraction"].to_numpy()
    rr = t["r"].to_numpy()
    # disks of radius 0.5: overlap iff r < 1 = reach: nothing allowed inside
    assert np.all(f[rr < 1.0] == 0.0)
    assert t["samples"].sum() == pytest.approx(0.25 * math.pi * r.samples, rel=0.01)


def test_binning_from_table_matches_histograms():
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    r = sesp.pairwise(s, 100_000, seed=9, keep="all")
    assert len(r.table) == 100_000
    assert r.table["overlap"].sum() == r.overlaps
    # 7 does not divide 720: counted from the table; 8 does: from the histogram
    t7 = r.excluded_area_by_orientation(7)
    assert t7["samples"].sum() == 100_000
    w = t7["samples"].to_numpy()
    assert np.sum(t7["excluded_area"].to_numpy() * w) / w.sum() == pytest.approx(
        r.excluded_area, rel=1e-12
    )
    hist = r.excluded_area_by_orientation(8)["samples"].to_numpy()
    d = r.table["dtheta"].to_numpy()
    from_table, _ = np.histogram(d, np.linspace(0, 2 * math.pi, 9))
    assert np.array_equal(hist, from_table)
    none = sesp.pairwise(s, 10_000, keep="none")
    assert none.table is None
    with pytest.raises(sesp.ParameterError, match="bins"):
        none.excluded_area_by_orientation(7)


def test_keep_allowed_holds_only_allowed():
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    r = sesp.pairwise(s, 50_000, seed=1)
    t = r.table
    assert len(t) == 50_000 - r.overlaps
    assert not t["overlap"].any()
    # spot-check verdicts with the narrow phase
    poses = t.head(500).select("x", "y", "dtheta").to_numpy()
    assert not sesp.overlaps(s, (0, 0, 0), s, poses).any()
    assert t["dtheta"].min() >= 0 and t["dtheta"].max() < 2 * math.pi
    h = r.half_width
    assert t["x"].abs().max() <= h and t["y"].abs().max() <= h


def test_seeds_agree_within_errors_and_repeat():
    s = sesp.Shape.sesp(0.5, math.pi, 0.1)
    a = sesp.pairwise(s, 300_000, seed=1, keep="none")
    b = sesp.pairwise(s, 300_000, seed=2, keep="none")
    a2 = sesp.pairwise(s, 300_000, seed=1, keep="none")
    assert a.excluded_area != b.excluded_area
    assert abs(a.excluded_area - b.excluded_area) < 4 * math.hypot(
        a.excluded_area_stderr, b.excluded_area_stderr
    )
    assert a.overlaps == a2.overlaps


def test_half_width_does_not_change_the_answer():
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    a = sesp.pairwise(s, 400_000, seed=1, keep="none")
    b = sesp.pairwise(s, 400_000, seed=1, keep="none", half_width=1.5 * a.reach)
    assert b.half_width == pytest.approx(1.5 * a.reach)
    assert abs(a.excluded_area - b.excluded_area) < 4 * math.hypot(
        a.excluded_area_stderr, b.excluded_area_stderr
    )


DETERMINISM = """
import hashlib, sesp
r = sesp.pairwise(sesp.Shape.sesp(2, 3.0, 0.1), 300_001, seed=7, keep="all")
t = r.table
h = hashlib.sha256()
for c in ("x", "y", "dtheta", "overlap"):
    h.update(t[c].to_numpy().tobytes())
print(sesp.num_threads(), r.overlaps, repr(r.excluded_area), h.hexdigest())
"""


def test_same_result_on_one_and_two_threads():
    out = outputs_by_threads(DETERMINISM)
    assert out[0][0] == "1" and out[1][0] == "2"
    assert out[0][1:] == out[1][1:]


def test_parquet_round_trip(tmp_path):
    s = sesp.Shape.sesp(4, "90deg", 0.15)
    r = sesp.pairwise(s, 20_000, seed=3, other=sesp.Shape.disk(0.2))
    path = r.write_parquet(tmp_path / "pair.parquet")
    meta = pl.read_parquet_metadata(path)
    assert '"seed": 3' in meta["sesp"] and sesp.__version__ in meta["sesp"]
    back = sesp.PairResult.read_parquet(path)
    assert back.excluded_area == r.excluded_area
    assert back.shape == s and back.other == sesp.Shape.disk(0.2)
    assert back.table.equals(r.table)
    assert back.excluded_area_by_orientation(12).equals(r.excluded_area_by_orientation(12))
    assert back.allowed_fraction_by_radius(12).equals(r.allowed_fraction_by_radius(12))
    none = sesp.pairwise(s, 5_000, keep="none")
    back = sesp.PairResult.read_parquet(none.write_parquet(tmp_path / "none.parquet"))
    assert back.table is None or len(back.table) == 0
    assert back.excluded_area == none.excluded_area


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"samples": 0}, "samples"),
        ({"samples": -5}, "samples"),
        ({"samples": 1.5}, "samples"),
        ({"samples": "many"}, "samples"),
        ({"samples": True}, "samples"),
        ({"samples": 1000, "half_width": 0.5}, "half_width"),
        ({"samples": 1000, "half_width": float("nan")}, "half_width"),
        # A_ex was NaN without an error (issue #31)
        ({"samples": 1000, "half_width": 1e300}, r"half_width = 1e\+?300 is out of range"),
        ({"samples": 1000, "keep": ["all"]}, "keep"),
        ({"samples": 1000, "keep": "some"}, "keep"),
        ({"samples": 1000, "sampler": "sobol"}, "sampler"),
        ({"samples": 1000, "sampler": "stratified"}, "samples"),
        ({"samples": 1000, "seed": -1}, "seed"),
        ({"samples": 1000, "progress": "yes"}, "progress"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(sesp.ParameterError, match=name):
        sesp.pairwise(sesp.Shape.sesp(2, math.pi), **kwargs)


def test_samples_accepts_whole_floats():
    r = sesp.pairwise(sesp.Shape.disk(0.5), 1e4, keep="none")
    assert r.samples == 10_000


def test_progress_callback_and_interrupt():
    seen = []
    s = sesp.Shape.disk(0.5)
    sesp.pairwise(s, 600_000, keep="none", progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (600_000, 600_000)
    assert all(a[0] < b[0] for a, b in zip(seen, seen[1:], strict=False))

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sesp.pairwise(s, 10_000_000, keep="none", progress=stop)


CTRL_C = """
import sys, time, sesp
print("start", flush=True)
t0 = time.perf_counter()
try:
    sesp.pairwise(sesp.Shape.sesp(2, 3.0, 0.1), 10**11, keep="none", progress=False)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(7)
"""


def test_ctrl_c_stops_within_a_second():
    rc, rest, waited = interrupted(CTRL_C)
    assert rc == 7 and rest.strip() == "interrupted"
    assert waited < 1.0, waited


def test_cli_pair(tmp_path):
    out = tmp_path / "pair.parquet"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "sesp",
            "pair",
            "--n",
            "2",
            "--psi",
            "180deg",
            "--samples",
            "1e5",
            "--out",
            str(out),
            "--quiet",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    line = res.stdout.strip()
    assert line.startswith("A_ex = ") and str(out) in line and "100,000" in line
    back = sesp.PairResult.read_parquet(out)
    assert back.samples == 100_000 and back.shape.params["psi"] == pytest.approx(math.pi)
    bad = subprocess.run(
        [sys.executable, "-m", "sesp", "pair", "--n", "2", "--psi", "180deg", "--samples", "0"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode == 2 and "samples" in bad.stderr


def test_keep_none_streams_without_memory_per_sample():
    # 1e15 samples with keep="none" aborted the interpreter (a per-chunk list of 2 TB):
    # now the run starts at once, its counts summed as they come; stopped after a batch
    s = sesp.Shape.sesp(2, math.pi)
    calls = []

    def stop(done, total):
        calls.append((done, total))
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sesp.pairwise(s, 1e15, keep="none", progress=stop)
    assert calls == [(64 * 4096, 10**15)]


def test_samples_that_cannot_be_kept_are_refused_with_the_estimate():
    s = sesp.Shape.sesp(2, math.pi)
    with pytest.raises(sesp.ParameterError, match=r"samples = 1000000000000000 .* B each"):
        sesp.pairwise(s, 1e15, keep="all")
    with pytest.raises(sesp.ParameterError, match='keep="none" keeps none'):
        sesp.pairwise(s, 1e15, keep="allowed")


def test_stratified_error_bar_from_the_summed_chunks():
    # the chunk counts are summed, not kept: the error bar is the one of their spread
    s = sesp.Shape.sesp(2, math.pi)
    r = sesp.pairwise(s, 16 * 4096 + 100, seed=4, keep="none", sampler="stratified")
    chunks, total, squares = r._chunk_stats
    assert chunks == 16 and total <= r.overlaps
    k = chunks
    spread = (k * squares - total**2) / (k - 1)
    p = r.overlaps / r.samples
    want = r.square_area * math.sqrt(spread + 100 * p * (1 - p)) / r.samples
    assert r.excluded_area_stderr == pytest.approx(want, rel=1e-12)


def test_a_damaged_pairwise_file_is_refused(tmp_path):
    # of 200 single-bit flips, 185 went undetected (issue #31): now every one is refused
    # or reads back the same result
    from damage import flip_bits

    r = sesp.pairwise(sesp.Shape.sesp(2, math.pi), 3000, seed=1, keep="all")
    data = r.to_parquet_bytes()
    counts = flip_bits(
        data,
        tmp_path / "flip.parquet",
        sesp.PairResult.read_parquet,
        lambda b: b.table.equals(r.table) and b.excluded_area == r.excluded_area,
    )
    assert counts["refused"] >= 190, counts
    (tmp_path / "junk.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(sesp.ParameterError, match="junk.parquet"):
        sesp.PairResult.read_parquet(tmp_path / "junk.parquet")
    with pytest.raises(sesp.ParameterError, match="is not a file"):
        sesp.PairResult.read_parquet(tmp_path / "missing.parquet")
