//! Quasi-static compression: the paper's packing protocol.
//!
//! From a non-overlapping configuration at φ₀, the box and all positions are scaled
//! affinely to raise φ by Δφ (equivalent to growing the particles), then the system
//! relaxes to rest; every increment records a row. Two transitions are located by
//! bisection of the increment down to `precision` (a crossing trial is reverted to the
//! last accepted state and Δφ halves; inside such a bracket an accepted trial halves Δφ
//! too), so they are found to that precision without fine steps everywhere. A trial
//! found crossing by an increment of at most 2 × `precision` is kept ([`Crossing`]):
//! if the probe half-way to it does not cross, that state is the transition's, and
//! it is not relaxed a second time from the probe (near a transition a relaxation
//! is slowest):
//!
//! - RLP: the first relaxed state whose largest rigid cluster (pebble game on the
//!   contact network, [`crate::rigidity::analyse`]) wraps the periodic box. Each row
//!   also says whether the state is *jammed* by pressure (P / k above
//!   `onset_pressure`); for frictionless packings the two coincide within the
//!   bisection's precision in the tests, and the onset is reported beside RLP. Both
//!   are bisected. Frictionless non-spherical particles jam *hypostatically*
//!   (z < 6, held by curvature): one bar per contact then leaves the (3, 3) game
//!   floppy and no rigid cluster spans at the onset; RLP comes later or not at all.
//!   A relaxation also stops once its pressure scale falls to 1 % of `onset_pressure`:
//!   the state is then unjammed by that criterion, and chasing its last overlaps to
//!   zero is the slowest part of an unjammed relaxation;
//! - RCP: the last relaxed state whose largest overlap stays below `rcp_overlap` × the
//!   thinnest particle thickness; beyond it contacts are aphysical. Where the first
//!   jammed trial is already that deep (stiff faces), the onset is bisected
//!   [`ONSET_REFINEMENT`] times finer than `precision` before RCP is settled. Past
//!   the onset the increment starts small and doubles ([`GALLOP`]), since RCP is
//!   usually a few `precision` above it.
//!
//! A trial found crossing by an increment above 2 × `precision` is reverted whatever its
//! rest looks like; only its verdict counts. With [`PackSpec::early_verdict`] it is
//! judged once it is near force balance and past a transition by wide margins, instead
//! of being relaxed to rest: a jammed trial well above the onset creeps towards its rest
//! for thousands of steps that no row would show. A relaxation also asks the monitor
//! to go on every [`POLL_STEPS`] steps, so a stop (Ctrl-C) drops the trial being
//! relaxed instead of waiting for it; the run then stands at its last accepted
//! increment, as its last checkpoint does.

use super::forces::{round_flags, PairContact, System};
use super::friction::Spring;
use super::relax::{relax_from, relax_watched, Progress, RelaxSpec};
use crate::error::{Result, SespError};
use crate::geometry::{PeriodicBox, Pose, Shape, ShapeKind};
use crate::sampling::streams::Monitor;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// How much finer than `precision` the onset is bisected when the first jammed trial
/// is already past `rcp_overlap` (six more halvings): 32 n = 8 rings (t = 0.1) jam at
/// φ ≈ 0.152, where one step of 1e-3 presses their faces 5 % of the thickness deep.
pub const ONSET_REFINEMENT: f64 = 64.0;

/// Past the onset the increment restarts from the bisection's last (at least this ×
/// `precision`) and doubles after every accepted state, up to `phi_step`: RCP lies
/// within a few `precision` of the onset for most shapes (500 semicircles: 0.0025;
/// n = 4 half-shapes: 0.0006; rings: within one step), and a jammed state compressed
/// by `phi_step` at once (13 % of φ for rings at 0.15) relaxes for thousands of steps
/// only to be found too deep, then again at half that, and so on.
pub const GALLOP: f64 = 0.5;

/// The transition after which a compression run stops: the later ones (and the
/// compression past the first) cost time a study of the earlier one does not need.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Until {
    /// The jamming onset (pressure), located to `precision`.
    Onset,
    /// Random loose packing (first spanning rigid cluster); needs `rigidity`.
    Rlp,
    /// Random close packing: the whole protocol (the default).
    #[default]
    Rcp,
}

/// Settings of a compression run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PackSpec {
    /// Relaxation settings at every increment.
    pub relax: RelaxSpec,
    /// Packing-fraction increment away from the transitions.
    pub phi_step: f64,
    /// Bisection stops when the increment is below this.
    pub precision: f64,
    /// Jamming onset: P / k above this in a relaxed state.
    pub onset_pressure: f64,
    /// RCP: largest overlap / thinnest thickness must stay below this.
    pub rcp_overlap: f64,
    /// Stop here if RCP was not reached.
    pub phi_max: f64,
    /// Chord tolerance of the polylines that *search* contacts: SeSPs sampled finer are
    /// resampled to this for the run. Contacts are placed on the exact curves, so at
    /// 1e-3 and finer this sets speed, not forces; a coarse search can merge two
    /// contacts of a nested pair (docs/hard_cases.md). The packing fraction uses the
    /// given shapes' areas.
    pub search_tolerance: f64,
    /// Whether to run the pebble game on every relaxed state and locate RLP (false:
    /// rows carry no rigidity, `rlp` stays None; the game is the costliest
    /// observable of a row after the relaxation).
    pub rigidity: bool,
    /// With `rigidity`, decide it by the rank of the rigidity matrix with this relative
    /// singular-value cut ([`crate::rigidity::analyse_matrix`]) instead of the pebble
    /// game: exact for this geometry where the count is not (contacts on circular
    /// arcs), at the price of a dense SVD per state (0.5 s at 300 bodies).
    pub matrix_tol: Option<f64>,
    /// Keep a frame of the first accepted state at or past every multiple of this
    /// packing fraction (0: none beyond start, transitions and last).
    pub frame_every: f64,
    /// Stop once this transition is located (RCP, φ_max and the box's size stop the
    /// run in any case). The rows up to there are the same bits as a full run's.
    pub until: Until,
    /// Whether a bisection trial that will be reverted anyway (found crossing by an
    /// increment above 2 × `precision`, so never kept) may be judged before rest:
    /// once its residual is within [`EARLY_RESIDUAL`] × the tolerance and it is
    /// jammed by [`EARLY_MARGIN`] × `onset_pressure` or deeper than
    /// [`EARLY_OVERLAP`] × `rcp_overlap`. Such a state is no result (no row, no frame);
    /// only its verdict halves the increment, so the rows are those of a run without
    /// it wherever the margins hold, and the saving is in `rejected_steps`. They do
    /// not always hold: a 64-body n = 1 run takes another path with it (the binding's
    /// default is off).
    pub early_verdict: bool,
}

/// An early verdict waits until the worst residual is within this many tolerances:
/// the pressure and overlaps of a state that close to force balance are those of its
/// rest to within the margins below.
pub const EARLY_RESIDUAL: f64 = 100.0;
/// An early "jammed" needs the pressure scale this many times `onset_pressure`.
pub const EARLY_MARGIN: f64 = 100.0;
/// An early "too deep" needs the largest overlap this many times `rcp_overlap`.
pub const EARLY_OVERLAP: f64 = 1.5;
/// A relaxation asks the monitor whether to go on every this many steps
/// ([`Monitor::keep_going`]): at 500 bodies about half a second.
pub const POLL_STEPS: u64 = 16;

/// One increment's observables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Packing fraction.
    pub phi: f64,
    /// Bodies per unit area.
    pub density: f64,
    /// Contacts (patches) per body, all bodies (2 × contacts / N).
    pub z: f64,
    /// Contacts per body among non-rattlers.
    pub z_nonrattler: f64,
    /// Fraction of bodies that are rattlers.
    pub rattlers: f64,
    /// Virial pressure Σ branch·F / (2 A).
    pub pressure: f64,
    /// Elastic energy.
    pub energy: f64,
    /// Largest overlap over the thinnest thickness.
    pub max_overlap: f64,
    /// Relaxation steps.
    pub steps: u64,
    /// Relaxation steps of the trials discarded since the previous row (bisection
    /// trials found crossing, reverted and not kept as the transition's state): with
    /// `steps`, the whole work of the row.
    pub rejected_steps: u64,
    /// Whether the relaxation met the rest criterion. A state that missed it is no
    /// result: it is never jammed, spanning or the RCP state.
    pub converged: bool,
    /// Whether it stopped stalled ([`RelaxSpec::stall_window`]), short of rest.
    pub stalled: bool,
    /// Wall time of the increment.
    pub seconds: f64,
    /// Bodies in the largest rigid cluster / all bodies (NaN when rigidity is off).
    pub rigid_fraction: f64,
    /// Whether the largest rigid cluster wraps the box.
    pub spans: bool,
    /// Floppy modes of the non-rattlers' network (the trivial ones included).
    pub floppy_modes: u64,
    /// Whether this state counts as jammed (onset criterion).
    pub jammed: bool,
    /// Fraction of the contacts slipping at the Coulomb limit (0 when μ = 0; not NaN,
    /// so that rows compare equal bit for bit).
    pub sliding: f64,
}

/// A saved state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Poses.
    pub poses: Vec<Pose>,
    /// Box.
    pub pbox: PeriodicBox,
    /// Packing fraction.
    pub phi: f64,
    /// Contact network.
    pub network: Vec<PairContact>,
    /// Tangential springs of `network`'s contacts, in its order (empty when μ = 0).
    pub springs: Vec<Spring>,
}

/// The outcome of a compression run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Packing {
    /// One row per accepted increment (the start included).
    pub rows: Vec<Row>,
    /// The first state jammed by pressure, if reached.
    pub onset: Option<Frame>,
    /// The RLP state (first spanning rigid cluster), if reached.
    pub rlp: Option<Frame>,
    /// The RCP state, if reached.
    pub rcp: Option<Frame>,
    /// The last accepted state.
    pub last: Frame,
    /// The last accepted state at rest (converged): RCP is taken from it.
    pub rest: Option<Frame>,
    /// States kept by [`PackSpec::frame_every`], in order of φ.
    pub frames: Vec<Frame>,
    /// Whether the monitor stopped the run.
    pub interrupted: bool,
    /// Whether the run stopped because the box became smaller than twice the widest
    /// pair of bodies (too few bodies for that density).
    pub box_limited: bool,
    /// The increment the next trial uses (halved near a transition): with `last`,
    /// the bracket and the transitions found, all a [`resume`] needs.
    pub step: f64,
    /// The φ of the last trial found crossing while a transition is being bisected
    /// (infinite when none): the upper end of the bracket.
    pub bracket: f64,
    /// The increment right after that trial was rejected (half the one that found it).
    pub bracket_step: f64,
    /// That trial's state, when its increment was at most 2 × `precision`.
    pub top: Option<Crossing>,
    /// Steps of the rejected trials not yet counted in a row; at the end of a run,
    /// those after its last row (the trial past RCP included): with the rows' `steps`
    /// and `rejected_steps`, every relaxation step of the run.
    pub rejected_steps: u64,
}

/// A bisection trial found crossing by an increment of at most 2 × `precision`, with
/// its row. The increment then halves to at most `precision` and stops halving: if
/// the probe half-way does not cross, the next trial would be this φ again, relaxed
/// from the probe, and this state (compressed by twice that last increment) is taken
/// instead. Its relaxation, just past a transition, is among a run's slowest: a third
/// of all steps of 500 semicircles to the onset (docs/benchmarks.md). A trial found
/// crossing by a larger increment is not kept: a jump that large can jam a state that
/// slower compression does not (then the bracket is dropped, as below).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// The relaxed state.
    pub frame: Frame,
    /// Its row (its relaxation's steps are counted here, not in `rejected_steps`).
    pub row: Row,
}

/// First bytes of a serialised [`Packing`]: the format is postcard's encoding of these
/// structs, which changes with them, so a checkpoint is read only by the version
/// that wrote it.
const MAGIC: &str = concat!("sesp-packing ", env!("CARGO_PKG_VERSION"), " format 5\n");

impl Packing {
    /// The run as bytes (f64 bit for bit), for checkpoints: [`Packing::from_bytes`]
    /// reads them back and [`resume`] continues from them.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = MAGIC.as_bytes().to_vec();
        // Serialising plain structs of numbers and vectors cannot fail.
        out.extend(postcard::to_stdvec(self).expect("a Packing always serialises"));
        out
    }

    /// Reads [`Packing::to_bytes`]; refuses bytes of another sesp version or damaged ones.
    pub fn from_bytes(bytes: &[u8]) -> Result<Packing> {
        let body = bytes.strip_prefix(MAGIC.as_bytes()).ok_or_else(|| {
            let head = String::from_utf8_lossy(&bytes[..bytes.len().min(MAGIC.len())]);
            SespError::invalid(
                "checkpoint",
                format!("starting {:?}", head.trim_end()),
                format!("a packing checkpoint written by {}", MAGIC.trim_end()),
            )
        })?;
        postcard::from_bytes(body).map_err(|e| {
            SespError::invalid(
                "checkpoint",
                format!("{} bytes", bytes.len()),
                format!("undamaged ({e})"),
            )
        })
    }
}

/// The network's contacts as the rigidity analysis sees them: each patch with its bars
/// (two for an extended patch).
pub fn contact_bars(network: &[PairContact]) -> Vec<crate::rigidity::ContactBar> {
    network
        .iter()
        .map(|c| {
            let p = &c.patch;
            crate::rigidity::ContactBar {
                i: c.i,
                j: c.j,
                branch: c.branch,
                point: p.bar_points[0],
                normal: p.bar_normals[0],
                second: (p.bars > 1).then_some((p.bar_points[1], p.bar_normals[1])),
            }
        })
        .collect()
}

/// Rattlers removed iteratively by the crate's one rule
/// ([`crate::rigidity::min_contacts`] bars, or
/// [`crate::rigidity::MIN_FRICTIONAL_CONTACTS`] contacts with `friction`): a body held
/// by fewer among the remaining bodies is a rattler, and removing it may make its
/// neighbours rattlers.
pub fn rattlers(
    shapes: &[Shape],
    species: &[u32],
    network: &[PairContact],
    friction: bool,
) -> Vec<bool> {
    let need = crate::rigidity::needed_contacts(&round_flags(shapes, species), friction);
    rattlers_needing(&need, network, friction)
}

/// [`rattlers`] with each body's needed count given.
fn rattlers_needing(need: &[u32], network: &[PairContact], friction: bool) -> Vec<bool> {
    let mut pairs: Vec<(u32, u32)> = Vec::with_capacity(network.len());
    for c in network {
        let bars = if friction { 1 } else { c.patch.bars.max(1) };
        pairs.extend(std::iter::repeat_n((c.i, c.j), bars as usize));
    }
    crate::rigidity::rattlers(need, &pairs)
}

fn row(
    sys: &System,
    out: &super::relax::RelaxOutcome,
    phi: f64,
    spec: &PackSpec,
    thin: f64,
    seconds: f64,
) -> Result<Row> {
    let n = sys.species.len() as f64;
    let area = sys.pbox.lx * sys.pbox.ly;
    // With rigidity on, the network analysis removes the rattlers (the same rule) on
    // its way to the game; without it, they are counted here. With friction a contact
    // that holds is two bars, a slipping one one bar.
    let frictional = spec.relax.friction > 0.0;
    let slip: Vec<bool> = out.springs.iter().map(|s| s.sliding).collect();
    let sliding = frictional.then_some(slip.as_slice());
    let analysis = if spec.rigidity {
        let disk = round_flags(sys.shapes, sys.species);
        let bars = contact_bars(&out.network);
        Some(match spec.matrix_tol {
            None => {
                let r = crate::rigidity::analyse_contacts(&disk, &bars, sliding, &sys.pbox)?;
                let (largest, spans) = (r.largest_fraction(), r.spans());
                (r.rattler, largest, spans, r.game.floppy_modes)
            }
            Some(tol) => {
                let centres: Vec<[f64; 2]> = sys.poses.iter().map(|p| [p.x, p.y]).collect();
                let r = crate::rigidity::analyse_matrix(
                    &disk, &centres, &bars, sliding, &sys.pbox, tol,
                )?;
                let (largest, spans) = (r.largest_fraction(), r.spans());
                (r.rattler, largest, spans, r.matrix.floppy_modes)
            }
        })
    } else {
        None
    };
    let rat = match &analysis {
        Some(a) => a.0.clone(),
        None => rattlers(sys.shapes, sys.species, &out.network, frictional),
    };
    let kept = rat.iter().filter(|&&r| !r).count();
    let inner = out
        .network
        .iter()
        .filter(|c| !rat[c.i as usize] && !rat[c.j as usize])
        .count();
    let pressure = out.forces.virial / (2.0 * area);
    // rigid clusters only where one can exist: some body outside the rattlers
    let rig = analysis.filter(|_| kept > 0);
    Ok(Row {
        phi,
        density: n / area,
        z: 2.0 * out.contacts as f64 / n,
        z_nonrattler: if kept > 0 {
            2.0 * inner as f64 / kept as f64
        } else {
            0.0
        },
        rattlers: 1.0 - kept as f64 / n,
        pressure,
        energy: out.forces.energy,
        max_overlap: out.forces.max_depth / thin,
        steps: out.steps,
        rejected_steps: 0,
        converged: out.converged,
        stalled: out.stalled,
        seconds,
        rigid_fraction: match &rig {
            Some(r) => r.1,
            None if spec.rigidity => 0.0,
            None => f64::NAN,
        },
        spans: rig.as_ref().is_some_and(|r| r.2),
        floppy_modes: rig.as_ref().map_or(0, |r| r.3),
        // jammed: at rest, with a backbone (not every body a rattler), and pressed
        jammed: kept > 0 && out.converged && pressure / spec.relax.stiffness > spec.onset_pressure,
        sliding: match slip.len() {
            0 => 0.0,
            m => slip.iter().filter(|&&s| s).count() as f64 / m as f64,
        },
    })
}

/// What an early verdict ([`PackSpec::early_verdict`]) judges a trial by.
struct Judged<'a> {
    spec: &'a PackSpec,
    thin: f64,
    area: f64,
    /// Contacts each body needs not to be a rattler.
    need: &'a [u32],
    onset_found: bool,
}

impl Judged<'_> {
    /// Whether the state, not yet at rest, crosses a transition by the margins: jammed
    /// (pressed, with a backbone) while the onset is still sought, or too deep for RCP.
    fn crosses(&self, now: &Progress) -> bool {
        let spec = self.spec;
        if now.residual() > EARLY_RESIDUAL * spec.relax.tolerance {
            return false;
        }
        let deep = now.forces.max_depth / self.thin > EARLY_OVERLAP * spec.rcp_overlap;
        let pressure = now.forces.virial / (2.0 * self.area) / spec.relax.stiffness;
        let pressed = !self.onset_found
            && pressure > EARLY_MARGIN * spec.onset_pressure
            && rattlers_needing(self.need, now.network, spec.relax.friction > 0.0)
                .iter()
                .any(|&rattler| !rattler);
        deep || pressed
    }
}

/// What every stage of a run derives from its inputs: validated once per call, so a
/// resumed run uses exactly the shapes and criteria an uninterrupted one would.
struct Prepared {
    /// The shapes resampled to the search tolerance.
    shapes: Vec<Shape>,
    /// Σ body areas of the *given* shapes (φ's numerator).
    area_sum: f64,
    /// The thinnest given thickness (overlap unit).
    thin: f64,
    /// Smallest box side: twice the widest pair of bodies.
    needed: f64,
    /// Relaxation settings with the unjammed early stop folded in.
    relax: RelaxSpec,
}

fn prepare(shapes: &[Shape], species: &[u32], bodies: usize, spec: &PackSpec) -> Result<Prepared> {
    if spec.until == Until::Rlp && !spec.rigidity {
        return Err(SespError::invalid(
            "until",
            "\"rlp\" without rigidity",
            "\"onset\" or \"rcp\" when rigidity is off (RLP is found by the rigidity analysis)",
        ));
    }
    if let Some(tol) = spec.matrix_tol {
        if !(tol > 0.0 && tol < 1.0) {
            return Err(SespError::invalid("matrix_tol", tol, "0 < matrix_tol < 1"));
        }
        let cols = 3 * bodies;
        if spec.rigidity && cols > crate::rigidity::matrix::MAX_COLUMNS {
            return Err(SespError::invalid(
                "rigidity",
                format!("\"matrix\" on {bodies} bodies"),
                format!(
                    "the rigidity matrix on at most {} bodies; the pebble game for more",
                    crate::rigidity::matrix::MAX_COLUMNS / 3
                ),
            ));
        }
    }
    for (name, v) in [("phi_step", spec.phi_step), ("precision", spec.precision)] {
        if !(v.is_finite() && v > 0.0 && v < 1.0) {
            return Err(SespError::invalid(name, v, format!("0 < {name} < 1")));
        }
    }
    if !(spec.frame_every.is_finite() && (0.0..1.0).contains(&spec.frame_every)) {
        return Err(SespError::invalid(
            "frame_every",
            spec.frame_every,
            "0 (off) or 0 < frame_every < 1",
        ));
    }
    if !(spec.rcp_overlap.is_finite() && spec.rcp_overlap > 0.0) {
        return Err(SespError::invalid(
            "rcp_overlap",
            spec.rcp_overlap,
            "finite and > 0",
        ));
    }
    if species.len() != bodies || species.iter().any(|&s| s as usize >= shapes.len()) {
        return Err(SespError::invalid(
            "species",
            format!("{} entries", species.len()),
            "one index into shapes per pose",
        ));
    }
    let st = spec.search_tolerance;
    if !(st.is_finite() && (1e-9..=0.05).contains(&st)) {
        return Err(SespError::invalid(
            "search_tolerance",
            st,
            "1e-9 <= search_tolerance <= 0.05",
        ));
    }
    let coarse: Vec<Shape> = shapes
        .iter()
        .map(|s| match s.kind() {
            ShapeKind::Sesp { tolerance, .. } if *tolerance < st => s.with_tolerance(st),
            _ => Ok(s.clone()),
        })
        .collect::<Result<_>>()?;
    let needed = 4.0
        * coarse
            .iter()
            .map(|s| s.bounding_radius())
            .fold(0.0, f64::max);
    let mut relax = spec.relax;
    relax.rest_pressure = relax.rest_pressure.max(0.01 * spec.onset_pressure);
    Ok(Prepared {
        area_sum: species.iter().map(|&s| shapes[s as usize].area()).sum(),
        thin: shapes
            .iter()
            .map(|s| s.thickness())
            .fold(f64::INFINITY, f64::min),
        shapes: coarse,
        needed,
        relax,
    })
}

/// The relaxed starting state of a compression: one row, no increments yet. With
/// [`resume`] it is [`pack`] in two stages.
pub fn start(
    shapes: &[Shape],
    species: &[u32],
    poses: Vec<Pose>,
    pbox: PeriodicBox,
    spec: &PackSpec,
) -> Result<Packing> {
    let prep = prepare(shapes, species, poses.len(), spec)?;
    let mut sys = System {
        shapes: &prep.shapes,
        species,
        poses,
        pbox,
    };
    let t0 = Instant::now();
    let first = relax_from(&mut sys, &prep.relax, Vec::new(), 0.0)?;
    let phi = prep.area_sum / (sys.pbox.lx * sys.pbox.ly);
    let row0 = row(
        &sys,
        &first,
        phi,
        spec,
        prep.thin,
        t0.elapsed().as_secs_f64(),
    )?;
    let last = Frame {
        poses: sys.poses,
        pbox: sys.pbox,
        phi,
        network: first.network,
        springs: first.springs,
    };
    Ok(Packing {
        onset: row0.jammed.then(|| last.clone()),
        rlp: (row0.spans && row0.converged).then(|| last.clone()),
        rest: row0.converged.then(|| last.clone()),
        rows: vec![row0],
        rcp: None,
        last,
        frames: Vec::new(),
        interrupted: false,
        box_limited: false,
        step: spec.phi_step,
        bracket: f64::INFINITY,
        bracket_step: spec.phi_step,
        top: None,
        rejected_steps: 0,
    })
}

/// Whether a run has nothing left to do: RCP (or the transition of [`PackSpec::until`])
/// found, the box too small, or φ_max reached.
pub fn finished(p: &Packing, spec: &PackSpec) -> bool {
    let wanted = match spec.until {
        Until::Onset => p.onset.is_some(),
        Until::Rlp => p.rlp.is_some(),
        Until::Rcp => false,
    };
    wanted || p.rcp.is_some() || p.box_limited || p.last.phi >= spec.phi_max
}

/// Continues a compression from `partial` (a [`start`], or a run the monitor stopped, or
/// one read back from a checkpoint) with the same `spec`, as described above. The
/// result is the one an uninterrupted [`pack`] gives, wall times aside: the state
/// between increments is entirely the last accepted frame, the next increment and
/// which transitions were found, and all of that is in a [`Packing`].
///
/// `checkpoint` sees the run after every accepted increment and once at the end
/// (finished or stopped); returning false stops it like the monitor does.
pub fn resume(
    shapes: &[Shape],
    species: &[u32],
    partial: Packing,
    spec: &PackSpec,
    monitor: &mut dyn Monitor,
    checkpoint: &mut dyn FnMut(&Packing) -> bool,
) -> Result<Packing> {
    let prep = prepare(shapes, species, partial.last.poses.len(), spec)?;
    if partial.rows.is_empty() || !(partial.step.is_finite() && partial.step > 0.0) {
        return Err(SespError::invalid(
            "partial",
            format!("{} rows, step {}", partial.rows.len(), partial.step),
            "a packing from start() or a stopped run",
        ));
    }
    let mut p = partial;
    p.interrupted = false;
    let mut sys = System {
        shapes: &prep.shapes,
        species,
        poses: p.last.poses.clone(),
        pbox: p.last.pbox,
    };
    // index of the last multiple of frame_every a kept frame reached
    let multiple = |phi: f64| (phi / spec.frame_every + 1e-9).floor() as i64;
    let mut kept = if spec.frame_every > 0.0 {
        multiple(p.frames.last().map_or(p.rows[0].phi, |f| f.phi))
    } else {
        i64::MAX
    };
    let frictional = spec.relax.friction > 0.0;
    let need = crate::rigidity::needed_contacts(&round_flags(sys.shapes, sys.species), frictional);
    while !finished(&p, spec) {
        let phi = p.last.phi;
        let target = (phi + p.step).min(spec.phi_max);
        let scale = (phi / target).sqrt();
        let next = PeriodicBox::new(p.last.pbox.lx * scale, p.last.pbox.ly * scale)?;
        if next.lx.min(next.ly) < prep.needed {
            // Too few bodies for this density: a body would meet its own image. The
            // run ends here, keeping what it found (`box_limited`).
            p.box_limited = true;
            break;
        }
        // The kept trial is the next only after an uncrossed probe half-way to it.
        let reuse = p.top.take_if(|t| target >= t.frame.phi - 1e-12);
        let (trial, mut r) = match reuse {
            Some(Crossing { frame, row }) => (frame, row),
            None => {
                sys.pbox = next;
                sys.poses = p
                    .last
                    .poses
                    .iter()
                    .map(|q| Pose::new(q.x * scale, q.y * scale, q.angle))
                    .collect();
                let t = Instant::now();
                // a trial found crossing by this increment is reverted, not kept
                let early = spec.early_verdict && p.step > 2.0 * spec.precision;
                let onset_found = p.onset.is_some();
                let area = next.lx * next.ly;
                let (mut halted, mut calls) = (false, 0u64);
                let mut watch = |now: &Progress| {
                    calls += 1;
                    if calls % POLL_STEPS == 0 && !monitor.keep_going() {
                        halted = true;
                        return false;
                    }
                    let judged = Judged {
                        spec,
                        thin: prep.thin,
                        area,
                        need: &need,
                        onset_found,
                    };
                    !(early && judged.crosses(now))
                };
                let out = relax_watched(
                    &mut sys,
                    &prep.relax,
                    p.last.springs.clone(),
                    (scale - 1.0) / scale,
                    &mut watch,
                )?;
                if halted {
                    // Ctrl-C inside a relaxation: the unfinished trial is dropped; the
                    // run stands at its last accepted increment, as checkpointed.
                    p.interrupted = true;
                    checkpoint(&p);
                    return Ok(p);
                }
                if out.stopped {
                    // judged crossing before rest: reverted like any wide crossing
                    if let Some(old) = p.top.take() {
                        p.rejected_steps += old.row.steps;
                    }
                    p.rejected_steps += out.steps;
                    p.bracket = target;
                    p.step *= 0.5;
                    p.bracket_step = p.step;
                    continue;
                }
                let r = row(
                    &sys,
                    &out,
                    target,
                    spec,
                    prep.thin,
                    t.elapsed().as_secs_f64(),
                )?;
                let frame = Frame {
                    poses: sys.poses.clone(),
                    pbox: sys.pbox,
                    phi: target,
                    network: out.network,
                    springs: out.springs,
                };
                (frame, r)
            }
        };
        let too_deep = r.max_overlap > spec.rcp_overlap;
        let spanning = r.spans && r.converged && p.rlp.is_none();
        let jamming = r.jammed && p.onset.is_none();
        let crossing = spanning || jamming || too_deep;
        if crossing {
            // found below the kept trial: that one is replaced or no longer needed
            if let Some(old) = p.top.take() {
                p.rejected_steps += old.row.steps;
            }
        }
        // A first jammed state already too deep (stiff faces jam within one step of
        // `precision`): the onset is bisected finer, so that it is found at rest
        // before RCP where that is possible at all
        let finest = if jamming && too_deep {
            spec.precision / ONSET_REFINEMENT
        } else {
            spec.precision
        };
        if crossing && p.step > finest {
            p.bracket = target;
            if p.step <= 2.0 * spec.precision {
                p.top = Some(Crossing {
                    frame: trial,
                    row: r,
                });
            } else {
                p.rejected_steps += r.steps;
            }
            p.step *= 0.5; // back to `last`, smaller increment
            p.bracket_step = p.step;
            continue;
        }
        if !crossing && p.bracket.is_finite() {
            if target >= p.bracket - 1e-12 {
                // The bracket's top, relaxed from a state nearer to it, no longer
                // crosses (a state depends on how fast it was compressed): no
                // transition is bracketed any more. Go on with the increment that
                // followed the rejection, as a plain halving would have.
                p.step = p.bracket_step;
                p.bracket = f64::INFINITY;
            } else if p.step > spec.precision {
                // Inside the bracket: a trial at `target` + step would land on the φ
                // just found crossing and relax that near-critical state again. Halve
                // instead (a bisection), so every trial tells something new.
                p.step *= 0.5;
            }
        } else if !crossing && p.onset.is_some() {
            // past the onset the increment gallops back up (see `GALLOP`)
            p.step = (2.0 * p.step).min(spec.phi_step);
        }
        if too_deep {
            // the densest state at rest before the overlaps turn aphysical; the trial
            // past it is in no row, its steps join those after the last row
            p.rcp = p.rest.clone();
            p.rejected_steps += r.steps;
            break;
        }
        p.last = trial;
        if r.converged {
            p.rest = Some(p.last.clone());
        }
        if jamming {
            p.onset = Some(p.last.clone());
        }
        if spanning {
            p.rlp = Some(p.last.clone());
        }
        if jamming || spanning {
            p.bracket = f64::INFINITY;
            p.step = if p.onset.is_some() {
                p.step.max(spec.precision * GALLOP)
            } else {
                spec.phi_step
            };
        }
        if kept != i64::MAX && multiple(target) > kept {
            kept = multiple(target);
            p.frames.push(p.last.clone());
        }
        r.rejected_steps = std::mem::take(&mut p.rejected_steps);
        p.rows.push(r);
        if !checkpoint(&p) || !monitor.update(p.rows.len() as u64, 0, target) {
            p.interrupted = true;
            return Ok(p);
        }
    }
    if !checkpoint(&p) {
        p.interrupted = true;
    }
    Ok(p)
}

/// Compresses `poses` in `pbox` from their packing fraction, as described above:
/// [`start`] then [`resume`] without checkpoints.
pub fn pack(
    shapes: &[Shape],
    species: &[u32],
    poses: Vec<Pose>,
    pbox: PeriodicBox,
    spec: &PackSpec,
    monitor: &mut dyn Monitor,
) -> Result<Packing> {
    let first = start(shapes, species, poses, pbox, spec)?;
    resume(shapes, species, first, spec, monitor, &mut |_| true)
}
