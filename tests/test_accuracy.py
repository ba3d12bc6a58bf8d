"""The accuracy report (sesp.accuracy, `sesp bench accuracy`) at its smoke scale."""

import math

import polars as pl
import pytest

import sesp
from sesp import accuracy
from sesp.cli import build_parser


def test_steiner_reference_lengths():
    # the circle: a full turn and a half turn of the unit circle
    assert accuracy._polar_length(2, 0.0) == pytest.approx(2 * math.pi, abs=1e-9)
    assert accuracy._polar_length(2, math.pi) == pytest.approx(math.pi, abs=1e-9)
    # the square n -> large tends to perimeter 8
    assert accuracy._polar_length(200, 0.0) == pytest.approx(8.0, rel=2e-2)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    out = tmp_path_factory.mktemp("accuracy")
    return out, accuracy.report(out, scale="smoke", progress=False)


def test_report_writes_every_quantity(smoke):
    out, r = smoke
    for name in ("accuracy.md", "accuracy.png", "accuracy.parquet"):
        assert (out / name).stat().st_size > 0
    t = pl.read_parquet(out / "accuracy.parquet")
    assert set(t["quantity"]) == set(accuracy.QUANTITIES)
    assert t["sesp_version"][0] == sesp.__version__ and t["cores"][0] >= 1
    finite = t.filter(pl.col("error").is_finite())
    assert (finite["error"] >= 0).all() and (t["seconds"] > 0).all()
    # a curve's reference has no error against itself
    refs = t.filter(pl.col("reference"))
    assert len(refs) and (refs["error"] == 0).all()
    assert not r["interrupted"]


def test_area_error_falls_with_the_tolerance(smoke):
    t = smoke[1]["rows"].filter(pl.col("quantity") == "area").sort("value", descending=True)
    errors = dict(zip(t["value"], t["error"], strict=True))
    # chord error 1e-2 -> 1e-3 (measured 9.0e-4 -> 1.9e-4): the Steiner formula is exact
    assert errors["0.001"] < errors["0.01"] / 3
    assert errors["0.001"] < 5e-4


def test_presets_are_measured(smoke):
    out, r = smoke
    assert [p["preset"] for p in r["presets"]] == list(sesp.scene.PRESETS)
    md = (out / "accuracy.md").read_text()
    for name in sesp.scene.PRESETS:
        assert f"| {name} |" in md
    assert "Packing presets on bidisperse disks" in md


def test_ctrl_c_writes_what_was_finished(tmp_path, monkeypatch):
    def stop(_sc):
        raise KeyboardInterrupt

    monkeypatch.setattr(accuracy, "measure_rsa", stop)
    r = accuracy.report(tmp_path, scale="smoke", progress=False)
    assert r["interrupted"]
    assert "Interrupted: partial" in (tmp_path / "accuracy.md").read_text()
    assert set(r["rows"]["quantity"]) == {"area", "A_ex"}


def test_cli_bench_accuracy_arguments():
    args = build_parser().parse_args(["bench", "accuracy", "--quick", "--out", "x"])
    assert args.quick and args.out == "x"
    with pytest.raises(ValueError, match="scale"):
        accuracy.report("x", scale="huge")
