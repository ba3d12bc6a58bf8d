"""g(r), SODA tables and maps against freud, scipy and known structure."""

from __future__ import annotations

import math

import numpy as np
import polars as pl
import pytest
from scipy import stats
from subprocesses import outputs_by_threads

import sesp
from sesp import analysis

freud = pytest.importorskip("freud")


@pytest.fixture(scope="module")
def disks():
    return sesp.disperse(sesp.Shape.disk(0.5), 40, max_failures=2e4, seed=1, progress=False)


def test_gofr_matches_freud(disks):
    c = disks
    g = analysis.gofr(c, r_max=8, bins=160)
    box = freud.box.Box.square(40)
    pts = np.column_stack([c.poses[:, :2] - 20, np.zeros(c.n)]).astype(np.float32)
    rdf = freud.density.RDF(160, 8, normalization_mode="finite_size").compute((box, pts))
    # compare as ordered-pair counts: freud bins float32 distances, so a pair within a
    # float32 rounding of a bin edge may land in the neighbouring bin (2 ordered pairs)
    norm = c.n * (c.n - 1) / c.box_area * math.pi * np.diff(np.linspace(0, 8, 161) ** 2)
    ours = np.rint(g["g"].to_numpy() * norm)
    theirs = np.rint(rdf.rdf * norm)
    assert np.abs(ours - theirs).max() <= 4
    assert abs(ours.sum() - theirs.sum()) <= 4
    assert ours.sum() > 100_000


def test_ideal_gas_is_flat():
    rng = np.random.default_rng(0)
    poses = np.column_stack([rng.uniform(0, 50, 4000), rng.uniform(0, 50, 4000), np.zeros(4000)])
    c = sesp.Configuration(poses, sesp.Shape.disk(0.1), 50)
    g = analysis.gofr(c, r_max=10, bins=20)
    norm = c.n * (c.n - 1) / c.box_area * math.pi * np.diff(np.linspace(0, 10, 21) ** 2)
    z = (g["g"].to_numpy() - 1) / np.sqrt(1 / norm)  # Poisson error of each bin
    assert np.abs(z[2:]).max() < 4.5


def test_hard_disks_have_no_pairs_inside_contact(disks):
    g = analysis.gofr(disks, r_max=4, bins=80)
    assert g.filter(pl.col("r_hi") <= 1.0)["g"].max() == 0.0
    assert g.filter(pl.col("r_lo") >= 1.0).head(2)["g"].min() > 1.0  # contact peak


def test_gofr_of_frames_has_errors():
    s = sesp.Shape.disk(0.5)
    frames = [sesp.disperse(s, 20, max_failures=2000, seed=k, progress=False) for k in range(4)]
    g = analysis.gofr(frames, r_max=5, bins=25)
    assert np.isfinite(g["stderr"].to_numpy()[-5:]).all()
    assert g["g"].to_numpy()[-5:].mean() == pytest.approx(1.0, abs=0.05)


def test_gofr_of_pairwise_is_the_allowed_fraction():
    r = sesp.pairwise(sesp.Shape.disk(0.5), 200_000, keep="none")
    g = analysis.gofr(r, bins=20)
    assert g.filter(pl.col("r_hi") <= 1.0)["g"].max() == 0.0


def test_soda_table_geometry(disks):
    t = analysis.soda(disks, r_max=2.0)
    assert set(t.columns) == {"i", "j", "x", "y", "dtheta"}
    r = np.hypot(t["x"].to_numpy(), t["y"].to_numpy())
    assert r.min() >= 1.0 - 1e-9 and r.max() < 2.0
    # every pair appears in both orders
    assert len(t) % 2 == 0
    ij = set(zip(t["i"].to_list(), t["j"].to_list(), strict=True))
    assert all((j, i) in ij for i, j in list(ij)[:200])


def test_soda_of_pairwise_ring_and_semicircle():
    t = 0.1
    ring = sesp.pairwise(sesp.Shape.sesp(2, 0, t), 400_000, seed=1, keep="all")
    contact = 2 * (1 + t / 2)
    s = analysis.soda(ring, r_max=1.4 * ring.reach)
    r = np.hypot(s["x"].to_numpy(), s["y"].to_numpy())
    assert len(r) > 10_000 and r.min() >= contact - 1e-4
    # beyond contact every placement is allowed, in every orientation
    tab = ring.table
    far = tab.filter(pl.col("x") ** 2 + pl.col("y") ** 2 >= (contact + 1e-4) ** 2)
    assert not far["overlap"].any()
    counts, _ = np.histogram(s["dtheta"].to_numpy(), np.linspace(0, 2 * math.pi, 13))
    assert counts.min() > 0.8 * counts.mean()

    semi = sesp.pairwise(sesp.Shape.sesp(2, math.pi, t), 1_000_000, seed=2)
    s = analysis.soda(semi)
    # a copy shifted back along -x nests behind the reference once its tips clear
    # (shift > ~0.45 for t = 0.1: the tips slide along each other before that)
    behind = s.filter((pl.col("x") < -0.5) & (pl.col("x") > -0.9) & (pl.col("y").abs() < 0.1))
    assert len(behind) > 100  # nesting behind the reference particle is allowed ...
    d = behind["dtheta"].to_numpy()
    assert np.cos(d).min() > 0.9  # ... only in (almost) the same orientation


def test_orientation_map_against_scipy():
    rng = np.random.default_rng(3)
    x, y = rng.uniform(-1, 1, 20_000), rng.uniform(-1, 1, 20_000)
    t = np.mod(rng.vonmises(1.0, 2.0, 20_000), 2 * math.pi)
    table = pl.DataFrame({"x": x, "y": y, "dtheta": t})
    m = analysis.orientation_map(table, extent=(-1, 1, -1, 1), pixels=(20, 10), radius=0.15)
    assert m.values.shape == (10, 20)
    for iy, ix in [(0, 0), (5, 7), (9, 19), (3, 12)]:
        px, py = -1 + (ix + 0.5) * 0.1, -1 + (iy + 0.5) * 0.2
        near = np.hypot(x - px, y - py) < 0.15
        assert m.count[iy, ix] == near.sum()
        assert m.values[iy, ix] == pytest.approx(stats.circmean(t[near]), abs=1e-9)
        sigma = stats.circstd(t[near])
        sigma_u = math.sqrt(-2 * math.log(math.sqrt(math.pi / (4 * near.sum()))))
        assert m.saturation[iy, ix] == pytest.approx(1 - min(sigma / sigma_u, 1), abs=1e-9)


def test_orientation_map_extremes_and_density_mean():
    rng = np.random.default_rng(4)
    x, y = rng.uniform(-1, 1, 50_000), rng.uniform(-1, 1, 50_000)
    same = pl.DataFrame({"x": x, "y": y, "dtheta": np.full(50_000, 1.0)})
    m = analysis.orientation_map(same, extent=(-1, 1, -1, 1), pixels=40, radius=0.1)
    assert np.allclose(m.saturation[m.count >= 2], 1.0)
    assert np.allclose(m.values[m.count >= 1], 1.0)
    rand = pl.DataFrame({"x": x, "y": y, "dtheta": rng.uniform(0, 2 * math.pi, 50_000)})
    m = analysis.orientation_map(rand, extent=(-1, 1, -1, 1), pixels=40, radius=0.1)
    assert m.saturation.mean() < 0.1
    d = analysis.density_map(rand, extent=(-1, 1, -1, 1), pixels=40, radius=0.1)
    assert d.values.mean() == pytest.approx(1.0, rel=1e-12)


def test_bad_input_names_the_parameter(disks):
    with pytest.raises(sesp.ParameterError, match="r_max"):
        analysis.gofr(disks, r_max=30)
    with pytest.raises(sesp.ParameterError, match="bins"):
        analysis.gofr(disks, bins=0)
    with pytest.raises(sesp.ParameterError, match="data"):
        analysis.gofr([1, 2])
    with pytest.raises(sesp.ParameterError, match="radius"):
        analysis.density_map(analysis.soda(disks, 2.0), radius=-1)
    with pytest.raises(sesp.ParameterError, match="keep"):
        analysis.soda(sesp.pairwise(sesp.Shape.disk(0.5), 1000, keep="none"))


def test_figures_render(tmp_path, disks):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    semi = sesp.Shape.sesp(2, math.pi, 0.1)
    r = sesp.pairwise(semi, 200_000, seed=1)
    table = analysis.soda(r)
    ax = sesp.plot.soda(table, shape=semi)
    assert ax.get_xlabel().startswith("x / curve half-width")
    ax.figure.savefig(tmp_path / "soda.png")
    fig = sesp.plot.decomposed_soda(
        analysis.orientation_map(table, pixels=100),
        analysis.density_map(table, pixels=100),
        shape=semi,
    )
    fig.savefig(tmp_path / "maps.png")
    ax = sesp.plot.gofr(
        [analysis.gofr(disks, 5, 50), analysis.gofr(r, bins=48)], labels=["RSA", "pairwise"]
    )
    ax.figure.savefig(tmp_path / "gofr.png")
    plt.close("all")
    assert all((tmp_path / f).stat().st_size > 5000 for f in ("soda.png", "maps.png", "gofr.png"))


THREADS = """
import hashlib, math, sesp
from sesp import analysis
c = sesp.disperse(sesp.Shape.sesp(2, math.pi, 0.1), 30, max_failures=3000, seed=1,
                  progress=False)
t = analysis.soda(c, 3.0)
m = analysis.orientation_map(t, pixels=64)
h = hashlib.sha256()
for col in ("i", "j", "x", "y", "dtheta"):
    h.update(t[col].to_numpy().tobytes())
h.update(m.values.tobytes())
h.update(analysis.gofr(c, 10, 50)["g"].to_numpy().tobytes())
print(sesp.num_threads(), h.hexdigest())
"""


def test_same_output_on_one_and_two_threads():
    out = outputs_by_threads(THREADS)
    assert [o[0] for o in out] == ["1", "2"] and out[0][1] == out[1][1]


def test_rcm_of_bidisperse_disks_uses_the_analytic_mean_excluded_area(tmp_path):
    """⟨A_ex⟩ of a 50:50 mixture of disks r = 0.5, 0.7 is Σ x_a x_b π(r_a + r_b)² =
    (π/4)(1 + 2·1.2² + 1.4²) = 4.5867; the Monte Carlo value (10⁶ samples per pair,
    relative error ~1e-3) must match it within 4σ, and ρ·⟨A_ex⟩ follows."""
    import matplotlib

    matplotlib.use("Agg")
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    run = sesp.pack(disks, [16, 16], seed=1, progress=False)
    t = sesp.analysis.rcm(run)
    exact = np.pi / 4 * (1 + 2 * 1.2**2 + 1.4**2)
    aex = t["excluded_area"][0]
    assert abs(aex - exact) < 4 * 2.5e-3 * exact, aex
    assert np.allclose(t["rho_aex"], t["number_density"] * aex)
    assert t["is_rlp"].sum() == 1 and t["is_rcp"].sum() == 1
    given = sesp.analysis.rcm(run, excluded_area=exact)
    assert given["rho_aex"][0] == pytest.approx(given["number_density"][0] * exact)
    ax = sesp.plot.rcm(t, labels=["disks"])
    ax.figure.savefig(tmp_path / "rcm.png")
    assert len(ax.lines) == 4  # the run, RLP, RCP, and the model's line
    with pytest.raises(sesp.errors.ParameterError, match="excluded_area"):
        sesp.analysis.rcm(run, excluded_area=-1.0)


def test_critical_fractions_table_and_figure(tmp_path):
    """Replicas of one shape are averaged (mean and standard error of the mean), RLP over
    the replicas where a rigid cluster spanned; one row per shape; the figure draws."""
    import matplotlib

    matplotlib.use("Agg")
    shapes = [sesp.Shape.sesp(2, 0.0, thickness=0.3), sesp.Shape.sesp(4, 0.0, thickness=0.3)]
    runs = [sesp.pack(s, 12, seed=k, progress=False) for s in shapes for k in (0, 1)]
    t = sesp.analysis.critical_fractions(runs)
    assert t["replicas"].to_list() == [2, 2] and t["n"].to_list() == [2.0, 4.0]
    rcp = [r.rcp for r in runs[:2]]
    assert t["rcp"][0] == pytest.approx(np.mean(rcp))
    assert t["rcp_stderr"][0] == pytest.approx(np.std(rcp, ddof=1) / np.sqrt(2))
    # closed n = 2 rings pack like disks of their outer radius: hull fraction ~0.8-0.9
    hull = t["rcp"][0] / shapes[0].area * np.pi * 1.15**2
    assert 0.75 < hull < 0.95, hull
    ax = sesp.plot.critical_fractions(t)
    ax.figure.savefig(tmp_path / "critical.png")
    with pytest.raises(sesp.errors.ParameterError, match="one SeSP"):
        sesp.analysis.critical_fractions([sesp.pack(sesp.Shape.disk(0.5), 12, progress=False)])


def test_pair_placements_draws_only_allowed_non_overlapping_placements(tmp_path):
    """The pairwise picture: the fixed particle plus `count` placements, each of which
    is an allowed (non-overlapping) sample of the run."""
    import matplotlib

    matplotlib.use("Agg")
    semi = sesp.Shape.sesp(2, np.pi, 0.1)
    r = sesp.pairwise(semi, 20_000, seed=2)
    ax = sesp.plot.pair_placements(r, count=10)
    assert len(ax.patches) == 11  # ten placements and the reference
    ax.figure.savefig(tmp_path / "pairs.png")
    allowed = r.table.filter(~r.table["overlap"])
    assert not sesp.overlaps(
        semi, (0, 0, 0), semi, allowed.select("x", "y", "dtheta").to_numpy()[:200]
    ).any()
    with pytest.raises(sesp.errors.ParameterError, match="keep='none'"):
        sesp.plot.pair_placements(sesp.pairwise(semi, 1000, keep="none"))
