"""`sesp study`: the artefacts of a (one-shape) quick study and their schema."""

from __future__ import annotations

import json
import math

import polars as pl
import pytest

import sesp
from sesp.study import QUICK, packing_count, scenes

SCHEMA = {
    "pairwise": {
        "n",
        "psi",
        "thickness",
        "replica",
        "seed",
        "excluded_area",
        "excluded_area_stderr",
        "samples",
        "seconds",
    },
    "dispersion": {
        "n",
        "psi",
        "thickness",
        "replica",
        "packing_fraction",
        "particles",
        "number_density",
        "stop_reason",
        "seconds",
    },
    "packing": {
        "n",
        "psi",
        "thickness",
        "replica",
        "onset",
        "rlp",
        "rcp",
        "box_limited",
        "particles",
        "z_onset",
        "z_rlp",
        "z_rcp",
        "z_nr_rcp",
        "seconds",
    },
    "increments": {
        "phi",
        "number_density",
        "z",
        "z_nonrattler",
        "pressure",
        "max_overlap",
        "steps",
        "converged",
        "stalled",
        "rigid_fraction",
        "n",
        "psi",
        "replica",
    },
    "critical_fractions": {
        "n",
        "psi",
        "thickness",
        "replicas",
        "rlp",
        "rlp_stderr",
        "onset",
        "rcp",
        "rcp_stderr",
    },
    "rcm": {
        "n",
        "psi",
        "replica",
        "phi",
        "rho_aex",
        "z",
        "excluded_area",
        "is_onset",
        "is_rlp",
        "is_rcp",
    },
    "gofr": {"r", "g", "method", "n", "psi"},
}


@pytest.fixture(scope="module")
def small_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    r = sesp.study(out, quick=True, grid={"n": (2.0,), "psi": (math.pi,)}, progress=False)
    return out, r


def test_quick_study_writes_tables_figures_and_page(small_study):
    out, r = small_study
    for name, cols in SCHEMA.items():
        t = pl.read_parquet(out / f"{name}.parquet")
        assert cols <= set(t.columns), (name, cols - set(t.columns))
        meta = json.loads(pl.read_parquet_metadata(out / f"{name}.parquet")["sesp"])
        assert meta["sesp_version"] == sesp.__version__ and meta["quick"] is True
        assert {s["protocol"] for s in meta["scenes"]} == {"pairwise", "dispersion", "packing"}
    for fig in (
        "methods",
        "configurations",
        "critical_fractions",
        "rcm",
        "gofr_soda",
        "soda_decomposed",
        "density_extended",
    ):
        assert (out / f"{fig}.png").stat().st_size > 10_000, fig
    page = (out / "index.md").read_text()
    assert "## The paper's findings in this data" in page and "| n | psi/pi |" in page
    assert "<table" in (out / "index.html").read_text()
    # the numbers are the physics: A_ex of thin semicircles (t = 0.1) ≈ 6.6 (pairwise
    # tests), a saturated dispersion well below the packing
    p = r["tables"]["pairwise"]
    assert 6.3 < p["excluded_area"][0] < 6.9
    d = r["tables"]["dispersion"]["packing_fraction"][0]
    k = r["tables"]["packing"]["rcp"][0]
    assert 0.1 < d < k < 0.6


def test_every_finding_has_a_verdict(small_study):
    _, r = small_study
    claims = [f["claim"] for f in r["findings"]]
    assert any("increases with aperture" in c for c in claims)
    assert any("ρ·A_ex" in c for c in claims)
    for f in r["findings"]:
        assert f["verdict"].split(" (")[0] in {
            "holds",
            "partly",
            "does not hold",
            "not testable here",
        }


def test_grid_scenes_are_valid_and_boxes_big_enough():
    for shape, sc in scenes(QUICK):
        for s in sc:
            s.validate()
        n = packing_count(shape, QUICK["phi_cap"])
        side = math.sqrt(n * shape.area / QUICK["phi_cap"])
        assert side >= 4 * shape.bounding_radius


def test_closed_rings_start_packing_below_their_rsa_saturation():
    """Thin closed rings cannot nest: random sequential addition saturates near
    0.547 × area / hull ≈ 0.1 (n = 2, t = 0.1), so the full grid's packing of them
    could not start at φ₀ = 0.1. The study starts closed convex rings at 3/4 of that
    bound, and open shapes and stars keep 0.1."""
    from sesp.study import packing_count, packing_start

    ring = sesp.Shape.sesp(2, 0.0, 0.1, tolerance=1e-4)
    phi0 = packing_start(ring)
    assert 0.06 < phi0 < 0.08
    assert packing_start(sesp.Shape.sesp(2, math.pi, 0.1)) == 0.1
    assert packing_start(sesp.Shape.sesp(0.5, 0.0, 0.1)) == 0.1
    count = packing_count(ring, 0.6)
    with pytest.raises(sesp.errors.ParameterError, match="phi_start"):
        sesp.pack(ring, count, phi_start=0.1, rigidity=False, progress=False)
    run = sesp.pack(
        ring, count, phi_start=phi0, phi_max=phi0 + 0.004, rigidity=False, progress=False
    )
    assert run.table["phi"][0] == pytest.approx(phi0, abs=1e-9)
