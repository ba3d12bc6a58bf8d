"""Scenes: TOML round trip, validation, the stages each scene's observables call for,
and that dropping an optional observable leaves the others unchanged bit for bit."""

from __future__ import annotations

import json
import math

import polars as pl
import pytest

import sesp
from sesp.cli import main
from sesp.scene import Scene, run

SEMI = sesp.Shape.sesp(2, math.pi, 0.1)
DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]


def test_scene_round_trips_through_toml(tmp_path):
    s = Scene(
        "packing",
        DISKS,
        counts=[8, 8],
        observables=["rcp", "coordination", "gofr"],
        stiffness=2.5,
        relaxer="overdamped",
        preset="fast",
        accuracy={"phi_step": 0.03, "max_steps": 5000},
        seed=7,
        replicas=2,
        name="disks",
    )
    path = tmp_path / "s.toml"
    text = s.to_toml(path)
    assert 'protocol = "packing"' in text
    back = Scene.from_toml(path)
    assert back == s
    assert Scene.from_toml(text) == s
    assert back.knob("phi_step") == 0.03 and back.knob("precision") == 4e-3


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"protocol": "melt"}, "protocol = 'melt' must be one of"),
        ({"protocol": "pairwise", "observables": []}, "observables is empty"),
        (
            {"protocol": "dispersion", "box": 12.0, "observables": ["rigidity"]},
            "'rigidity' is not available with protocol = 'dispersion'",
        ),
        ({"protocol": "pairwise", "observables": ["rcp"]}, "RCP is located by compressing"),
        ({"protocol": "pairwise", "observables": ["volume"]}, "'volume' is not an observable"),
        (
            {"protocol": "packing", "counts": [64], "observables": ["rcp"], "friction": -0.3},
            "friction = -0.3 must be a number in 0 <= friction <= 4",
        ),
        (
            {"protocol": "packing", "counts": [64], "observables": ["rcp"], "rotation": False},
            "only disks may skip rotation",
        ),
        (
            {"protocol": "packing", "counts": [4], "observables": ["rcp"]},
            "a body would meet its own image",
        ),
        ({"protocol": "packing", "observables": ["rcp"]}, "a packing needs counts"),
        ({"protocol": "dispersion", "box": 3.0, "observables": ["gofr"]}, "box = 3.0 must be"),
        (
            {"protocol": "dispersion", "box": 8.0, "counts": [400], "observables": ["gofr"]},
            "too small for counts",
        ),
        ({"protocol": "dispersion", "observables": ["gofr"]}, "needs a box side"),
        ({"protocol": "pairwise", "observables": ["soda"], "preset": "slow"}, "preset = 'slow'"),
        (
            {"protocol": "pairwise", "observables": ["soda"], "accuracy": {"speed": 1}},
            "accuracy.speed is not an accuracy knob",
        ),
        ({"protocol": "pairwise", "observables": ["soda"], "counts": [2]}, "leave counts unset"),
        (
            {"protocol": "packing", "counts": [64], "observables": ["rcp"], "stiffness": -1.0},
            "stiffness = -1.0 must be a number in 1e-12 <= stiffness <= 1e+12",
        ),
        (
            {"protocol": "packing", "counts": [64], "observables": ["rcp"], "relaxer": "sgd"},
            "relaxer = 'sgd'",
        ),
        (
            {"protocol": "packing", "counts": [64], "observables": ["rcp"], "replicas": 0},
            "replicas = 0",
        ),
        # accepted as true, or as an integer, before (issue #31)
        ({"protocol": "pairwise", "observables": ["soda"], "rotation": "no"}, "rotation = 'no'"),
        ({"protocol": "pairwise", "observables": ["soda"], "seed": True}, "seed = True"),
        ({"protocol": "pairwise", "observables": ["soda"], "replicas": True}, "replicas = True"),
        (
            {"protocol": "packing", "counts": [True], "observables": ["rcp"]},
            "counts = [True] must be",
        ),
        (
            {"protocol": "packing", "counts": [2**64], "observables": ["rcp"]},
            "counts = [18446744073709551616] must be",
        ),
        # a ZeroDivisionError before
        (
            {
                "protocol": "packing",
                "counts": [64],
                "observables": ["rcp"],
                "accuracy": {"phi_start": 0},
            },
            "accuracy.phi_start = 0.0 is out of range: 0 < accuracy.phi_start < 1",
        ),
        (
            {"protocol": "pairwise", "observables": ["soda"], "accuracy": {"samples": "1e6"}},
            "accuracy.samples = '1e6' must be a number",
        ),
        (
            {"protocol": "pairwise", "observables": ["soda"], "accuracy": {"sampler": 3}},
            "accuracy.sampler = 3",
        ),
        (
            {
                "protocol": "dispersion",
                "box": 10.0,
                "observables": ["gofr"],
                "target_fraction": "0.3",
            },
            "target_fraction = '0.3' must be a number",
        ),
        ({"protocol": "dispersion", "box": "88", "observables": ["gofr"]}, "box = '88' must be"),
        ({"protocol": "pairwise", "observables": [5]}, "observables: 5 is not an observable"),
        ({"protocol": "pairwise", "observables": ["soda"], "preset": ["fast"]}, "preset = ["),
    ],
)
def test_every_inconsistency_is_explained(kwargs, needle):
    kwargs = dict(kwargs)
    proto = kwargs.pop("protocol")
    s = Scene(proto, [SEMI], **kwargs)
    with pytest.raises(sesp.ParameterError, match="scene") as e:
        s.validate()
    assert needle in str(e.value), str(e.value)


def test_friction_with_disks_that_do_not_turn_names_the_pebble_game_mode():
    s = Scene("packing", DISKS, counts=[8, 8], observables=["rcp"], friction=0.5)
    assert s.problems() == []
    s.rotation = False
    assert any("(2, 3) game of points" in p for p in s.problems())
    s.friction = 0.0
    assert s.problems() == []


def test_unknown_toml_keys_are_an_error():
    with pytest.raises(sesp.ParameterError, match=r"keys \['colour'\] are unknown"):
        Scene.from_toml('protocol = "pairwise"\ncolour = "red"\n')


def test_excluded_area_alone_keeps_no_table():
    res = run(Scene("pairwise", [SEMI], observables=["excluded_area"], preset="fast"))
    assert res.computed == ["pairwise"]
    assert res.runs[0].table is None  # keep="none": no placements stored
    assert set(res.tables) == {"values"}
    # the same seed with the SODA asked for: the same A_ex, bit for bit
    res2 = run(Scene("pairwise", [SEMI], observables=["excluded_area", "soda"], preset="fast"))
    assert res2.computed == ["pairwise", "soda"]
    assert res2.values[0]["excluded_area"] == res.values[0]["excluded_area"]
    assert res2.tables["soda"].height > 0


def test_dispersion_stages():
    s = Scene("dispersion", [SEMI], box=8.0, observables=["packing_fraction"], preset="fast")
    assert s.stages() == ["rsa"]
    res = run(s)
    assert res.computed == ["rsa"] and res.frames[0] == {}
    res = run(Scene("dispersion", [SEMI], box=8.0, observables=["gofr", "frames"], preset="fast"))
    assert res.computed == ["rsa", "gofr"] and "dispersion" in res.frames[0]


def test_pebble_game_runs_only_for_rlp_or_rigidity():
    base = {"counts": [10, 10], "preset": "fast", "seed": 3}
    plain = run(Scene("packing", DISKS, observables=["rcp", "pressure"], **base))
    assert plain.computed == ["pack"]
    assert "rigid_fraction" not in plain.tables["packing"].columns
    assert "rlp" not in plain.values[0]
    rig = run(Scene("packing", DISKS, observables=["rcp", "pressure", "rlp", "rigidity"], **base))
    assert rig.computed == ["pack", "rigidity"]
    assert rig.tables["packing"]["rigid_fraction"].is_not_nan().all()
    assert 0.7 < rig.values[0]["rlp"] < 0.9
    # the game observes, it does not act: every dynamical column is the same bits
    cols = ["phi", "pressure", "energy", "max_overlap", "steps"]
    a = plain.tables["packing"].select(cols)
    b = rig.tables["packing"].filter(pl.col("phi").is_in(a["phi"].implode())).select(cols)
    assert a.head(b.height).equals(b)
    # The RLP bisection visits other increments, and a 20-disk packing's jamming point
    # depends on its compression history by about 1 % (measured 0.795 vs 0.8025), so
    # the onsets agree to that, not to the bit.
    assert abs(plain.values[0]["onset"] - rig.values[0]["onset"]) < 0.02
    secs = rig.seconds()
    assert set(secs) == {"pack", "rigidity"} and all(v >= 0 for v in secs.values())


def test_run_writes_tables_with_scene_metadata(tmp_path):
    s = Scene("pairwise", [SEMI], observables=["excluded_area", "gofr"], preset="fast")
    path = tmp_path / "pair.toml"
    s.to_toml(path)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    t = pl.read_parquet(tmp_path / "out" / "values.parquet")
    assert t["excluded_area"][0] > 0
    meta = json.loads(pl.read_parquet_metadata(tmp_path / "out" / "values.parquet")["sesp"])
    assert meta["scene"]["protocol"] == "pairwise"
    assert [st["stage"] for st in meta["stages"]] == ["pairwise", "gofr"]
    assert meta["versions"]["sesp"] == sesp.__version__


def test_effects_are_what_the_engine_integrates():
    """``Scene.effects`` says what the dynamics integrates, and the engine does just
    that: frictionless disks keep their angles bit for bit and no spring; friction turns
    them and adds tangential forces; SeSPs always turn."""
    disks = Scene("packing", DISKS, counts=[8, 8], observables=["rcp", "frames"])
    assert disks.effects() == ["hertz"]
    res = run(disks)
    assert res.metadata()["effects"] == ["hertz"] and "effects: hertz" in res.summary()
    start, last = res.frames[0]["start"], res.frames[0]["last"]
    assert (last.poses[:, 2] == start.poses[:, 2]).all()
    assert "ft" not in res.runs[0].contacts["last"].columns
    disks.friction = 0.5
    assert disks.effects() == ["hertz", "rotation", "friction"]
    res = run(disks)
    assert (res.frames[0]["last"].poses[:, 2] != start.poses[:, 2]).any()
    assert "ft" in res.runs[0].contacts["last"].columns
    assert Scene("packing", [SEMI], counts=[32], observables=["rcp"]).effects() == [
        "hertz",
        "rotation",
    ]
    assert Scene("pairwise", [SEMI], observables=["excluded_area"]).effects() == []


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        # TypeErrors and ZeroDivisionErrors before (issue #31)
        ('protocol = "pairwise"\nobservables = 5\n', "observables = 5 must be a list"),
        ('protocol = "pairwise"\nobservables = ["soda"]\nshapes = [5]\n', "shape = 5 must be"),
        ('protocol = "pairwise"\nshapes = 5\n', "shapes = 5 must be a list"),
        ('protocol = "pairwise"\naccuracy = 3\n', "accuracy = 3 must be a table"),
        ('protocol = "packing"\ncounts = 7.5\n', "counts = 7.5 must be a list"),
        # an unknown key inside a shape was ignored
        (
            'protocol = "pairwise"\nobservables = ["soda"]\n'
            '[[shapes]]\nkind = "disk"\nthickness = 1.0\nradius = 5\n',
            r"shape keys \['radius'\] are unknown for kind = 'disk'",
        ),
        (
            'protocol = "pairwise"\nobservables = ["soda"]\n[[shapes]]\nkind = "sesp"\npsi = 1\n',
            r"lacks \['n'\]",
        ),
    ],
)
def test_toml_of_the_wrong_types_is_a_parameter_error(text, needle):
    with pytest.raises(sesp.ParameterError, match=needle):
        Scene.from_toml(text).validate()


def test_a_missing_scene_file_says_so(tmp_path):
    # "does not parse" before (issue #31)
    with pytest.raises(sesp.ParameterError, match="scene = 'nope.toml': no such TOML file"):
        sesp.run("nope.toml")
    with pytest.raises(sesp.ParameterError, match="no such TOML file"):
        Scene.from_toml(tmp_path / "missing.toml")
    with pytest.raises(sesp.ParameterError, match="must be a TOML file path"):
        Scene.from_toml(5)


def test_absurd_samples_in_a_toml_scene_are_refused_or_stream():
    # accuracy.samples = 1e15 aborted the interpreter: with a table (soda) it is refused
    # with the estimate, without one it streams in constant memory (stopped at once here)
    base = 'protocol = "pairwise"\nobservables = ["{}"]\n[accuracy]\nsamples = 1e15\n'
    base += '[[shapes]]\nkind = "disk"\nthickness = 1.0\n'
    with pytest.raises(sesp.ParameterError, match=r"samples = 1000000000000000 is out of range"):
        sesp.run(base.format("soda"))

    def stop(done, total):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        sesp.run(base.format("excluded_area"), progress=stop)
