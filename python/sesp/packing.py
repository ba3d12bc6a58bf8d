"""Packings by quasi-static compression with Hertzian contacts (the paper's third method).

Particles start as a random dispersion at ``phi_start`` (random sequential addition);
the box is then compressed affinely in increments of ``phi_step`` and after each the
system relaxes to rest (FIRE by default, or overdamped motion), contacts repelling
with F = k δ^{3/2}. Near two transitions the increment is bisected down to
``precision``:

- **RLP**: the first relaxed state whose largest rigid cluster (pebble game on the
  contacts, :func:`sesp.rigidity.analyse`) wraps the periodic box, the paper's
  definition. Every row also says whether the state is *jammed* by pressure,
  P / k > ``onset_pressure``; ``PackingRun.onset`` is the first such state (bisected
  too). Frictionless SeSPs jam hypostatically (z < 6 without rattlers, held by their
  curvature), so no rigid cluster spans there; their RLP by this definition comes
  later or not before RCP.
- **Friction** (``friction`` = μ > 0): every contact also carries a tangential spring
  capped at μ F_n (Cundall-Strack, Mindlin stiffness at Poisson ratio 0); disks then
  turn too. Rigidity counts a contact that holds as two bars and a slipping one as one
  (the (3, 3) game for every body), and a body needs two contacts not to be a rattler.
  Nothing tangential is stored or computed at μ = 0.
- **RCP**: the last relaxed state whose largest overlap stays below ``rcp_overlap`` x
  the thinnest thickness (default 0.05: a 5 % indentation is where Hertz contacts on a
  thin wall stop being a small-strain law).

Each accepted increment is a row of ``PackingRun.table``. ``until="onset"`` (or
``"rlp"``) stops the run once that transition is located: the rows so far are the full
run's, and nothing past it is simulated.
"""

from __future__ import annotations

import math
import time
import warnings
from pathlib import Path

import numpy as np
import polars as pl

from . import _container, _convert, _parquet, _sesp
from ._progress import progress_callback
from .configuration import Configuration, shape_list
from .dispersion import disperse
from .errors import Interrupted, ParameterError
from .shape import Shape

#: the relaxer names a run accepts ("auto" first), from the engine's one list
RELAXERS = tuple(_sesp.RELAXERS)
#: the transitions a run can stop after, in the order the compression meets them
UNTIL = ("onset", "rlp", "rcp")
#: Largest friction coefficient (the engine's ``dynamics::MAX_FRICTION``): beyond
#: √18 ≈ 4.24 a spring at the Coulomb limit makes its contact's normal stiffness negative.
MAX_FRICTION = 4.0
_CHECKPOINT = "packing checkpoint"


def _read_checkpoint(path, parameters: dict, shapes) -> dict | None:
    """The checkpoint at ``path`` if it is this run's (None if there is none yet): its
    start configuration, native state, rows so far and last φ. One of another run is an error
    naming what differs, so a rerun never continues the wrong packing. The file is data
    (:mod:`sesp._container`: JSON, arrays and the engine's bytes, bound by SHA-256
    hashes), never code; a damaged or spliced file is refused before anything is used."""
    path = Path(path)
    if not path.exists():
        return None
    head, members = _container.read(path, _CHECKPOINT, "checkpoint")
    try:
        theirs = head["parameters"] | {"shapes": head["shapes"]}
    except (KeyError, TypeError) as e:
        raise ParameterError(
            f"checkpoint = {str(path)!r} is not a readable sesp packing checkpoint ({e!r})"
        ) from None
    ours = parameters | {"shapes": [s.to_dict() for s in shapes]}
    differ = sorted(k for k in ours.keys() | theirs.keys() if ours.get(k) != theirs.get(k))
    if differ:
        raise ParameterError(
            f"checkpoint = {str(path)!r} is of another run (it differs in {differ}); "
            "delete it or give another path"
        )
    try:
        n = sum(parameters["counts"])
        poses = np.frombuffer(members["poses"], dtype="<f8").reshape(n, 3)
        species = np.frombuffer(members["species"], dtype="<i4")
        saved = {
            "poses": poses,
            "species": species,
            "box": tuple(head["box"]),
            "state": members["state"],
            "rows": int(head["rows"]),
            "phi": float(head["phi"]),
        }
    except (KeyError, TypeError, ValueError) as e:
        raise ParameterError(
            f"checkpoint = {str(path)!r} is not a readable sesp packing checkpoint ({e!r})"
        ) from None
    return saved


class PackingRun:
    """The outcome of :func:`pack`.

    Attributes:
        table: one row per accepted increment: ``phi, number_density, z, z_nonrattler,
            rattler_fraction, pressure, energy, max_overlap, steps, rejected_steps,
            seconds, converged, jammed, stalled, rigid_fraction, spans, floppy_modes,
            sliding_fraction`` (``max_overlap`` in units of the thinnest thickness;
            ``rejected_steps``: relaxation steps of the bisection trials found crossing
            and discarded since the row before, so ``steps + rejected_steps`` is all
            the work behind a row; a transition's row is the trial that first found it
            crossing, kept until the bisection narrowed its bracket; ``stalled``: the
            relaxation was stopped by the stall guard, see ``stall_window``, and the
            row is not at rest (``converged`` false);
            ``rigid_fraction`` the largest rigid cluster's share of all bodies;
            ``sliding_fraction`` the share of contacts at the Coulomb limit, NaN
            without friction).
        rlp, rcp: packing fractions (NaN where not reached).
        onset: the first φ jammed by pressure, bisected like RLP (NaN where none).
            Frictionless non-spherical particles jam hypostatically (z < 6): the
            one-bar-per-contact game is then floppy at the onset and RLP comes later
            or not at all (NaN).
        rlp_method: how ``rlp`` was found ("spanning rigid cluster").
        frames: Configurations by label: ``"start"``, ``"onset"``, ``"rlp"``, ``"rcp"`` (when
            reached), ``"last"``, and with ``frame_every`` one ``"phi=0.3000"`` per
            multiple passed (the first accepted state at or past it).
        contacts: per frame label, a Polars table of its contact points (i, j, point,
            normal, depth, branch vector; with friction also ``ft``, the tangential
            force on j along (-ny, nx), and ``sliding``).
        parameters: what was run.
        resumed_at: rows the run read from its checkpoint (None: it started afresh).
    """

    resumed_at: int | None = None

    def __init__(self, raw: dict, shapes, species, start: Configuration, parameters: dict):
        rows = raw["rows"]
        self.table = pl.DataFrame(rows).with_columns(
            pl.col("steps").cast(pl.Int64),
            pl.col("rejected_steps").cast(pl.Int64),
            pl.col("converged").cast(pl.Boolean),
            pl.col("jammed").cast(pl.Boolean),
            pl.col("stalled").cast(pl.Boolean),
            pl.col("spans").cast(pl.Boolean),
            pl.col("floppy_modes").cast(pl.Int64),
        )
        self.parameters = parameters
        self.rlp_method = "spanning rigid cluster"
        self.frames: dict[str, Configuration] = {"start": start}
        self.contacts: dict[str, pl.DataFrame] = {}
        chosen = [(f"phi={f['phi']:.4f}", f) for f in raw.get("frames", [])]
        for label, f in [(k, raw[k]) for k in ("onset", "rlp", "rcp", "last")] + chosen:
            if f is None:
                continue
            prov = dict(parameters, method="pack", frame=label, phi=f["phi"])
            self.frames[label] = Configuration(f["poses"], shapes, f["box"], species, prov)
            # one row per contact patch: its centre of pressure and force direction,
            # force on j, torques about i's and j's origins, depth, overlap length, and
            # the bars it counts as (two for an extended contact: their points and
            # normals)
            two = f["bars"] > 1
            second = {
                f"{c}2": np.where(two, f[name][:, d], np.nan)
                for c, name, d in (
                    ("x", "bar2_point", 0),
                    ("y", "bar2_point", 1),
                    ("nx", "bar2_normal", 0),
                    ("ny", "bar2_normal", 1),
                )
            }
            self.contacts[label] = pl.DataFrame(
                {
                    "i": f["i"],
                    "j": f["j"],
                    "x": f["point"][:, 0],
                    "y": f["point"][:, 1],
                    "nx": f["normal"][:, 0],
                    "ny": f["normal"][:, 1],
                    "fx": f["force"][:, 0],
                    "fy": f["force"][:, 1],
                    "torque_i": f["torque"][:, 0],
                    "torque_j": f["torque"][:, 1],
                    "depth": f["depth"],
                    "length": f["length"],
                    "bx": f["branch"][:, 0],
                    "by": f["branch"][:, 1],
                    "bars": f["bars"].astype(np.int64),
                    "x1": f["bar1_point"][:, 0],
                    "y1": f["bar1_point"][:, 1],
                    "nx1": f["bar1_normal"][:, 0],
                    "ny1": f["bar1_normal"][:, 1],
                    **second,
                }
            )
            if f.get("sliding") is not None:
                # frictional: the tangential force on j along (-ny, nx), and whether the
                # contact slips at the Coulomb limit
                self.contacts[label] = self.contacts[label].with_columns(
                    ft=pl.Series(f["tangential"], dtype=pl.Float64),
                    sliding=pl.Series(f["sliding"], dtype=pl.Boolean),
                )
        self.rlp = raw["rlp"]["phi"] if raw["rlp"] is not None else math.nan
        self.onset = raw["onset"]["phi"] if raw["onset"] is not None else math.nan
        self.rcp = raw["rcp"]["phi"] if raw["rcp"] is not None else math.nan
        self.interrupted = bool(raw["interrupted"])
        #: the run ended because the box got smaller than twice the widest pair (too few
        #: particles for the density reached); rcp is then NaN unless reached before
        self.box_limited = bool(raw["box_limited"])
        #: relaxation steps after the last row: trials reverted since, and the trial past
        #: RCP that ended the run. With the table's ``steps`` and ``rejected_steps``,
        #: every relaxation step of the run
        self.steps_after_last_row = int(raw["steps_after_last_row"])

    @classmethod
    def _restore(cls, table, frames, contacts, scalars) -> PackingRun:
        """A run from its stored parts (a study's task file, :mod:`sesp.scene`)."""
        run = cls.__new__(cls)
        run.table = table
        run.frames = dict(frames)
        run.contacts = dict(contacts)
        run.parameters = dict(scalars["parameters"])
        run.rlp_method = str(scalars["rlp_method"])
        run.rlp, run.onset, run.rcp = (float(scalars[k]) for k in ("rlp", "onset", "rcp"))
        run.interrupted = bool(scalars["interrupted"])
        run.box_limited = bool(scalars["box_limited"])
        # None: stored by a version that did not record it
        run.steps_after_last_row = scalars.get("steps_after_last_row")
        run.resumed_at = scalars["resumed_at"]
        return run

    def rigidity(self, label: str | None = None, method: str = "pebble", tol: float = 1e-8):
        """Rigid clusters of frame ``label`` (:func:`sesp.rigidity.analyse`, with its
        ``method`` and ``tol``); by default ``"rlp"``, or ``"onset"`` where no rigid
        cluster spanned. A frictional run's frames are analysed with friction (a
        contact at the Coulomb limit is one bar)."""
        from .rigidity import analyse

        if label is None:
            label = "rlp" if "rlp" in self.contacts else "onset"
        if label not in self.contacts:
            raise ParameterError(
                f"label = {label!r}: frames with contacts are {list(self.contacts)}"
            )
        frictional = self.parameters.get("friction", 0.0) > 0
        return analyse(
            self.frames[label], self.contacts[label], method=method, tol=tol, friction=frictional
        )

    def write_gsd(self, path: str | Path) -> Path:
        """Writes every frame as a GSD trajectory in order of packing fraction (start,
        chosen increments, onset, RLP, RCP; each frame's provenance has its ``label``),
        for OVITO or freud; :func:`sesp.exchange.read_gsd` (``frame=None``) reads them."""
        from .exchange import write_gsd

        order = sorted(self.frames.items(), key=lambda kv: kv[1].packing_fraction)
        confs = [
            Configuration(c.poses, c.shapes, c.box, c.species, c.provenance | {"label": k})
            for k, c in order
        ]
        return write_gsd(path, confs)

    def write_parquet(self, path: str | Path) -> Path:
        """Writes the table with the parameters, rlp, rcp and the frames (as JSON) in
        the file metadata under ``sesp``, and a SHA-256 of both (``sesp_sha256``)."""
        path = _convert.new_file("path", path)
        meta = {
            "sesp_version": _sesp.__version__,
            "kind": "packing",
            "parameters": self.parameters,
            "rlp": self.rlp,
            "rcp": self.rcp,
            "rlp_method": self.rlp_method,
            "onset": self.onset,
            "frames": {
                k: {"poses": c.poses.tolist(), "box": list(c.box), "species": c.species.tolist()}
                for k, c in self.frames.items()
            },
            "shapes": [s.to_dict() for s in self.frames["start"].shapes],
        }
        _parquet.write(self.table, path, meta)
        return path

    def summary(self) -> str:
        """One line: RLP, pressure onset, RCP, increments, z_nr at RLP and onset, time."""
        last = self.table.row(-1, named=True)
        return (
            f"RLP ({self.rlp_method}) φ = {self.rlp:.4f}, onset φ = {self.onset:.4f}, "
            f"RCP φ = {self.rcp:.4f}; {len(self.table)} increments, z_nr at RLP = "
            f"{self._z_at(self.rlp):.3f}, at onset = {self._z_at(self.onset):.3f}, "
            f"{self.table['seconds'].sum():.1f} s; last φ = {last['phi']:.4f}"
        )

    def value_at(self, phi: float, column: str = "z_nonrattler") -> float:
        """``column`` of the table's row at packing fraction ``phi`` (e.g. ``run.rlp``);
        NaN where ``phi`` is NaN or no row has it."""
        if math.isnan(phi):
            return math.nan
        t = self.table.filter((pl.col("phi") - phi).abs() < 1e-12)
        return float(t[column][0]) if len(t) else math.nan

    def _z_at(self, phi: float) -> float:
        return self.value_at(phi, "z_nonrattler")

    def __repr__(self) -> str:
        return f"<PackingRun {self.summary()}>"


#: Hertz k: the protocol is invariant in it, and beyond these forces overflow (issue #31:
#: 1e300 ended in NaN poses)
STIFFNESS = (1e-12, 1e12)
#: bytes a packing holds per body (poses, forces, velocities, its Verlet list with each
#: pair's segment pairs, the network, the kept frames and their contacts, the result's
#: copies; measured ~1 kB for semicircles), per increment (a row in the engine, the
#: table and each checkpoint's copy) and per body of a frame kept by frame_every
BODY_BYTES = 4096
ROW_BYTES = 512
FRAME_BODY_BYTES = 512
#: increments (phi_max - phi_start) / phi_step beyond which pack warns: each is a
#: relaxation of every body
MANY_INCREMENTS = 10_000


def _check_size(shapes, counts, phi_start, phi_step, phi_max, frame_every) -> None:
    """Refuses, before anything runs, a packing whose start box cannot hold its bodies
    or whose state does not fit in memory, and warns of one with very many increments."""
    area = float(sum(k * s.area for k, s in zip(counts, shapes, strict=True)))
    reach = max(s.bounding_radius for s in shapes)
    side = math.sqrt(area / phi_start)
    if side < 4 * reach:
        need = math.ceil(sum(counts) * (4 * reach / side) ** 2)
        raise ParameterError(
            f"counts = {counts}: the start box at phi_start = {phi_start:g} is {side:.3g} "
            f"wide, less than 4 bounding radii ({4 * reach:.3g}), so a body would meet its "
            f"own periodic image; use at least {need} particles (or a lower phi_start)"
        )
    bodies = sum(counts)
    increments = max(phi_max - phi_start, 0.0) / phi_step
    frames = 0.0 if not frame_every else min(increments, 1.0 / frame_every)
    need = bodies * BODY_BYTES + increments * ROW_BYTES + frames * bodies * FRAME_BODY_BYTES
    _convert.memory(
        "counts" if bodies * BODY_BYTES >= increments * ROW_BYTES else "phi_step",
        counts if bodies * BODY_BYTES >= increments * ROW_BYTES else phi_step,
        need,
        f"a packing of {bodies} bodies with up to {increments:.3g} increments of "
        f"{phi_step:g} from phi_start to phi_max",
    )
    if increments > MANY_INCREMENTS:
        warnings.warn(
            f"pack: phi_step = {phi_step:g} takes up to {increments:.3g} increments from "
            f"phi_start = {phi_start:g} to phi_max = {phi_max:g}, each a relaxation of "
            f"{bodies} bodies (the default 0.02 takes {(phi_max - phi_start) / 0.02:.0f}; "
            "the transitions are bisected to `precision` in any case)",
            UserWarning,
            stacklevel=3,
        )


def start_configuration(shapes: list[Shape], counts: list[int], seed: int, phi_start: float):
    """The random dispersion a packing starts from (what :func:`pack` compresses, and
    what :func:`sesp.lammps.write_scene` hands LAMMPS): ``counts`` particles added at
    random, seeded, into the square box that holds them at ``phi_start``."""
    area = float(sum(k * s.area for k, s in zip(counts, shapes, strict=True)))
    start = disperse(
        shapes,
        math.sqrt(area / phi_start),
        counts=counts,
        seed=seed,
        max_failures=10**6,
        progress=False,
    )
    if start.stop_reason != "counts":
        raise ParameterError(
            f"phi_start = {phi_start!r} is above what random sequential addition "
            f"reached for these shapes (φ = {start.packing_fraction:.4f} at "
            "saturation); lower it"
        )
    return start


def pack(
    shapes,
    counts,
    seed: int = 0,
    phi_start: float = 0.1,
    phi_step: float = 0.02,
    precision: float = 1e-3,
    stiffness: float = 1.0,
    tolerance: float = 1e-4,
    relaxer: str = "auto",
    max_steps: int = 200_000,
    rcp_overlap: float = 0.05,
    onset_pressure: float = 1e-7,
    phi_max: float = 0.95,
    search_tolerance: float = 1e-3,
    dt_factor: float = 1.0,
    stall_window: int = 2000,
    rigidity: bool | str = True,
    frame_every: float | None = None,
    progress=None,
    checkpoint: str | Path | None = None,
    friction: float = 0.0,
    until: str = "rcp",
    early_verdict: bool = False,
) -> PackingRun:
    """Compress a random dispersion of ``counts`` particles of ``shapes`` to jamming
    and beyond; see the module docs.

    Args:
        shapes: a :class:`Shape` or a list (a mixture, e.g. bidisperse disks).
        counts: particles per shape (an int for one shape).
        seed: seed of the starting dispersion; the run is deterministic for a seed.
        phi_start: packing fraction of the starting dispersion (below what RSA reaches).
        phi_step, precision: increment away from / at the transitions.
        stiffness: Hertz k (F = k δ^{3/2}).
        tolerance: rest when every body's net force (and torque / bounding radius) is
            below this times the mean contact force.
        relaxer: ``"auto"`` (default): ``"lbfgs"`` without friction, ``"fire"`` with it;
            ``"lbfgs"`` (quasi-Newton on the elastic energy, frictionless only; FIRE
            takes over where the energy jumps. On the contact law's C¹ energy it was the
            fastest to rest on every shape measured, 2x faster than ``"fire"`` on
            semicircles, and FIRE had not relaxed n = 1, ψ = π in 6 CPU-minutes),
            ``"lbfgs-mass"`` (L-BFGS scaled by the bodies' masses of ``"fire-mass"``;
            fewer steps where stiff face contacts meet soft ones, e.g. n = 50, but not
            yet measured over replicas: it can jam a sample at another φ than
            ``"lbfgs"``, docs/benchmarks.md),
            ``"lbfgs-network"`` (L-BFGS started, once a relaxation has taken 200 steps,
            from the inverse of the contact network's stiffness; 500 n = 1 half-shapes
            from one state: 1.75x fewer steps to the next state at rest. Not yet
            measured over replicas either),
            ``"fire"`` (inertial, measured 2-3x faster to rest than overdamped),
            ``"fire-mass"`` (FIRE with a mass per body from its own contacts' stiffness,
            whose time step is stable by construction) or ``"overdamped"`` (velocity ∝
            force; the energy never rises). Measurements in docs/benchmarks.md; the
            run's ``parameters["relaxer"]`` names the one that ran.
        max_steps: relaxation steps per increment before giving up (the row then says
            ``converged = False``).
        rcp_overlap: RCP criterion, largest overlap / thinnest thickness.
        onset_pressure: jamming onset criterion, P / k.
        phi_max: stop here if RCP was not reached.
        search_tolerance: chord tolerance of the polylines that *find* contacts (SeSPs
            sampled finer are resampled to it for the run). Contacts are placed on the
            exact curves, so at 1e-3 (the default) and finer it trades speed only; at 1e-2
            a coarse search can merge two contacts of a nested pair into one, relaxations
            stall and jam early (docs/hard_cases.md, docs/accuracy_packing.md). φ uses
            the given shapes' areas.
        dt_factor: FIRE's time-step cap in units of the stiffest contact's 1/√K (1.0 is
            0.74 of the stability bound; larger is faster, see docs/accuracy_packing.md).
            For ``"fire-mass"`` the cap itself in its mass-weighted units, where every
            network is stable below √2 (1.0 is 0.71 of that bound).
        stall_window: a guard against relaxations that cannot reach rest: one stops
            as *stalled* (row column ``stalled``, and ``converged`` false: never
            counted as at rest, jammed or a transition) when over this many steps its
            energy changed by less than 1e-4 of itself and its worst residual, at the
            rate it fell over the last four such windows, would not reach
            ``tolerance`` within ``max_steps``; 0 never. A slow relaxation is not cut
            short.
        rigidity: find rigid clusters in every relaxed state and locate RLP: True or
            ``"pebble"`` by the pebble game (milliseconds), ``"matrix"`` by the rank of
            the rigidity matrix (:func:`sesp.rigidity.analyse`, tol 1e-8; exact for
            this geometry where the count is not, e.g. contacts on circular arcs, but a
            dense SVD per state: 0.5 s at 300 bodies, at most 3 000). False: ``rlp``
            and ``rigid_fraction`` are NaN; only the pressure onset and RCP are
            located, and the analysis's cost is saved.
        frame_every: keep a frame (and its contacts) of the first accepted state at or
            past every multiple of this packing fraction, e.g. 0.05 (None: only start,
            the transitions and the last state).
        progress: None (a bar for runs of 200+ particles), True/False, or a callable.
        checkpoint: a file path. The run writes its whole state there (atomically)
            after every accepted increment and at the end; called again with the same
            arguments and path, it resumes from the file instead of starting over and
            gives the uninterrupted run's result (wall times aside). A file written by
            a run with other arguments or another sesp version is refused.
        friction: Coulomb μ of every contact, 0 <= μ <= 4 (0: frictionless; see the
            module docs). The spring's energy ½ k_t ξ² depends on the overlap, so a
            stretched spring also pushes its bodies apart, by at most (μ²/6) F_n at the
            Coulomb limit (included in the pressure). Column ``sliding_fraction`` is the
            fraction of contacts within 1e-6 of the Coulomb limit, and
            :meth:`PackingRun.rigidity` plays those as one bar.
        until: ``"rcp"`` (the whole protocol), ``"onset"`` or ``"rlp"``: stop once that
            transition is located. Its rows are the full run's up to there, bit for bit;
            the later transitions are NaN. A study of φ_J alone saves the compression to
            RCP (``"rlp"`` needs ``rigidity``).
        early_verdict: judge a bisection trial that is reverted anyway (found jammed or
            too deep by an increment above 2 × ``precision``) before it is at rest, by
            wide margins (a residual within 100 tolerances, pressure 100 × the onset's,
            overlap 1.5 × ``rcp_overlap``). Such a trial is no row, and fewer steps are
            rejected. Off by default: where a trial so judged would have relaxed
            across its verdict (64 n = 1 half-shapes), the bisection takes another path
            and the rows change (docs/decisions.md). False relaxes every trial to rest.

    Ctrl-C stops within a few relaxation steps and raises :class:`sesp.Interrupted`
    whose ``partial`` is the PackingRun up to the last accepted increment (the one being
    relaxed is dropped; with ``checkpoint``, a rerun continues it).
    """
    shapes = shape_list(shapes)
    c = np.array(_convert.counts("counts", counts, len(shapes)), dtype=np.int64)
    if c.sum() < 2:
        raise ParameterError(f"counts = {counts!r}: a packing needs at least 2 particles")
    seed = _convert.seed_value(seed)
    for name, v in (
        ("phi_start", phi_start),
        ("phi_step", phi_step),
        ("precision", precision),
        ("phi_max", phi_max),
    ):
        _convert.fraction(name, v)
    for name, v in (
        ("stiffness", stiffness),
        ("tolerance", tolerance),
        ("rcp_overlap", rcp_overlap),
        ("onset_pressure", onset_pressure),
        ("search_tolerance", search_tolerance),
        ("dt_factor", dt_factor),
    ):
        _convert.positive(name, v)
    if not STIFFNESS[0] <= stiffness <= STIFFNESS[1]:
        raise ParameterError(
            f"stiffness = {stiffness!r} is out of range: {STIFFNESS[0]:g} <= stiffness <= "
            f"{STIFFNESS[1]:g} (the protocol does not depend on k: rest, onset and time "
            "step are relative to it; beyond, forces and energies overflow or underflow)"
        )
    if not isinstance(relaxer, str) or relaxer not in RELAXERS:
        raise ParameterError(f"relaxer = {relaxer!r} must be one of {RELAXERS}")
    steps = _convert.count("max_steps", max_steps)
    stall = _convert.count("stall_window", stall_window, minimum=0)
    if not (isinstance(rigidity, bool) or rigidity in ("pebble", "matrix")):
        raise ParameterError(
            f"rigidity = {rigidity!r} must be True or 'pebble' (the pebble game), 'matrix' "
            "(the rigidity matrix) or False"
        )
    matrix_tol = 1e-8 if rigidity == "matrix" else None
    if not isinstance(early_verdict, bool):
        raise ParameterError(f"early_verdict = {early_verdict!r} must be True or False")
    if until not in UNTIL:
        raise ParameterError(f"until = {until!r} must be one of {UNTIL}")
    if until == "rlp" and rigidity is False:
        raise ParameterError(
            "until = 'rlp' needs rigidity (RLP is the first spanning rigid cluster); "
            "with rigidity = False use until = 'onset' or 'rcp'"
        )
    friction = _convert.real("friction", friction)
    if not 0 <= friction <= MAX_FRICTION:
        raise ParameterError(
            f"friction = {friction!r} is out of range: 0 <= friction <= {MAX_FRICTION:g} "
            f"(Coulomb μ; above {MAX_FRICTION:g} a spring at the Coulomb limit makes its "
            "contact's normal stiffness negative, docs/decisions.md)"
        )
    if relaxer.startswith("lbfgs") and friction > 0:
        raise ParameterError(
            f"relaxer = {relaxer!r} with friction = {friction!r}: L-BFGS minimises an "
            "energy, and frictional forces derive from none; use relaxer 'fire', 'fire-mass' or "
            "'overdamped' with friction > 0"
        )
    relaxer = _sesp.relaxer_for(relaxer, friction)
    if frame_every is not None:
        frame_every = _convert.real("frame_every", frame_every)
        if not 0 < frame_every < 1:
            raise ParameterError(
                f"frame_every = {frame_every!r} is out of range: 0 < frame_every < 1 (or None)"
            )
    _check_size(shapes, [int(k) for k in c], phi_start, phi_step, phi_max, frame_every)
    thin = min(s.thickness for s in shapes)
    parameters = {
        "counts": [int(k) for k in c],
        "seed": seed,
        "phi_start": phi_start,
        "phi_step": phi_step,
        "precision": precision,
        "stiffness": stiffness,
        "tolerance": tolerance,
        "relaxer": relaxer,
        "max_steps": steps,
        "rcp_overlap": rcp_overlap,
        "onset_pressure": onset_pressure,
        "phi_max": phi_max,
        "search_tolerance": search_tolerance,
        "dt_factor": dt_factor,
        "stall_window": stall,
        "rigidity": rigidity,
        "frame_every": frame_every,
        "friction": friction,
        "until": until,
        "early_verdict": bool(early_verdict),
        "sesp_version": _sesp.__version__,
    }
    if checkpoint is not None:
        checkpoint = _convert.new_file("checkpoint", checkpoint)
    saved = _read_checkpoint(checkpoint, parameters, shapes) if checkpoint is not None else None
    if saved is not None:
        start = Configuration(saved["poses"], shapes, saved["box"], saved["species"])
    else:
        start = start_configuration(shapes, [int(k) for k in c], seed, phi_start)
    write = None
    if checkpoint is not None:
        head = {
            "parameters": parameters,
            "shapes": [sh.to_dict() for sh in shapes],
            "box": list(start.box),
        }
        start_members = {
            "poses": np.ascontiguousarray(start.poses, dtype="<f8").tobytes(),
            "species": np.ascontiguousarray(start.species, dtype="<i4").tobytes(),
        }

        def write(state: bytes, rows: int, phi: float) -> None:
            _container.write(
                checkpoint,
                _CHECKPOINT,
                head | {"rows": rows, "phi": phi},
                start_members | {"state": bytes(state)},
            )

    t0 = time.perf_counter()
    with progress_callback(progress, 0, int(c.sum()) >= 200, "pack", "increments", "φ") as cb:
        raw = _sesp.pack(
            [s._native for s in shapes],
            [int(v) for v in start.species],
            start.poses,
            start.box,
            float(stiffness),
            float(tolerance),
            steps,
            0.05 * thin,
            1e-9 * thin,
            relaxer,
            float(phi_step),
            float(precision),
            float(onset_pressure),
            float(rcp_overlap),
            float(phi_max),
            float(search_tolerance),
            float(dt_factor),
            stall,
            rigidity is not False,
            float(frame_every or 0.0),
            cb,
            None if saved is None else saved["state"],
            write,
            matrix_tol,
            friction,
            until,
            bool(early_verdict),
        )
    parameters = parameters | {"seconds": time.perf_counter() - t0}
    run = PackingRun(raw, shapes, start.species, start, parameters)
    run.resumed_at = None if saved is None else saved["rows"]
    failure = raw["failure"]
    if failure is not None:
        if isinstance(failure, KeyboardInterrupt):
            again = ""
            if checkpoint is not None:
                again = f"; rerun with checkpoint = {str(checkpoint)!r} to continue"
            raise Interrupted(
                f"packing interrupted at φ = {run.table['phi'][-1]:.4f}; "
                f"the run so far is in .partial{again}",
                run,
            ) from failure
        raise failure
    return run
