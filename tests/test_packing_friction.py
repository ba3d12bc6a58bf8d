"""Frictional packings (`pack(..., friction=μ)`): the Coulomb cone, the tables, the
frictional rigidity, and jamming of frictional disks against the literature."""

from __future__ import annotations

import math

import numpy as np
import pytest
from subprocesses import outputs_by_threads

import sesp

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]  # 1 : 1.4


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf, "0.5", 4.5])
def test_friction_is_validated(bad):
    with pytest.raises(sesp.ParameterError, match="friction"):
        sesp.pack(DISKS, [8, 8], friction=bad, progress=False)


@pytest.fixture(scope="module")
def small():
    """32 frictional disks compressed coarsely past jamming."""
    return sesp.pack(DISKS, [16, 16], friction=0.5, phi_step=0.04, precision=0.01, progress=False)


def test_every_contact_stays_inside_the_coulomb_cone(small):
    k = small.parameters["stiffness"]
    assert small.parameters["friction"] == 0.5
    assert {"ft", "sliding"} <= set(small.contacts["last"].columns)
    for label, c in small.contacts.items():
        cap = 0.5 * k * c["depth"].to_numpy() ** 1.5
        ft = np.abs(c["ft"].to_numpy())
        assert np.all(ft <= cap * (1 + 1e-9)), label
        slip = c["sliding"].to_numpy()
        # a slipping contact is at the cone; one that holds is inside it
        assert np.allclose(ft[slip], cap[slip], rtol=2e-6), label
        assert np.all(ft[~slip] < cap[~slip]), label
    frac = small.table["sliding_fraction"].drop_nans().to_numpy()
    assert len(frac) and np.all((frac >= 0) & (frac <= 1))


def test_frictional_frames_are_analysed_with_friction(small):
    label = "last"
    r = small.rigidity(label)
    c = small.contacts[label]
    # the (3, 3) game with two bars per holding contact and one per slipping one
    kept = ~r.rattler[c["i"].to_numpy()] & ~r.rattler[c["j"].to_numpy()]
    holding = int((kept & ~c["sliding"].to_numpy()).sum())
    assert len(r.bars) == int(kept.sum()) + holding
    frictionless = sesp.rigidity.analyse(small.frames[label], c)
    assert len(frictionless.bars) <= int(kept.sum())


def test_frictionless_runs_keep_no_tangential_state():
    run = sesp.pack(DISKS, [16, 16], phi_step=0.04, precision=0.01, progress=False)
    assert run.table["sliding_fraction"].is_nan().all()
    assert "ft" not in run.contacts["last"].columns
    assert run.parameters["friction"] == 0.0


DETERMINISM = """
import hashlib, math, sesp
semi = sesp.Shape.sesp(2, math.pi, 0.1)
run = sesp.pack([semi], [80], seed=4, friction=0.5, phi_step=0.05, precision=0.01,
                progress=False)
print(sesp.num_threads(), hashlib.sha256(run.frames["last"].poses.tobytes()).hexdigest(),
      run.table["sliding_fraction"].to_list())
"""


def test_a_frictional_packing_is_the_same_on_one_and_two_threads():
    # 80 bodies: more than one parallel chunk of the contact search
    out = outputs_by_threads(DETERMINISM)
    assert [o[0] for o in out] == ["1", "2"] and out[0][1:] == out[1][1:]


@pytest.mark.slow
def test_frictional_disks_jam_looser_with_fewer_contacts():
    """Bidisperse disks (1:1.4, N = 256) with μ = 1 jam well below the frictionless 0.84
    and with z (without rattlers) between 3 (isostatic for infinite friction, d + 1)
    and 4 (frictionless): 2D frictional jamming at μ = 1 is φ_J ≈ 0.77-0.82 and
    z_J ≈ 3.0-3.5 depending on protocol (Shundyak, van Hecke & van Saarloos, PRE 75,
    010301 (2007); Papanikolaou, O'Hern & Shattuck, PRL 110, 198002 (2013)). Measured
    here: 0.7825 and 3.08 (seeds 1 and 2: 0.7800 / 3.11, 0.7813 / 3.09)."""
    run = sesp.pack(DISKS, [128, 128], seed=0, friction=1.0, progress=False)
    assert 0.76 < run.onset < 0.82, run.onset
    z = run.value_at(run.onset, "z_nonrattler")
    assert 2.9 < z < 3.6, z
    # generalised isostaticity: the frictional (3, 3) game, two bars per holding
    # contact, finds the spanning rigid cluster where the pressure sets in
    assert abs(run.rlp - run.onset) <= 2e-3, (run.rlp, run.onset)
    assert run.value_at(run.onset, "sliding_fraction") < 0.5
    assert run.table["converged"].all()


@pytest.mark.slow
def test_very_rough_disks_jam_at_the_frictional_isostatic_count():
    """μ → ∞: every contact holds, and the network is isostatic with two constraints
    per contact on three degrees of freedom per body: z → d + 1 = 3. sesp's largest μ
    is 4 (docs/decisions.md), where almost no contact slides (measured z_nr 3.14;
    finite-size and protocol scatter ±0.1)."""
    run = sesp.pack(DISKS, [128, 128], seed=0, friction=4.0, progress=False)
    z = run.value_at(run.onset, "z_nonrattler")
    assert 2.95 < z < 3.2, z
    assert 0.76 < run.onset < 0.82, run.onset


def test_the_cli_packs_with_friction(tmp_path):
    import subprocess
    import sys

    import polars as pl

    out = tmp_path / "p.parquet"
    cmd = [sys.executable, "-m", "sesp", "pack", "--disks", "--count", "24", "--quiet"]
    res = subprocess.run(
        [*cmd, "--friction", "1.0", "--out", str(out)], capture_output=True, text=True, check=True
    )
    assert res.stdout.startswith("RLP (spanning rigid cluster)")
    frac = pl.read_parquet(out)["sliding_fraction"]
    assert frac.drop_nans().len() == frac.len()  # computed in every row
    bad = subprocess.run([*cmd, "--friction", "-1"], capture_output=True, text=True)
    assert bad.returncode != 0 and "friction" in bad.stderr


def test_force_network_draws_each_contact_and_marks_the_sliding_ones(small, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.colors import to_rgba

    c = small.contacts["last"]
    ax = sesp.plot.force_network(small.frames["last"], c)
    ax.figure.savefig(tmp_path / "forces.png")
    lines = ax.collections[-1]
    # two segments per contact (centroid to point to centroid), nine periodic shifts
    assert len(lines.get_segments()) == 2 * 9 * c.height
    red = to_rgba("tab:red")
    n_red = sum(tuple(x) == red for x in lines.get_colors())
    assert n_red == 2 * 9 * int(c["sliding"].sum())
    # widths follow the normal force: the deepest contact's lines are the widest
    assert max(lines.get_linewidths()) == pytest.approx(
        2.5 * c["depth"].max() ** 1.5 / (c["depth"].to_numpy() ** 1.5).mean()
    )
    with pytest.raises(sesp.ParameterError, match="contacts lacks columns"):
        sesp.plot.force_network(small.frames["last"], c.drop("depth"))
