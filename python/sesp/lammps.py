"""LAMMPS export: a packing scene as rigid chains of overlapping discs.

LAMMPS has no thick-curve particle, so each SeSP becomes the field's usual stand-in: a
rigid body of discs of diameter t (the thickness) centred along the centre line at
arc-length spacing ``spacing`` x t, end discs on the ends (they are the capsule's round
caps). The chain is the capsule tube with scallops cut between neighbouring discs: on
a straight chain its area falls short by 1 - (π/4 - lens / t²) / spacing, lens being
the overlap of two neighbours (1.0 % at spacing 0.25, 4.3 % at 0.5, 21 % at 1;
:func:`chain_area` measures it on the real curve: 1.0 %, 4.0 %, 19 % on the semicircle
of thickness 0.2), and its
surface is *corrugated*, so two chains lock where two capsules would slide. Disks are
one disc each and exact.

:func:`write_lammps` writes into a folder:

- ``molecule.<k>.txt``: one molecule template per shape (the discs in the body frame),
  for ``create_atoms ... mol`` or ``fix deposit`` of more bodies;
- ``sesp.data``: the configuration (``atom_style hybrid sphere molecular``: one
  molecule per body, one atom type per shape);
- ``in.sesp``: the compression protocol: ``fix rigid/small`` bodies, frictionless
  ``pair_style granular`` Hertz contacts scaled so a disc pair's force is k δ^{3/2} as
  in sesp, viscous damping (overdamped relaxation), affine steps of the box
  (``fix deform ... remap x`` in one time step moves the bodies' centres of mass; the
  bodies keep the shapes they were read with, ``reinit no``) of ``phi_step``, each
  relaxed until the kinetic energy per body falls below ``ke_rest`` or ``max_steps``;
  a state is jammed when P / k > ``onset_pressure`` after its relaxation. LAMMPS cannot
  go back to the last unjammed state the way :func:`sesp.pack` does, so the script
  bisects the onset by *decompressing* a jammed state (step halved at each change of
  direction, O'Hern et al. 2003) down to ``precision``; it writes one line per
  relaxed state to ``rows.txt`` (φ, P/k, steps, jammed) and the onset φ to
  ``onset.txt``;
- ``sesp.json``: the shapes, the spacing, each shape's true and chain areas, and every
  protocol parameter.

φ in the script is Σ true areas / box area (what sesp reports), not the chain's area.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import sysconfig
import time
from pathlib import Path

import numpy as np
import polars as pl

from . import _convert, _sesp
from .configuration import Configuration
from .errors import ParameterError
from .shape import Shape


def disc_chain(shape: Shape, spacing: float = 0.5) -> np.ndarray:
    """Disc centres (k, 2) in the body frame: uniform in arc length along the centre
    line with gaps of at most ``spacing`` x thickness, both ends included (closed curves
    go round once). A disk is its own single disc."""
    spacing = _spacing(spacing)
    v = shape.vertices
    if len(v) == 1:
        return v.copy()
    if shape.closed:
        v = np.vstack([v, v[:1]])
    seg = np.hypot(*np.diff(v, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    gaps = max(1, math.ceil(s[-1] / (spacing * shape.thickness) - 1e-9))
    at = np.linspace(0.0, s[-1], gaps + 1)
    if shape.closed:
        at = at[:-1]
    return np.column_stack([np.interp(at, s, v[:, 0]), np.interp(at, s, v[:, 1])])


def chain_area(shape: Shape, spacing: float = 0.5, resolution: int = 1500) -> float:
    """Area of the union of :func:`disc_chain`'s discs, counted on a grid of
    ``resolution``² cells over the body (relative error ~1e-4 at the default)."""
    centres = disc_chain(shape, spacing)
    r = 0.5 * shape.thickness
    lo, hi = centres.min(axis=0) - r, centres.max(axis=0) + r
    h = float(max(hi - lo)) / resolution
    xs = np.arange(lo[0] + h / 2, hi[0], h)
    ys = np.arange(lo[1] + h / 2, hi[1], h)
    inside = 0
    for y in ys:  # row by row: memory stays at resolution x discs
        dx = xs[:, None] - centres[None, :, 0]
        dy = y - centres[None, :, 1]
        inside += int(np.count_nonzero((dx * dx + dy * dy <= r * r).any(axis=1)))
    return inside * h * h


def _spacing(spacing) -> float:
    spacing = _convert.real("spacing", spacing)
    if not 0.01 <= spacing <= 1.0:
        raise ParameterError(
            f"spacing = {spacing!r} is out of range: 0.01 <= spacing <= 1 (gap between "
            "disc centres in units of the thickness; 1 leaves the discs just touching)"
        )
    return spacing


def _atoms(conf: Configuration, chains: list[np.ndarray]) -> list[tuple]:
    """(atom id, type, x, y, diameter, molecule id, image x, image y) of every disc,
    bodies in order: positions wrapped into the box, the image flags saying where the
    body continues (LAMMPS unwraps a rigid body with them)."""
    lx, ly = conf.box
    rows = []
    for body, ((x, y, a), k) in enumerate(zip(conf.poses, conf.species, strict=True)):
        c, s = math.cos(a), math.sin(a)
        d = conf.shapes[k].thickness
        for px, py in chains[k]:
            ux, uy = x + c * px - s * py, y + s * px + c * py
            ix, iy = math.floor(ux / lx), math.floor(uy / ly)
            rows.append(
                (len(rows) + 1, int(k) + 1, ux - ix * lx, uy - iy * ly, d, body + 1, ix, iy)
            )
    return rows


def write_lammps(
    directory: str | Path,
    configuration: Configuration,
    spacing: float = 0.5,
    *,
    stiffness: float = 1.0,
    phi_step: float = 0.02,
    precision: float = 1e-3,
    onset_pressure: float = 1e-7,
    phi_max: float = 0.95,
    damping: float = 0.2,
    dt: float | None = None,
    max_steps: int = 200_000,
    ke_rest: float = 1e-20,
) -> dict:
    """Writes ``configuration`` and the compression protocol for LAMMPS into
    ``directory`` (see the module docs); returns what :file:`sesp.json` holds.

    Args:
        spacing: gap between disc centres along the centre line / thickness.
        stiffness: sesp's Hertz k (a disc pair's force is k δ^{3/2}).
        phi_step, precision, onset_pressure, phi_max: as in :func:`sesp.pack`.
        damping: viscous drag rate (F = -damping · m · v on every disc): overdamped
            when large against √(contact stiffness / mass); stable while
            damping · dt < 2.
        dt: time step (None: 0.05 of the period of the stiffest disc pair at an
            overlap of 5 % of the thinnest thickness).
        max_steps: relaxation steps per increment at most.
        ke_rest: rest when the kinetic energy per body falls below this.
    """
    if not isinstance(configuration, Configuration):
        raise ParameterError("configuration must be a sesp.Configuration")
    spacing = _spacing(spacing)
    for name, v in (("phi_step", phi_step), ("precision", precision), ("phi_max", phi_max)):
        _convert.fraction(name, v)
    for name, v in (
        ("stiffness", stiffness),
        ("onset_pressure", onset_pressure),
        ("damping", damping),
        ("ke_rest", ke_rest),
    ):
        _convert.positive(name, v)
    steps = _convert.count("max_steps", max_steps)
    conf = configuration
    shapes = conf.shapes
    chains = [disc_chain(s, spacing) for s in shapes]
    radius = [0.5 * s.thickness for s in shapes]
    # per-disc mass: each body weighs its true area (unit areal density)
    mass = [s.area / len(c) for s, c in zip(shapes, chains, strict=True)]
    if dt is None:
        # Hertz pair stiffness 1.5 k_n √(R δ) at δ = 5 % of the thinnest thickness
        thin = min(s.thickness for s in shapes)
        k_eff = 1.5 * stiffness * math.sqrt(0.05 * thin)
        dt = 0.05 * 2 * math.pi * math.sqrt(min(mass) / k_eff)
    dt = _convert.positive("dt", dt)
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    for k, c in enumerate(chains):
        lines = [
            f"# sesp {_sesp.__version__}: shape {k} as {len(c)} discs (spacing {spacing} t)",
            "",
            f"{len(c)} atoms",
            "",
            "Coords",
            "",
        ]
        lines += [f"{i + 1} {x:.17g} {y:.17g} 0" for i, (x, y) in enumerate(c)]
        lines += ["", "Types", ""] + [f"{i + 1} {k + 1}" for i in range(len(c))]
        lines += ["", "Diameters", ""]
        lines += [f"{i + 1} {shapes[k].thickness:.17g}" for i in range(len(c))]
        lines += ["", "Masses", ""] + [f"{i + 1} {mass[k]:.17g}" for i in range(len(c))]
        (out / f"molecule.{k}.txt").write_text("\n".join(lines) + "\n")
    atoms = _atoms(conf, chains)
    lx, ly = conf.box
    data = [
        f"sesp {_sesp.__version__}: {conf.n} bodies as rigid disc chains (spacing {spacing} t)",
        "",
        f"{len(atoms)} atoms",
        f"{len(shapes)} atom types",
        "",
        f"0 {lx:.17g} xlo xhi",
        f"0 {ly:.17g} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "",
        "Atoms # hybrid",
        "",
    ]
    # hybrid sphere molecular: id type x y z diameter density molecule, image flags
    data += [
        f"{i} {t} {x:.17g} {y:.17g} 0 {d:.17g} 1 {m} {ix} {iy} 0"
        for i, t, x, y, d, m, ix, iy in atoms
    ]
    (out / "sesp.data").write_text("\n".join(data) + "\n")
    area = float(sum(shapes[k].area for k in conf.species))
    # k_n per type pair so that k_n √R_eff = k (pair_style granular hertz: F = k_n a δ)
    coeffs = []
    for i in range(len(shapes)):
        for j in range(i, len(shapes)):
            r_eff = radius[i] * radius[j] / (radius[i] + radius[j])
            coeffs.append(
                f"pair_coeff {i + 1} {j + 1} hertz {stiffness / math.sqrt(r_eff):.17g} 0.0 "
                "damping velocity tangential linear_nohistory 0.0 0.0"
            )
    masses = [f"set type {k + 1} mass {m:.17g}" for k, m in enumerate(mass)]
    # chains are rigid bodies; a disk is one free disc (frictionless: its spin is idle)
    chain_types = [str(k + 1) for k, c in enumerate(chains) if len(c) > 1]
    disk_types = [str(k + 1) for k, c in enumerate(chains) if len(c) == 1]
    integrate = []
    if chain_types:
        integrate += [
            f"group chains type {' '.join(chain_types)}",
            # reinit no: a run re-reading a body from its atoms would take in the last
            # deform step's remap of them and shrink it
            "fix bodies chains rigid/small molecule reinit no",
        ]
    if disk_types:
        integrate += [f"group disks type {' '.join(disk_types)}", "fix free disks nve"]
    script = _SCRIPT.format(
        version=_sesp.__version__,
        masses="\n".join(masses),
        coeffs="\n".join(coeffs),
        integrate="\n".join(integrate),
        area=repr(area),
        k=repr(float(stiffness)),
        phi_step=repr(float(phi_step)),
        precision=repr(float(precision)),
        onset=repr(float(onset_pressure)),
        phi_max=repr(float(phi_max)),
        damping=repr(float(damping)),
        # drag per unit mass: fix viscous's γ is per atom, so scale it by each mass
        scale="".join(f" scale {k + 1} {m:.17g}" for k, m in enumerate(mass)),
        dt=repr(float(dt)),
        steps=steps,
        ke=repr(float(ke_rest) * conf.n),
        unjammed=repr(0.01 * float(onset_pressure)),
        cut=repr(0.5 * max(radius)),
        # a rigid body's atoms must all be seen from its centre of mass
        ghost=repr(2 * max(s.bounding_radius for s in shapes) + 3 * max(radius)),
    )
    (out / "in.sesp").write_text(script)
    meta = {
        "sesp_version": _sesp.__version__,
        "spacing": spacing,
        "shapes": [s.to_dict() for s in shapes],
        "discs": [len(c) for c in chains],
        "area": [s.area for s in shapes],
        "chain_area": [chain_area(s, spacing) for s in shapes],
        "bodies": conf.n,
        "atoms": len(atoms),
        "box": list(conf.box),
        "phi_start": area / (lx * ly),
        "species": [int(k) for k in conf.species],
        # a disk's orientation is not in its one disc: kept to restore the pose
        "angles": [float(a) for a in conf.poses[:, 2]],
        "protocol": {
            "stiffness": stiffness,
            "phi_step": phi_step,
            "precision": precision,
            "onset_pressure": onset_pressure,
            "phi_max": phi_max,
            "damping": damping,
            "dt": dt,
            "max_steps": steps,
            "ke_rest": ke_rest,
        },
        "provenance": conf.provenance,
    }
    meta["area_error"] = [c / a - 1 for c, a in zip(meta["chain_area"], meta["area"], strict=True)]
    (out / "sesp.json").write_text(json.dumps(meta, indent=1, default=float))
    return meta


def write_scene(directory: str | Path, scene, replica: int = 0, spacing: float = 0.5, **kw):
    """:func:`write_lammps` of a packing scene's replica: the start dispersion
    :func:`sesp.pack` would compress (same seed, ``phi_start``), the scene's stiffness
    and its knobs ``phi_step``, ``precision``, ``onset_pressure``, ``phi_max``; ``kw``
    overrides any argument of :func:`write_lammps`."""
    from .packing import start_configuration
    from .scene import Scene

    if not isinstance(scene, Scene):
        scene = Scene.from_toml(scene)
    scene.validate()
    if scene.protocol != "packing":
        raise ParameterError(
            f"scene {scene.name!r} has protocol = {scene.protocol!r}: only packing scenes "
            "export to LAMMPS"
        )
    if not (isinstance(replica, int) and 0 <= replica < scene.replicas):
        raise ParameterError(
            f"replica = {replica!r} is out of range: 0 <= replica < {scene.replicas}"
        )
    start = start_configuration(
        scene.shapes, list(scene.counts), scene.seed + replica, scene.knob("phi_start")
    )
    args = {
        "stiffness": scene.stiffness,
        **{k: scene.knob(k) for k in ("phi_step", "precision", "onset_pressure", "phi_max")},
    }
    return write_lammps(directory, start, spacing, **(args | kw))


_SCRIPT = """\
# sesp {version}: quasi-static compression of rigid disc chains (see sesp.lammps)
units lj
dimension 2
boundary p p p
atom_style hybrid sphere molecular
read_data sesp.data
{masses}
neighbor {cut} bin
neigh_modify delay 0 every 1 check yes exclude molecule/intra all
comm_modify vel yes cutoff {ghost}
pair_style granular
{coeffs}
{integrate}
fix plane all enforce2d
fix drag all viscous {damping}{scale}
timestep {dt}
compute pv all pressure NULL pair
variable area equal {area}
variable k equal {k}
variable phi equal v_area/(lx*ly)
variable p equal c_pv/v_k
compute kinetic all ke
variable ke equal c_kinetic
# at rest: still (kinetic energy per body below ke_rest) or clearly unjammed (P / k
# below 1 % of the onset criterion, sesp's early stop)
variable rest equal (v_ke<{ke})||(v_p<{unjammed})
thermo 0
thermo_style custom step v_phi v_p v_ke
thermo_modify norm no
variable dphi equal {phi_step}
variable dir equal 1
variable onset equal 0
print "phi p steps jammed" file rows.txt screen no
label increment
  variable target equal v_phi+v_dir*v_dphi
  variable s equal $(sqrt(v_phi/v_target))
  # affine step in one time step: fix deform remaps the bodies' centres of mass (their
  # shapes stay as read: reinit no)
  fix squeeze all deform 1 x scale ${{s}} y scale ${{s}} remap x
  run 1 post no
  unfix squeeze
  variable before equal step
  variable n0 equal ${{before}}
  fix rest all halt 50 v_rest > 0.5 error continue
  run {steps}
  unfix rest
  variable used equal step-v_n0
  # jammed: pressure above the criterion in a state at rest (as in sesp, a relaxation
  # cut off at max_steps does not count)
  variable jam equal (v_p>{onset})&&(v_used<{steps})
  variable j equal ${{jam}}
  print "$(v_phi:%.10f) $(v_p:%.6e) $(v_used) ${{j}}" append rows.txt screen no
  # O'Hern bisection: compress while unjammed, decompress while jammed, halving
  # the step at each change of direction, until the step is below the precision
  if "${{j}} == 1 && ${{dir}} == 1" then "variable dir equal -1" "variable dphi equal $(v_dphi/2)"
  if "${{j}} == 0 && ${{dir}} == -1" then "variable dir equal 1" "variable dphi equal $(v_dphi/2)"
  if "${{j}} == 1 && ${{dphi}} < {precision}" then "jump SELF done"
  if "$(v_phi) >= {phi_max}" then "jump SELF done"
  jump SELF increment
label done
write_dump all custom final.txt id mol x y ix iy modify sort id format float %.17g
print "$(v_phi:%.10f)" file onset.txt screen no
"""


def read_final(directory: str | Path, meta: dict | None = None) -> tuple[Configuration, float]:
    """The last state of a run as a :class:`Configuration` (poses fitted to each body's
    discs: the rotation and shift taking the chain onto them, least squares) and the
    largest distance of a disc from its fitted place (how rigid the bodies stayed)."""
    d = Path(directory)
    meta = meta or json.loads((d / "sesp.json").read_text())
    lines = (d / "final.txt").read_text().splitlines()
    lo_hi = [[float(v) for v in lines[k].split()] for k in (5, 6)]
    box = (lo_hi[0][1] - lo_hi[0][0], lo_hi[1][1] - lo_hi[1][0])
    a = np.array([[float(v) for v in line.split()] for line in lines[9:]])
    xy = a[:, 2:4] - [lo_hi[0][0], lo_hi[1][0]] + a[:, 4:6] * box
    shapes = [Shape.from_dict(s) for s in meta["shapes"]]
    chains = [disc_chain(s, meta["spacing"]) for s in shapes]
    species = np.array(meta["species"])
    poses, worst = [], 0.0
    mol = a[:, 1].astype(int)
    for body, k in enumerate(species):
        p, c = xy[mol == body + 1], chains[k]
        if len(c) == 1:
            poses.append([p[0, 0] - c[0, 0], p[0, 1] - c[0, 1], meta["angles"][body]])
            continue
        pc, cc = p.mean(axis=0), c.mean(axis=0)
        h = (c - cc).T @ (p - pc)
        angle = math.atan2(h[0, 1] - h[1, 0], h[0, 0] + h[1, 1])
        rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
        origin = pc - rot @ cc
        worst = max(worst, float(np.abs(c @ rot.T + origin - p).max()))
        poses.append([origin[0], origin[1], angle])
    poses = np.array(poses)
    poses[:, :2] %= box
    prov = {"method": "lammps", "spacing": meta["spacing"]}
    return Configuration(poses, shapes, box, species, prov), worst


class LammpsRun:
    """What :func:`run` read back from a finished LAMMPS protocol.

    Attributes:
        table: one row per relaxed state, in order: ``phi`` (true areas / box),
            ``pressure`` (P / k), ``steps``, ``jammed``.
        onset: the jamming onset φ the bisection ended on (NaN if φ_max came first).
        seconds: LAMMPS's wall time.
        meta: what :file:`sesp.json` holds.
        final: the last state as a :class:`Configuration` (:func:`read_final`); None
            when the run was stopped at its budget.
        rigid_error: the largest distance of a disc from its body's fitted place (NaN
            when stopped).
        stopped: whether LAMMPS was stopped at :func:`run`'s ``budget`` before its
            bisection ended; ``table`` then holds the states it had finished.
    """

    def __init__(
        self,
        table: pl.DataFrame,
        onset: float,
        seconds: float,
        meta: dict,
        final,
        stopped: bool = False,
    ):
        self.table, self.onset, self.seconds, self.meta = table, onset, seconds, meta
        self.final, self.rigid_error = final
        self.stopped = stopped

    def __repr__(self) -> str:
        states = len(self.table)
        end = "stopped at its budget" if self.stopped else f"onset φ = {self.onset:.4f}"
        return f"<LammpsRun {end}, {states} states, {self.seconds:.1f} s>"


def executable(lmp: str | Path | None = None) -> Path:
    """The LAMMPS executable: ``lmp``, else ``$SESP_LMP``, else the one the lammps
    wheel installed beside this Python (``pip install "sesp[lammps]"``), else ``lmp``
    on the PATH."""
    beside = Path(sysconfig.get_path("scripts")) / "lmp"
    found = (
        lmp
        or os.environ.get("SESP_LMP")
        or (str(beside) if beside.exists() else None)
        or shutil.which("lmp")
    )
    if not found or not Path(found).exists():
        raise FileNotFoundError(
            "no LAMMPS executable: pip install 'sesp[lammps]', or pass lmp= / set SESP_LMP"
        )
    return Path(found)


def _environment(exe: Path) -> dict:
    """The environment to run ``exe`` in: its MPI library (the mpich wheel's, in the
    environment's ``lib``) on ``LD_LIBRARY_PATH``."""
    # beside the executable's environment, or this Python's (a pyenv shim's is not)
    libs = [exe.resolve().parent.parent / "lib", Path(sys.prefix) / "lib"]
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = os.pathsep.join(
        [str(p) for p in libs if p.is_dir()] + [env.get("LD_LIBRARY_PATH", "")]
    ).rstrip(os.pathsep)
    return env


def read_rows(directory: str | Path) -> pl.DataFrame:
    """The relaxed states a LAMMPS protocol has written so far to ``rows.txt``: ``phi``,
    ``pressure`` (P / k), ``steps``, ``jammed`` (readable while LAMMPS runs)."""
    table = pl.read_csv(
        Path(directory) / "rows.txt", separator=" ", has_header=True, infer_schema_length=None
    ).rename({"p": "pressure"})
    return table.with_columns(pl.col("jammed").cast(pl.Boolean))


def run(
    directory: str | Path,
    lmp: str | Path | None = None,
    timeout: float | None = None,
    budget: float | None = None,
):
    """Runs the protocol :func:`write_lammps` wrote in ``directory`` with LAMMPS
    (:func:`executable`) and reads its rows and onset back as a :class:`LammpsRun`.
    LAMMPS from the PyPI wheel finds its MPI library in the environment's ``lib``, so
    that folder is put on ``LD_LIBRARY_PATH``. Raises RuntimeError with LAMMPS's last
    error line if it fails, and ``subprocess.TimeoutExpired`` after ``timeout`` seconds.
    With ``budget`` (seconds) LAMMPS is stopped then instead, and the run comes back
    ``stopped`` with the states it finished: a benchmark's lower bound on LAMMPS's time
    when relaxing every state to rest takes longer than one wants to wait."""
    d = Path(directory)
    exe = executable(lmp)
    env = _environment(exe)
    if budget is not None:
        budget = _convert.positive("budget", budget)
    for f in ("rows.txt", "onset.txt"):
        (d / f).unlink(missing_ok=True)
    t0 = time.perf_counter()
    stopped = False
    try:
        res = subprocess.run(
            [str(exe), "-in", "in.sesp", "-log", "log.lammps", "-screen", "none"],
            cwd=d,
            env=env,
            capture_output=True,
            text=True,
            timeout=budget if budget is not None else timeout,
        )
    except subprocess.TimeoutExpired:
        if budget is None:
            raise
        stopped = True
    seconds = time.perf_counter() - t0
    meta = json.loads((d / "sesp.json").read_text())
    if stopped:
        table = read_rows(d) if (d / "rows.txt").exists() else pl.DataFrame()
        return LammpsRun(table, math.nan, seconds, meta, (None, math.nan), stopped=True)
    if res.returncode != 0 or not (d / "onset.txt").exists():
        log = (d / "log.lammps").read_text() if (d / "log.lammps").exists() else res.stderr
        errors = [line for line in log.splitlines() if "ERROR" in line]
        raise RuntimeError(f"LAMMPS failed in {d}: {errors[-1] if errors else res.stderr[-500:]}")
    table = read_rows(d)
    onset = float((d / "onset.txt").read_text())
    if not table["jammed"][-1]:
        onset = math.nan
    return LammpsRun(table, onset, seconds, meta, read_final(d, meta))
