"""`pack(until=...)` stops once a transition is located, and the rows it keeps are the
full run's, bit for bit: nothing past the transition is simulated, nothing before it
changes. Scenes pick the earliest stop their observables allow."""

from __future__ import annotations

import math

import polars as pl
import pytest

import sesp

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
KW = dict(seed=2, phi_start=0.4, phi_step=0.05, precision=2e-3, progress=False)


@pytest.fixture(scope="module")
def full():
    return sesp.pack(DISKS, [12, 12], **KW)


def _rows(run) -> pl.DataFrame:
    return run.table.drop("seconds")


@pytest.mark.parametrize("until", ["onset", "rlp"])
def test_a_run_until_a_transition_is_the_full_run_cut_there(full, until):
    at = getattr(full, until)
    assert math.isfinite(at) and at < full.rcp  # the fixture jams before RCP
    cut = sesp.pack(DISKS, [12, 12], until=until, **KW)
    assert getattr(cut, until) == at
    assert math.isnan(cut.rcp)
    k = full.table["phi"].to_list().index(at)
    assert _rows(cut).equals(_rows(full).head(k + 1))
    assert cut.table["phi"][-1] == at and len(cut.table) < len(full.table)
    assert until in cut.frames


def test_until_rcp_is_the_default(full):
    again = sesp.pack(DISKS, [12, 12], until="rcp", **KW)
    assert _rows(again).equals(_rows(full))


def test_bad_until_is_refused_by_name():
    with pytest.raises(sesp.ParameterError, match="until"):
        sesp.pack(DISKS, [12, 12], until="jamming", **KW)
    with pytest.raises(sesp.ParameterError, match="until = 'rlp' needs rigidity"):
        sesp.pack(DISKS, [12, 12], until="rlp", rigidity=False, **KW)


@pytest.mark.parametrize(
    "observables, until",
    [
        (["onset"], "onset"),
        (["onset", "rlp"], "rlp"),
        (["rigidity"], "rlp"),
        (["onset", "gofr"], "rcp"),
        (["coordination"], "rcp"),
        (["rcp"], "rcp"),
    ],
)
def test_a_scene_compresses_only_as_far_as_its_observables_need(observables, until):
    scene = sesp.Scene("packing", DISKS, counts=[12, 12], observables=observables)
    assert scene.until() == until


def test_an_onset_scene_stops_at_the_onset():
    scene = sesp.Scene(
        "packing",
        DISKS,
        counts=[12, 12],
        observables=["onset"],
        seed=2,
        accuracy={"phi_start": 0.4, "phi_step": 0.05, "precision": 2e-3},
    )
    res = sesp.run(scene, progress=False)
    v = res.tables["values"].row(0, named=True)
    assert math.isfinite(v["onset"]) and math.isnan(v["rcp"])
    assert res.metadata()["until"] == "onset"
    assert "compressed until: onset" in res.summary()


def test_cli_until(capsys):
    from sesp.cli import main

    assert (
        main(
            [
                "pack",
                "--disks",
                "--count",
                "24",
                "--phi-start",
                "0.4",
                "--until",
                "onset",
                "--quiet",
            ]
        )
        == 0
    )
    assert "RCP φ = nan" in capsys.readouterr().out
    assert (
        main(
            ["pack", "--disks", "--count", "24", "--until", "rlp", "--rigidity", "none", "--quiet"]
        )
        == 2
    )
    assert "until = 'rlp' needs rigidity" in capsys.readouterr().err
