"""Dispersions by random sequential addition (RSA) in a periodic box.

Particles are proposed one at a time at a uniform position and angle; a proposal that
overlaps nothing placed before is kept for good. The run stops at a target packing
fraction, at saturation (``max_failures`` rejections in a row), when an attempt budget
or the requested counts are used up, or on Ctrl-C. The engine (Rust, one thread,
deterministic for a seed) uses a cell grid, so an attempt costs the same at any N.
"""

from __future__ import annotations

import time

from . import _convert, _sesp
from ._progress import progress_callback
from .configuration import Configuration, shape_list
from .errors import Interrupted, ParameterError


def disperse(
    shapes,
    box,
    target_fraction: float | None = None,
    max_failures: int = 100_000,
    max_attempts: int | None = None,
    seed: int = 0,
    counts=None,
    progress=None,
) -> Configuration:
    """Random sequential addition of ``shapes`` in a periodic ``box``.

    Args:
        shapes: a :class:`Shape` or a list of them (a mixture).
        box: L or (Lx, Ly); each side at least twice the sum of two largest bounding radii.
        target_fraction: stop at the first placement that brings the packing fraction
            to this, in (0, 1); None places until another rule stops the run.
        max_failures: stop after this many consecutive rejected proposals (saturation
            as far as the budget can tell; ``1e5`` is accepted).
        max_attempts: stop after this many proposals in all (None: no limit).
        seed: seed of the random stream; a seed gives the same configuration.
        counts: how many of each species to place (species then drawn in proportion to
            what is left); None draws species uniformly and places as many as fit.
        progress: None shows a bar (N and φ) for boxes that hold thousands of particles,
            True/False force it, a callable gets ``(placed, total or 0)``.

    Returns:
        A :class:`Configuration` whose ``stop_reason`` is ``"target"``, ``"saturated"``,
        ``"attempts"`` or ``"counts"`` and whose ``attempts`` counts the proposals.

    Ctrl-C stops the run within a fraction of a second and raises
    :class:`sesp.errors.Interrupted` (a KeyboardInterrupt) whose ``partial`` is the
    configuration placed so far, with ``stop_reason == "interrupted"``.
    """
    shapes = shape_list(shapes)
    lx, ly = _convert.box_sides(box)
    if target_fraction is not None:
        target_fraction = _convert.real("target_fraction", target_fraction)
        if not 0 < target_fraction < 1:
            raise ParameterError(
                f"target_fraction = {target_fraction!r} is out of range: 0 < target_fraction < 1"
            )
    failures = _convert.count("max_failures", max_failures)
    attempts = None if max_attempts is None else _convert.count("max_attempts", max_attempts)
    seed = _convert.seed_value(seed)
    if counts is not None:
        counts = _convert.counts("counts", counts, len(shapes))
    smallest = min(s.area for s in shapes)
    long_run = lx * ly / smallest > 2000
    total_hint = sum(counts) if counts else 0
    t0 = time.perf_counter()
    with progress_callback(progress, total_hint, long_run, "disperse", "particles", "φ") as cb:
        raw = _sesp.disperse(
            [s._native for s in shapes],
            (lx, ly),
            target_fraction,
            failures,
            attempts,
            seed,
            counts,
            cb,
        )
    seconds = time.perf_counter() - t0
    failure = raw["failure"]
    provenance = {
        "method": "rsa",
        "sesp_version": _sesp.__version__,
        "seed": seed,
        "target_fraction": target_fraction,
        "max_failures": failures,
        "max_attempts": attempts,
        "counts": counts,
        "stop_reason": "interrupted" if failure is not None else raw["reason"],
        "attempts": int(raw["attempts"]),
        "seconds": seconds,
    }
    conf = Configuration(raw["poses"], shapes, (lx, ly), raw["species"], provenance)
    if failure is not None:
        if isinstance(failure, KeyboardInterrupt):
            raise Interrupted(
                f"dispersion interrupted after {conf.n} particles (φ = "
                f"{conf.packing_fraction:.4f}); the configuration is in .partial",
                conf,
            ) from failure
        raise failure
    return conf
