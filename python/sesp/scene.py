"""Scenes: one declarative description of a simulation, and the pipeline it calls for.

A :class:`Scene` names the particles (shapes and counts), the protocol (``"pairwise"``,
``"dispersion"`` or ``"packing"``), the physics (stiffness, relaxer, friction, rotation),
the observables wanted and the accuracy knobs. :func:`run` composes only the stages
those observables need: no pairwise table when only the excluded area is asked for, no
pebble game unless RLP or rigidity is, no compression past the onset (or RLP) when
nothing later is asked for (:meth:`Scene.until`), no g(r) or SODA unless asked, no
frames kept unless asked. Every :class:`SceneResult` records which stages ran and what each cost.

Scenes round-trip through TOML (:meth:`Scene.to_toml`, :meth:`Scene.from_toml`), and
``sesp run scene.toml`` runs one from the shell.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import polars as pl

from . import _parquet, _sesp
from .errors import ParameterError
from .packing import MAX_FRICTION, RELAXERS, STIFFNESS
from .shape import Shape

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

PROTOCOLS = ("pairwise", "dispersion", "packing")

#: observables each protocol can produce
OBSERVABLES = {
    "pairwise": ("excluded_area", "soda", "gofr"),
    "dispersion": ("packing_fraction", "soda", "gofr", "frames"),
    "packing": (
        "packing_fraction",
        "rlp",
        "rcp",
        "onset",
        "coordination",
        "pressure",
        "rigidity",
        "contacts",
        "soda",
        "gofr",
        "frames",
    ),
}

#: why an observable is not available in another protocol
_WHY = {
    "excluded_area": "the excluded area comes from pairwise Monte Carlo (protocol 'pairwise')",
    "rlp": "RLP is located by compressing a packing (protocol 'packing')",
    "rcp": "RCP is located by compressing a packing (protocol 'packing')",
    "onset": "the jamming onset is located by compressing a packing (protocol 'packing')",
    "coordination": "coordination needs a contact network: only packings have one",
    "pressure": "pressure needs contact forces: only packings have them",
    "rigidity": "rigidity needs a contact network: only packings have one",
    "contacts": "contacts are recorded for packings; dispersions do not overlap",
    "frames": "pairwise Monte Carlo has no configurations (use 'soda' for its placements)",
    "packing_fraction": "pairwise Monte Carlo places two particles, not a packing",
}

#: accuracy presets (issue #9 measures their error and cost: docs/accuracy*.md)
PRESETS = {
    # Derived from docs/accuracy.md (`sesp bench accuracy`), whose targets are errors of
    # about 1e-2 (fast), 3e-3 (default) and 1e-3 (publication) in each quantity: the
    # RSA deficit falls only as F^(-1/3) (1e-3 needs 1e7 failures in a 25 x 25 box,
    # 2.8 s); on semicircles search_tolerance 1e-2 was both worse (Δφ_J 0.012) and 1.7x
    # slower than 1e-3, and dt_factor 1.5 as accurate as 1.0 and 1.3x faster.
    "fast": {
        "samples": 100_000,
        "max_failures": 100_000,
        "phi_step": 0.04,
        "precision": 4e-3,
        "tolerance": 1e-3,
        "search_tolerance": 1e-3,
        "dt_factor": 1.5,
    },
    "default": {
        "samples": 1_000_000,
        "max_failures": 1_000_000,
        "phi_step": 0.02,
        "precision": 1e-3,
        "tolerance": 1e-4,
        "search_tolerance": 1e-3,
        "dt_factor": 1.0,
    },
    "publication": {
        "samples": 10_000_000,
        "max_failures": 10_000_000,
        "phi_step": 0.01,
        "precision": 2.5e-4,
        "tolerance": 1e-5,
        "search_tolerance": 1e-4,
        "dt_factor": 0.5,
    },
}

#: every accuracy knob a scene may set, and where it acts
ACCURACY_KNOBS = (
    "samples",
    "sampler",
    "max_failures",
    "phi_start",
    "phi_step",
    "precision",
    "tolerance",
    "max_steps",
    "rcp_overlap",
    "onset_pressure",
    "phi_max",
    "search_tolerance",
    "dt_factor",
    "stall_window",
    "gofr_bins",
    "gofr_r_max",
)


@dataclass
class Scene:
    """One simulation, declared.

    Attributes:
        protocol: ``"pairwise"``, ``"dispersion"`` or ``"packing"``.
        shapes: the particle shapes, as :class:`Shape` objects (TOML: their
            :meth:`Shape.to_dict` tables).
        counts: particles per shape (dispersion / packing; a dispersion with no counts
            places as many as fit).
        observables: what to measure; see :data:`OBSERVABLES` for each protocol.
        box: side of the square box of a dispersion (None: from the counts at
            ``target_fraction`` or 0.1).
        target_fraction: a dispersion stops at this packing fraction (None: saturation).
        stiffness: Hertz k of a packing's contacts.
        relaxer: ``"auto"`` (default: ``"lbfgs"`` without friction, ``"fire"`` with it),
            ``"fire"``, ``"fire-mass"``, ``"overdamped"``, ``"lbfgs"``, ``"lbfgs-mass"`` or
            ``"lbfgs-network"`` (how a packing's states are relaxed; see :func:`sesp.pack`).
        friction: Coulomb μ of a packing's contacts (0: frictionless, and no tangential
            state exists; > 0: a capped tangential spring per contact, and rigidity
            counts the contacts that hold as two bars).
        rotation: whether bodies turn; False is allowed only for frictionless disks,
            whose contacts exert no torque (the engine never integrates their angles;
            :meth:`effects` says what it integrates).
        preset: accuracy preset, ``"fast"``, ``"default"`` or ``"publication"``.
        accuracy: knob overrides on top of the preset (see :data:`ACCURACY_KNOBS`).
        seed, replicas: replica k runs with seed ``seed + k``.
        name: a label for tables and figures.
    """

    protocol: str
    shapes: list = field(default_factory=list)
    counts: list | None = None
    observables: list = field(default_factory=list)
    box: float | None = None
    target_fraction: float | None = None
    stiffness: float = 1.0
    relaxer: str = "auto"
    friction: float = 0.0
    rotation: bool = True
    preset: str = "default"
    accuracy: dict = field(default_factory=dict)
    seed: int = 0
    replicas: int = 1
    name: str = "scene"

    def __post_init__(self):
        # the containers are normalised here, with a ParameterError for the wrong type
        # (a TOML scene can hold anything); values are checked by problems()
        if isinstance(self.shapes, Shape | dict):
            self.shapes = [self.shapes]
        if not isinstance(self.shapes, list | tuple):
            raise ParameterError(
                f"shapes = {self.shapes!r} must be a list of shapes (TOML: [[shapes]] tables)"
            )
        self.shapes = [s if isinstance(s, Shape) else Shape.from_dict(s) for s in self.shapes]
        if isinstance(self.counts, int) and not isinstance(self.counts, bool):
            self.counts = [self.counts]
        if self.counts is not None:
            if not isinstance(self.counts, list | tuple):
                raise ParameterError(
                    f"counts = {self.counts!r} must be a list of non-negative integers, one "
                    "per shape"
                )
            self.counts = list(self.counts)
        if isinstance(self.observables, str):
            self.observables = [self.observables]
        if not isinstance(self.observables, list | tuple):
            raise ParameterError(
                f"observables = {self.observables!r} must be a list of observable names"
            )
        self.observables = list(self.observables)
        if not isinstance(self.accuracy, dict):
            raise ParameterError(
                f"accuracy = {self.accuracy!r} must be a table of knobs, some of {ACCURACY_KNOBS}"
            )
        self.accuracy = dict(self.accuracy)

    # -- validation -------------------------------------------------------------

    def problems(self) -> list[str]:
        """Every inconsistency of the scene, each a sentence naming the field."""
        out: list[str] = []
        if not isinstance(self.protocol, str) or self.protocol not in PROTOCOLS:
            return [f"protocol = {self.protocol!r} must be one of {PROTOCOLS}"]
        if not isinstance(self.name, str):
            out.append(f"name = {self.name!r} must be a string")
        if not self.shapes:
            out.append("shapes is empty: a scene needs at least one shape")
        allowed = OBSERVABLES[self.protocol]
        if not self.observables:
            out.append(f"observables is empty: ask for some of {allowed}")
        for o in self.observables:
            if not isinstance(o, str):
                out.append(f"observables: {o!r} is not an observable name (a string)")
                continue
            if o in allowed:
                continue
            if any(o in v for v in OBSERVABLES.values()):
                why = _WHY.get(o, f"a {self.protocol} scene does not produce it")
                out.append(
                    f"observables: {o!r} is not available with protocol = {self.protocol!r}: {why}"
                )
            else:
                known = sorted({x for v in OBSERVABLES.values() for x in v})
                out.append(f"observables: {o!r} is not an observable; known: {known}")
        if not isinstance(self.preset, str) or self.preset not in PRESETS:
            out.append(f"preset = {self.preset!r} must be one of {tuple(PRESETS)}")
        knobs_ok = True
        for k in self.accuracy:
            if k not in ACCURACY_KNOBS:
                out.append(f"accuracy.{k} is not an accuracy knob; known: {ACCURACY_KNOBS}")
                continue
            why = _knob_problem(k, self.accuracy[k])
            if why:
                out.append(why)
                knobs_ok = False
        if not isinstance(self.rotation, bool):
            out.append(f"rotation = {self.rotation!r} must be true or false")
        if not (
            isinstance(self.friction, int | float)
            and not isinstance(self.friction, bool)
            and 0 <= self.friction <= MAX_FRICTION
        ):
            out.append(
                f"friction = {self.friction!r} must be a number in "
                f"0 <= friction <= {MAX_FRICTION:g}"
            )
        elif self.friction > 0 and self.rotation is False:
            out.append(
                f"rotation = false with friction = {self.friction!r}: tangential forces "
                "exert torque, so even disks turn (and their rigidity is the (3, 3) game "
                "with two bars per holding contact, not the (2, 3) game of points)"
            )
        if (
            self.protocol != "packing"
            and _is_number(self.friction)
            and not math.isnan(self.friction)
            and self.friction > 0
        ):
            out.append(f"friction = {self.friction!r} has no effect in a {self.protocol} scene")
        if self.rotation is False and any(s.params["kind"] != "disk" for s in self.shapes):
            out.append(
                "rotation = false: only disks may skip rotation (their contacts exert no "
                "torque); a packing of non-round particles with frozen orientations is "
                "not this model"
            )
        if not (_is_number(self.stiffness) and STIFFNESS[0] <= self.stiffness <= STIFFNESS[1]):
            out.append(
                f"stiffness = {self.stiffness!r} must be a number in {STIFFNESS[0]:g} <= "
                f"stiffness <= {STIFFNESS[1]:g}"
            )
        if not isinstance(self.relaxer, str) or self.relaxer not in RELAXERS:
            out.append(f"relaxer = {self.relaxer!r} must be one of {RELAXERS}")
        elif self.relaxer.startswith("lbfgs") and self.friction:
            out.append(
                f"relaxer = {self.relaxer!r} with friction = {self.friction!r}: L-BFGS "
                "needs forces that derive from an energy (frictionless); use 'fire'"
            )
        if not (_is_int(self.replicas) and 1 <= self.replicas < 2**31):
            out.append(f"replicas = {self.replicas!r} must be an integer >= 1")
        if not (_is_int(self.seed) and 0 <= self.seed < 2**63):
            out.append(f"seed = {self.seed!r} must be an integer in [0, 2**63)")
        elif _is_int(self.replicas) and self.seed + self.replicas > 2**63:
            out.append(
                f"seed = {self.seed!r} with replicas = {self.replicas!r}: replica k runs "
                "with seed + k, which must stay below 2**63"
            )
        if not self.shapes:
            return out  # the checks below need a shape
        if self.protocol == "pairwise":
            if len(self.shapes) > 2:
                out.append(
                    f"shapes: pairwise Monte Carlo takes one or two shapes, not {len(self.shapes)}"
                )
            if self.counts is not None:
                out.append("counts: a pairwise scene places one pair; leave counts unset")
            return out
        if self.counts is not None:
            if len(self.counts) != len(self.shapes) or any(
                not _is_int(c) or not 0 <= c < 2**63 for c in self.counts
            ):
                out.append(
                    f"counts = {self.counts!r} must be {len(self.shapes)} "
                    "non-negative integers, one per shape"
                )
                return out
        if not knobs_ok:
            return out  # the checks below use the knobs
        if self.protocol == "packing":
            if self.counts is None or sum(self.counts) < 2:
                out.append("counts: a packing needs counts with at least 2 particles")
                return out
            if self.box is not None or self.target_fraction is not None:
                out.append(
                    "box / target_fraction: a packing's box follows from counts and "
                    "accuracy.phi_start; leave them unset"
                )
                return out
            area = sum(c * s.area for c, s in zip(self.counts, self.shapes, strict=True))
            reach = max(s.bounding_radius for s in self.shapes)
            phi = self.knob("phi_start")
            side = math.sqrt(area / phi)
            if side < 4 * reach:
                need = math.ceil(sum(self.counts) * (4 * reach / side) ** 2)
                out.append(
                    f"counts = {self.counts}: the box at φ = {phi:g} is {side:.3g} wide, less "
                    f"than 4 bounding radii ({4 * reach:.3g}); a body would meet its own "
                    f"image. Use at least {need} particles"
                )
        if self.protocol == "dispersion":
            reach = 2 * max(s.bounding_radius for s in self.shapes)
            if self.box is not None:
                if not (_is_number(self.box) and 2 * reach <= self.box < math.inf):
                    out.append(
                        f"box = {self.box!r} must be >= {2 * reach:.4g} (twice the sum "
                        "of the two largest bounding radii)"
                    )
                elif self.counts is not None:
                    area = sum(c * s.area for c, s in zip(self.counts, self.shapes, strict=True))
                    if area >= self.box**2:
                        out.append(
                            f"box = {self.box!r} is too small for counts = "
                            f"{self.counts}: their area {area:.4g} exceeds the box's "
                            f"{self.box**2:.4g}"
                        )
            elif self.counts is None:
                out.append("box: a dispersion needs a box side, or counts to size it")
            if self.target_fraction is not None and not (
                _is_number(self.target_fraction) and 0 < self.target_fraction < 1
            ):
                out.append(f"target_fraction = {self.target_fraction!r} must be a number in (0, 1)")
        return out

    def validate(self) -> Scene:
        """Raises :class:`ParameterError` listing every problem; returns the scene."""
        p = self.problems()
        if p:
            raise ParameterError("scene " + repr(self.name) + ":\n  - " + "\n  - ".join(p))
        return self

    def knob(self, name: str):
        """The value of accuracy knob ``name``: the override, else the preset's, else
        the function default."""
        if name in self.accuracy:
            return self.accuracy[name]
        preset = PRESETS.get(self.preset, PRESETS["default"])
        if name in preset:
            return preset[name]
        return _KNOB_DEFAULTS[name]

    # -- TOML -----------------------------------------------------------------

    def to_dict(self) -> dict:
        """A TOML- and JSON-ready dict (None fields left out)."""
        d = {}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name == "shapes":
                v = [s.to_dict() for s in v]
            if v is None:
                continue
            d[f.name] = v
        return d

    @classmethod
    def from_dict(cls, d: dict) -> Scene:
        """The scene :meth:`to_dict` wrote; unknown keys are an error."""
        names = {f.name for f in dataclasses.fields(cls)}
        bad = sorted(set(d) - names)
        if bad:
            raise ParameterError(f"scene keys {bad} are unknown; known: {sorted(names)}")
        if "protocol" not in d:
            raise ParameterError(
                "scene: protocol is required ('pairwise', 'dispersion' or 'packing')"
            )
        return cls(**d)

    def to_toml(self, path: str | Path | None = None) -> str:
        """The scene as TOML text, also written to ``path`` when given."""
        import tomli_w

        text = tomli_w.dumps(self.to_dict())
        if path is not None:
            Path(path).write_text(text)
        return text

    @classmethod
    def from_toml(cls, source: str | Path) -> Scene:
        """A scene from a TOML file path or TOML text (a one-line string without ``=``,
        or ending in ``.toml``, is a path)."""
        if not isinstance(source, str | Path):
            raise ParameterError(f"scene = {source!r} must be a TOML file path or TOML text")
        looks_like_path = isinstance(source, Path) or (
            "\n" not in source and ("=" not in source or source.strip().endswith(".toml"))
        )
        if looks_like_path:
            path = Path(source)
            if not path.is_file():
                raise ParameterError(f"scene = {str(source)!r}: no such TOML file")
            try:
                text = path.read_text()
            except (OSError, UnicodeDecodeError) as e:
                raise ParameterError(f"scene = {str(source)!r} cannot be read ({e})") from None
        else:
            text = source
        try:
            d = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise ParameterError(f"scene TOML does not parse: {e}") from None
        return cls.from_dict(d)

    def stages(self) -> list[str]:
        """The stages :func:`run` will run, in order: what the observables call for."""
        obs = set(self.observables)
        if self.protocol == "pairwise":
            st = ["pairwise"]
        elif self.protocol == "dispersion":
            st = ["rsa"]
        else:
            st = ["pack"]
            if "rigidity" in obs:
                st.append("rigidity")
        if "gofr" in obs:
            st.append("gofr")
        if "soda" in obs:
            st.append("soda")
        return st

    def effects(self) -> list[str]:
        """The physics a packing's dynamics integrates (empty for other protocols):
        ``"hertz"`` normal contacts always; ``"rotation"`` unless every body is a
        frictionless disk (whose contacts act through its centre, so the engine does
        not integrate its angle); ``"friction"`` (tangential springs) only when μ > 0."""
        if self.protocol != "packing":
            return []
        out = ["hertz"]
        disks = all(s.params["kind"] == "disk" for s in self.shapes)
        if self.friction > 0 or not disks:
            out.append("rotation")
        if self.friction > 0:
            out.append("friction")
        return out

    def until(self) -> str:
        """Where the compression stops (``sesp.pack``'s ``until``): at the onset when
        the onset is all that is asked for, at RLP when nothing beyond RLP and the
        rigidity there is, else at RCP (every other observable reads the RCP state or
        the rows up to it); the values of transitions not located are NaN. Empty for
        other protocols."""
        if self.protocol != "packing":
            return ""
        obs = set(self.observables)
        if obs <= {"onset"}:
            return "onset"
        if obs <= {"onset", "rlp", "rigidity"}:
            return "rlp"
        return "rcp"

    def wants_pebble_game(self) -> bool:
        """The pebble game runs only where RLP is located or rigidity is asked for."""
        return self.protocol == "packing" and bool({"rlp", "rigidity"} & set(self.observables))


def _is_int(v: object) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: object) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


#: each accuracy knob's type and range, as a converter of sesp._convert
_KNOB_KINDS = {
    "samples": "count",
    "max_failures": "count",
    "max_steps": "count",
    "stall_window": "count0",
    "gofr_bins": "count?",
    "phi_start": "fraction",
    "phi_step": "fraction",
    "precision": "fraction",
    "phi_max": "fraction",
    "tolerance": "positive",
    "rcp_overlap": "positive",
    "onset_pressure": "positive",
    "search_tolerance": "positive",
    "dt_factor": "positive",
    "gofr_r_max": "positive?",
    "sampler": "sampler",
}


def _knob_problem(name: str, value: object) -> str | None:
    """Why accuracy knob ``name`` cannot be ``value`` (None: it can)."""
    from . import _convert

    kind = _KNOB_KINDS[name]
    if kind.endswith("?"):
        if value is None:
            return None
        kind = kind[:-1]
    label = f"accuracy.{name}"
    try:
        if kind == "sampler":
            if value not in ("random", "stratified"):
                return f"{label} = {value!r} must be 'random' or 'stratified'"
        elif kind.startswith("count"):
            if isinstance(value, str):  # TOML has integers (and 1e6 as a float)
                return f"{label} = {value!r} must be a number, not a string"
            _convert.count(label, value, minimum=0 if kind == "count0" else 1)
        elif kind == "fraction":
            _convert.fraction(label, value)
        else:
            _convert.positive(label, value)
    except ParameterError as e:
        return str(e)
    return None


_KNOB_DEFAULTS = {
    "sampler": "random",
    "phi_start": 0.1,
    "max_steps": 200_000,
    "rcp_overlap": 0.05,
    "onset_pressure": 1e-7,
    "phi_max": 0.95,
    "stall_window": 2000,
    "gofr_bins": None,
    "gofr_r_max": None,
}


class SceneResult:
    """What :func:`run` computed.

    Attributes:
        scene: the scene.
        values: one dict per replica of the scalar observables (A_ex, φ, RLP, RCP, ...).
        tables: Polars tables by name (``"values"``, ``"gofr"``, ``"soda"``,
            ``"packing"``, ``"contacts"``; only those computed).
        frames: per replica, Configurations by label (only with ``"frames"``).
        runs: the underlying results per replica (PairResult, Configuration,
            PackingRun).
        stages: (stage, replica, seconds) of every stage that ran.
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        self.values: list[dict] = []
        self.tables: dict[str, pl.DataFrame] = {}
        self.frames: list[dict] = []
        self.runs: list = []
        self.stages: list[tuple[str, int, float]] = []
        self._parts: dict[str, list[pl.DataFrame]] = {}

    def _build_tables(self) -> None:
        """The tables from the parts the stages added, in order."""
        self.tables = {n: pl.concat(p, how="diagonal_relaxed") for n, p in self._parts.items()}

    def __getstate__(self) -> dict:
        # the tables are the parts concatenated: a pickle holds the parts once and
        # rebuilds the tables when loaded
        return {k: v for k, v in self.__dict__.items() if k != "tables"}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._build_tables()

    # -- files ------------------------------------------------------------------------

    def to_bytes(self) -> bytes:
        """The result as a container (:mod:`sesp._container`: JSON, Parquet tables and
        configurations, each hashed), what a study's task file holds:
        :meth:`from_bytes` restores it, values, tables, frames and runs, bit for bit."""
        from . import _container

        members: dict[str, bytes] = {}
        parts = {}
        for name, tables in self._parts.items():
            parts[name] = []
            for i, t in enumerate(tables):
                key = f"part/{name}/{i}"
                members[key] = _parquet.to_bytes(t, {"kind": "scene table part"})
                parts[name].append(key)
        frames = []
        for r, fr in enumerate(self.frames):
            frames.append({})
            for label, conf in fr.items():
                key = f"frame/{r}/{label}"
                members[key] = conf.to_parquet_bytes()
                frames[r][label] = key
        runs = [_run_to_members(run, f"run/{r}", members) for r, run in enumerate(self.runs)]
        header = {
            "scene": self.scene.to_dict(),
            "values": self.values,
            "stages": [list(x) for x in self.stages],
            "parts": parts,
            "frames": frames,
            "runs": runs,
        }
        return _container.dumps(TASK_KIND, _jsonable(header), members)

    @classmethod
    def from_bytes(cls, data: bytes, where: str = "<bytes>") -> SceneResult:
        """The result :meth:`to_bytes` wrote; a damaged or foreign file is a
        :class:`ParameterError` naming ``where``."""
        from . import _container
        from .configuration import Configuration

        head, members = _container.loads(data, TASK_KIND, "task", where)
        try:
            res = cls(Scene.from_dict(head["scene"]))
            res.values = [dict(v) for v in head["values"]]
            res.stages = [(str(a), int(b), float(c)) for a, b, c in head["stages"]]
            res._parts = {
                name: [_parquet.read(members[k], "task")[1] for k in keys]
                for name, keys in head["parts"].items()
            }
            res.frames = [
                {label: Configuration.read_parquet(members[k]) for label, k in fr.items()}
                for fr in head["frames"]
            ]
            res.runs = [_run_from_members(spec, members) for spec in head["runs"]]
        except (KeyError, TypeError, ValueError) as e:
            if isinstance(e, ParameterError):
                raise ParameterError(f"task = {where!r}: {e}") from None
            raise ParameterError(
                f"task = {where!r} is not a readable sesp task result ({type(e).__name__}: {e})"
            ) from None
        res._build_tables()
        return res

    @property
    def computed(self) -> list[str]:
        """Names of the stages that ran (each once)."""
        seen: list[str] = []
        for s, _, _ in self.stages:
            if s not in seen:
                seen.append(s)
        return seen

    def seconds(self) -> dict[str, float]:
        """Seconds per stage, summed over replicas."""
        out: dict[str, float] = {}
        for s, _, t in self.stages:
            out[s] = out.get(s, 0.0) + t
        return out

    def metadata(self) -> dict:
        """What the Parquet files carry: scene, stages and their cost, versions."""
        import numpy
        import polars

        return {
            "scene": self.scene.to_dict(),
            "effects": self.scene.effects(),
            "until": self.scene.until(),
            "stages": [{"stage": s, "replica": r, "seconds": t} for s, r, t in self.stages],
            "versions": {
                "sesp": _sesp.__version__,
                "python": sys.version.split()[0],
                "numpy": numpy.__version__,
                "polars": polars.__version__,
            },
        }

    def write(self, directory: str | Path) -> list[Path]:
        """Every table as ``<name>.parquet`` in ``directory`` (metadata under ``sesp``)."""
        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        meta = {"sesp": json.dumps(self.metadata())}
        out = []
        for name, t in self.tables.items():
            p = d / f"{name}.parquet"
            t.write_parquet(p, metadata=meta)
            out.append(p)
        return out

    def summary(self) -> str:
        """The observables and the cost of each stage, as printed by ``sesp run``."""
        lines = [
            f"scene {self.scene.name!r} ({self.scene.protocol}, "
            f"{self.scene.replicas} replica(s)); stages: {', '.join(self.computed)}"
        ]
        if self.scene.effects():
            lines.append("  effects: " + ", ".join(self.scene.effects()))
        if self.scene.until() not in ("", "rcp"):
            lines.append(f"  compressed until: {self.scene.until()}")
        t = self.tables.get("values")
        if t is not None:
            for row in t.iter_rows(named=True):
                lines.append("  " + ", ".join(_fmt(k, v) for k, v in row.items()))
        lines.append("  seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in self.seconds().items()))
        return "\n".join(lines)

    def __repr__(self) -> str:
        return f"<SceneResult {self.summary()}>"


#: the container kind of a study's task file (:meth:`SceneResult.to_bytes`)
TASK_KIND = "task result"


def _jsonable(obj):
    """``obj`` with numpy scalars as Python numbers (JSON has no numpy types)."""
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_jsonable(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, str | bytes):
        return obj.item()
    return obj


def _run_to_members(run, key: str, members: dict) -> dict:
    """One replica's run (PairResult, Configuration or PackingRun) as container members;
    returns its header entry."""
    from .configuration import Configuration
    from .packing import PackingRun
    from .pairwise import PairResult

    if isinstance(run, PairResult):
        members[key] = run.to_parquet_bytes()
        return {"type": "pairwise", "member": key}
    if isinstance(run, Configuration):
        members[key] = run.to_parquet_bytes()
        return {"type": "configuration", "member": key}
    if isinstance(run, PackingRun):
        members[f"{key}/table"] = _parquet.to_bytes(run.table, {"kind": "packing table"})
        frames, contacts = {}, {}
        for label, conf in run.frames.items():
            frames[label] = f"{key}/frame/{label}"
            members[frames[label]] = conf.to_parquet_bytes()
        for label, t in run.contacts.items():
            contacts[label] = f"{key}/contacts/{label}"
            members[contacts[label]] = _parquet.to_bytes(t, {"kind": "packing contacts"})
        return {
            "type": "packing",
            "table": f"{key}/table",
            "frames": frames,
            "contacts": contacts,
            "parameters": run.parameters,
            "rlp": run.rlp,
            "onset": run.onset,
            "rcp": run.rcp,
            "rlp_method": run.rlp_method,
            "interrupted": run.interrupted,
            "box_limited": run.box_limited,
            "steps_after_last_row": run.steps_after_last_row,
            "resumed_at": run.resumed_at,
        }
    raise ParameterError(f"a scene run of type {type(run).__name__} cannot be stored")


def _run_from_members(spec: dict, members: dict):
    from .configuration import Configuration
    from .packing import PackingRun
    from .pairwise import PairResult

    kind = spec["type"]
    if kind == "pairwise":
        return PairResult.read_parquet(members[spec["member"]])
    if kind == "configuration":
        return Configuration.read_parquet(members[spec["member"]])
    if kind == "packing":
        return PackingRun._restore(
            table=_parquet.read(members[spec["table"]], "task")[1],
            frames={k: Configuration.read_parquet(members[m]) for k, m in spec["frames"].items()},
            contacts={k: _parquet.read(members[m], "task")[1] for k, m in spec["contacts"].items()},
            scalars=spec,
        )
    raise ParameterError(f"a stored run of type {kind!r} is unknown")


def _fmt(k, v) -> str:
    if isinstance(v, float):
        return f"{k} = {v:.5g}"
    return f"{k} = {v}"


def run(scene: Scene | str | Path, progress=False) -> SceneResult:
    """Runs ``scene`` (a Scene, or a TOML path or text): only the stages its observables
    need (:meth:`Scene.stages`), each timed."""
    if not isinstance(scene, Scene):
        scene = Scene.from_toml(scene)
    scene.validate()
    return merge([_run_replica(scene, k, progress) for k in range(scene.replicas)])


def run_replica(scene: Scene, replica: int, progress=False, checkpoint=None) -> SceneResult:
    """Replica ``replica`` of ``scene`` alone (seed ``scene.seed + replica``): one task of
    a sweep. :func:`merge` of every replica in order is :func:`run`'s result, bit for
    bit. ``checkpoint``: a path where a packing scene checkpoints each increment and
    from which a rerun resumes (:func:`sesp.pack`)."""
    scene.validate()
    if not (isinstance(replica, int) and 0 <= replica < scene.replicas):
        raise ParameterError(
            f"replica = {replica!r} is out of range: 0 <= replica < {scene.replicas}"
        )
    res = _run_replica(scene, replica, progress, checkpoint)
    res._build_tables()
    return res


def _run_replica(scene: Scene, k: int, progress, checkpoint=None) -> SceneResult:
    """Replica ``k``'s values and table parts (its tables are left to the caller)."""
    res = SceneResult(scene)
    _replica(scene, k, res, progress, checkpoint)
    return res


def merge(parts: list[SceneResult]) -> SceneResult:
    """One scene's replica results (from :func:`run_replica`), in order, as one."""
    if not parts or any(p.scene != parts[0].scene for p in parts):
        raise ParameterError("parts must be a non-empty list of results of one scene")
    res = SceneResult(parts[0].scene)
    for p in parts:
        res.values += p.values
        res.frames += p.frames
        res.runs += p.runs
        res.stages += p.stages
        for name, tables in p._parts.items():
            res._parts.setdefault(name, []).extend(tables)
    res._build_tables()
    return res


@contextlib.contextmanager
def _timed(res: SceneResult, stage: str, replica: int):
    """Records the seconds of the enclosed stage in ``res.stages``."""
    t0 = time.perf_counter()
    try:
        yield
    finally:
        res.stages.append((stage, replica, time.perf_counter() - t0))


def _add(res: SceneResult, name: str, table: pl.DataFrame, replica: int, **cols):
    table = table.with_columns(
        pl.lit(replica).alias("replica"), *[pl.lit(v).alias(k) for k, v in cols.items()]
    )
    res._parts.setdefault(name, []).append(table)


def _replica(scene: Scene, k: int, res: SceneResult, progress, checkpoint=None) -> None:
    from . import analysis
    from .dispersion import disperse
    from .packing import pack
    from .pairwise import pairwise

    seed = scene.seed + k
    obs = set(scene.observables)
    kn = scene.knob
    shape_cols = _shape_columns(scene.shapes[0])
    values: dict = {"replica": k, "seed": seed, **shape_cols}
    frames: dict = {}
    gofr_frames: dict = {}
    if scene.protocol == "pairwise":
        keep = "allowed" if obs & {"soda", "gofr"} else "none"
        other = scene.shapes[1] if len(scene.shapes) > 1 else None
        with _timed(res, "pairwise", k):
            r = pairwise(
                scene.shapes[0],
                kn("samples"),
                seed=seed,
                other=other,
                keep=keep,
                sampler=kn("sampler"),
                progress=progress,
            )
        values.update(
            excluded_area=r.excluded_area,
            excluded_area_stderr=r.excluded_area_stderr,
            samples=r.samples,
        )
        res.runs.append(r)
        gofr_frames = {"pairwise": r}
    elif scene.protocol == "dispersion":
        box = scene.box
        if box is None:
            area = sum(c * s.area for c, s in zip(scene.counts, scene.shapes, strict=True))
            box = math.sqrt(area / (scene.target_fraction or 0.1))
        with _timed(res, "rsa", k):
            conf = disperse(
                scene.shapes,
                box,
                target_fraction=scene.target_fraction,
                max_failures=kn("max_failures"),
                seed=seed,
                counts=scene.counts,
                progress=progress,
            )
        values.update(
            packing_fraction=conf.packing_fraction,
            particles=conf.n,
            number_density=conf.number_density,
            stop_reason=conf.stop_reason,
        )
        res.runs.append(conf)
        gofr_frames = {"dispersion": conf}
        if "frames" in obs:
            frames["dispersion"] = conf
    else:
        want_rig = scene.wants_pebble_game()
        with _timed(res, "pack", k):
            run_ = pack(
                scene.shapes,
                scene.counts,
                seed=seed,
                phi_start=kn("phi_start"),
                phi_step=kn("phi_step"),
                precision=kn("precision"),
                stiffness=scene.stiffness,
                tolerance=kn("tolerance"),
                relaxer=scene.relaxer,
                max_steps=kn("max_steps"),
                rcp_overlap=kn("rcp_overlap"),
                onset_pressure=kn("onset_pressure"),
                phi_max=kn("phi_max"),
                search_tolerance=kn("search_tolerance"),
                dt_factor=kn("dt_factor"),
                stall_window=kn("stall_window"),
                rigidity=want_rig,
                progress=progress,
                checkpoint=checkpoint,
                friction=scene.friction,
                until=scene.until(),
            )
        res.runs.append(run_)
        values.update(
            onset=run_.onset,
            rcp=run_.rcp,
            box_limited=run_.box_limited,
            particles=int(sum(scene.counts)),
        )
        if want_rig:
            values["rlp"] = run_.rlp
        table = run_.table
        if not obs & {"coordination"}:
            table = table.drop("z", "z_nonrattler", "rattler_fraction")
        if not obs & {"pressure"}:
            table = table.drop("pressure", "energy")
        if not want_rig:
            table = table.drop("rigid_fraction", "spans", "floppy_modes")
        if scene.friction == 0:
            table = table.drop("sliding_fraction")  # no contact can slip
        _add(res, "packing", table, k, **shape_cols)
        if "coordination" in obs:
            for label in ("onset", "rlp", "rcp") if want_rig else ("onset", "rcp"):
                phi = getattr(run_, label)
                values[f"z_{label}"] = run_.value_at(phi, "z")
                values[f"z_nr_{label}"] = run_.value_at(phi, "z_nonrattler")
        if "rigidity" in obs:
            with _timed(res, "rigidity", k):
                label = "rlp" if "rlp" in run_.contacts else "onset"
                if label in run_.contacts:
                    rig = run_.rigidity(label)
                    values["rigid_fraction"] = rig.largest_cluster_fraction()
                    values["rigidity_frame"] = label
        if "contacts" in obs:
            for label, t in run_.contacts.items():
                _add(res, "contacts", t, k, frame=label)
        labels = [x for x in ("rlp", "rcp") if x in run_.frames]
        if not labels:
            labels = [x for x in ("onset", "last") if x in run_.frames][:1]
        gofr_frames = {x: run_.frames[x] for x in labels}
        if "frames" in obs:
            frames = dict(run_.frames)
    if "gofr" in obs:
        with _timed(res, "gofr", k):
            for label, data in gofr_frames.items():
                bins = kn("gofr_bins")
                if bins is None:  # pairwise tables bin by 960ths of the reach
                    bins = 48 if scene.protocol == "pairwise" else 100
                g = analysis.gofr(data, r_max=kn("gofr_r_max"), bins=bins)
                _add(res, "gofr", g, k, method=label, **shape_cols)
    if "soda" in obs:
        with _timed(res, "soda", k):
            for label, data in gofr_frames.items():
                _add(res, "soda", analysis.soda(data), k, method=label, **shape_cols)
    res.values.append(values)
    res.frames.append(frames)
    res._parts.setdefault("values", []).append(pl.DataFrame([values]))


def _shape_columns(s: Shape) -> dict:
    p = s.params
    if p["kind"] == "sesp":
        return {"n": float(p["n"]), "psi": float(p["psi"]), "thickness": float(p["thickness"])}
    return {"kind": p["kind"], "thickness": float(p["thickness"])}
