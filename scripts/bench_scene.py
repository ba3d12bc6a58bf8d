"""What each optional observable of a scene costs, and that leaving it out changes
nothing else: the same scene run with and without it.

For every (scene, optional observable) pair it runs the scene with the observable and
without it (same seed), reports the seconds per stage and the time removed, and checks
that every observable both runs share is identical bit for bit. Writes
docs/scene_costs.md.

    python scripts/bench_scene.py            # ~1 minute on 2 cores
"""

from __future__ import annotations

import math
import platform
import sys
import time
from pathlib import Path

import sesp
from sesp.scene import Scene, run

SEMI = sesp.Shape.sesp(2, math.pi, 0.1)
DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]

CASES = [
    # (label, scene keywords, base observables, optional observable)
    (
        "pairwise 1e6, SODA table",
        dict(protocol="pairwise", shapes=[SEMI], accuracy={"samples": 1_000_000}),
        ["excluded_area"],
        "soda",
    ),
    (
        "pairwise 1e6, g(r)",
        dict(protocol="pairwise", shapes=[SEMI], accuracy={"samples": 1_000_000}),
        ["excluded_area"],
        "gofr",
    ),
    (
        "dispersion L=24, g(r)",
        dict(protocol="dispersion", shapes=[SEMI], box=24.0, preset="fast"),
        ["packing_fraction"],
        "gofr",
    ),
    (
        "packing 64 disks, pebble game (RLP)",
        dict(protocol="packing", shapes=DISKS, counts=[32, 32], preset="default"),
        ["rcp", "onset", "pressure"],
        "rlp",
    ),
    (
        "packing 32 semicircles, pebble game (RLP)",
        dict(protocol="packing", shapes=[SEMI], counts=[32], preset="fast"),
        ["rcp", "onset", "pressure"],
        "rlp",
    ),
]


# Effects change the physics, so every observable may differ with them: only their cost
# is measured (and what they change is shown).
EFFECTS = [
    # (label, scene keywords, observables, the effect's fields)
    (
        "packing 64 disks, friction μ = 0.5",
        dict(protocol="packing", shapes=DISKS, counts=[32, 32], preset="default"),
        ["rcp", "onset", "coordination"],
        {"friction": 0.5},
    ),
    (
        "packing 32 semicircles, friction μ = 0.5",
        dict(protocol="packing", shapes=[SEMI], counts=[32], preset="fast"),
        ["rcp", "onset", "coordination"],
        {"friction": 0.5},
    ),
]


def shared(a, b) -> tuple[bool, list[str]]:
    """Whether the values both results have are the same bits (NaN == NaN)."""
    keys = sorted(set(a) & set(b))
    same = []
    for k in keys:
        x, y = a[k], b[k]
        ok = x == y or (
            isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y)
        )
        if not ok:
            same.append(k)
    return not same, keys


def with_and_without(kw: dict, observables: list, added: dict):
    """Runs the scene ``kw`` without and with the fields ``added`` (same seed): both
    results and their wall times."""
    kw = dict(kw)
    proto = kw.pop("protocol")
    shapes = kw.pop("shapes")
    base = dict(kw, observables=observables)
    t0 = time.perf_counter()
    without = run(Scene(proto, shapes, **base))
    t1 = time.perf_counter()
    with_ = run(Scene(proto, shapes, **(base | added)))
    t2 = time.perf_counter()
    return without, with_, t1 - t0, t2 - t1


def main() -> int:
    rows = []
    for label, kw, base, extra in CASES:
        without, with_, wo, w = with_and_without(kw, base, {"observables": base + [extra]})
        ok, keys = shared(without.values[0], with_.values[0])
        diff = [k for k in keys if without.values[0][k] != with_.values[0][k]]
        rows.append(
            {
                "case": label,
                "with_s": w,
                "without_s": wo,
                "stages_with": with_.seconds(),
                "stages_without": without.seconds(),
                "same": ok,
                "keys": keys,
                "diff": diff,
            }
        )
        print(f"{label}: with {w:.2f} s, without {wo:.2f} s, shared values identical: {ok} {diff}")
    effects = []
    for label, kw, obs, extra in EFFECTS:
        without, with_, wo, w = with_and_without(kw, obs, extra)
        effects.append((label, w, wo, without.values[0], with_.values[0]))
        print(f"{label}: with {w:.2f} s, without {wo:.2f} s")
    lines = [
        "# What each optional observable costs",
        "",
        "Made by `python scripts/bench_scene.py` (sesp "
        f"{sesp.__version__}, {platform.machine()}, {sesp.num_threads()} thread(s), Python "
        f"{sys.version.split()[0]}). Each scene runs with and without one optional "
        "observable, same seed; *removed* is the wall time saved by leaving it out "
        "(absolute seconds: machine-dependent; the ratio is the stable number). "
        "*Shared values identical* compares every scalar observable both runs report, bit "
        "for bit.",
        "",
        "| scene, optional observable | with (s) | without (s) | removed | stages with | "
        "shared values identical |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        st = ", ".join(f"{k} {v:.2f}" for k, v in r["stages_with"].items())
        same = "yes" if r["same"] else "no: " + ", ".join(r["diff"])
        lines.append(
            f"| {r['case']} | {r['with_s']:.2f} | {r['without_s']:.2f} | "
            f"{(1 - r['without_s'] / r['with_s']) * 100:.0f} % | {st} | {same} |"
        )
    lines += [
        "",
        "Where a packing's shared values differ with the pebble game on, it is because "
        "RLP's bisection visits other increments: the jamming onset of a small packing "
        "depends on its compression history (the states both runs visit are the same "
        "bits: `tests/test_scene.py`).",
        "",
        "## Effects",
        "",
        "An effect changes the physics, so the observables change with it; this is what "
        "switching it on costs and what it moves (μ = 0 keeps no tangential state at all).",
        "",
        "| scene, effect | with (s) | without (s) | cost | onset φ without → with | "
        "RCP φ without → with | z_nr at onset without → with |",
        "|---|---|---|---|---|---|---|",
    ]
    for label, w, wo, a, b in effects:
        lines.append(
            f"| {label} | {w:.2f} | {wo:.2f} | ×{w / wo:.2f} | {a['onset']:.4f} → "
            f"{b['onset']:.4f} | {a['rcp']:.4f} → {b['rcp']:.4f} | {a['z_nr_onset']:.2f} → "
            f"{b['z_nr_onset']:.2f} |"
        )
    lines += [
        "",
        "Frictional semicircles hook into a loose network of locked pairs: with the "
        "`fast` preset's coarse increments the locked pairs can reach the 5 % RCP overlap "
        "before any pressure; with finer increments they jam by pressure far below the "
        "frictionless onset (docs/hard_cases.md, docs/decisions.md). Frictional disks jam "
        "at lower φ with fewer contacts, as they should (tests/test_packing_friction.py).",
        "",
    ]
    out = Path(__file__).resolve().parents[1] / "docs" / "scene_costs.md"
    out.write_text("\n".join(lines))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
