//! Relaxation to rest: overdamped dynamics, FIRE, FIRE with a mass per body, or L-BFGS.
//!
//! Coordinates are q = (x, y, g θ) per body, g its radius of gyration about the origin,
//! so a unit mobility in q moves translation and rotation on the same time scale
//! (translational mobility μ, rotational μ / g²). Rest is judged on the net force and
//! torque of every body against the mean contact force: |F| ≤ tol · F̄ and
//! |τ| / R ≤ tol · F̄ (R the bounding radius of the shape as sampled for the run), or
//! no contact left at all.
//!
//! FIRE takes one time step for all bodies, capped by the stiffest contact; FIRE with
//! masses ([`Relaxer::FireMass`]) gives each body a mass from its own contacts (a
//! Jacobi preconditioner, [`masses`]), under which every contact network is stable
//! below one fixed step, so bodies held only by soft contacts are not slowed to the
//! stiffest contact's pace.
//!
//! L-BFGS ([`Relaxer::Lbfgs`], frictionless only) minimises the elastic energy with
//! quasi-Newton directions from the last eight steps; near jamming, where FIRE creeps
//! along soft directions for 10⁴–10⁵ steps, it needs 2–5× fewer force evaluations on
//! disks and circular arcs (docs/benchmarks.md). The elastic-foundation energy is C¹
//! ([`crate::geometry::patch`]), so a line search meets no jumps; where one still finds
//! no lower energy in 12 halvings (rounding at a minimum reached to within it), FIRE,
//! which follows forces only, takes over for the rest of that relaxation. L-BFGS with
//! masses ([`Relaxer::LbfgsMass`]) starts each two-loop recursion from the bodies'
//! inverse masses of [`masses`] instead of one number: where stiff face contacts and
//! soft point contacts meet (n = 50 near jamming) its directions no longer creep along
//! the soft ones. Where one stall window shows no progress, L-BFGS forgets its
//! curvature history (at most three times); a relaxation is stalled only when the last
//! four windows show too little. The history is long ([`LBFGS_MEMORY`] pairs): a
//! short one creeps along the stiff face modes of a state near its onset.
//!
//! All relaxers cap each step so no point of any body moves more than `max_move`
//! (a fraction of the thinnest thickness): deep initial overlaps cannot throw bodies
//! through each other. The overdamped step is accepted only if the energy does not
//! rise (else the step halves), so the energy is monotone.
//!
//! With friction (μ > 0, [`super::friction`]) the springs' energy is part of that
//! energy and their forces and torques part of the rest criterion; a trial step the
//! overdamped relaxer rejects leaves the springs as they were.

use super::forces::{disk_flags, elastic, Forces, PairList, System};
use super::friction::{carry, coulomb, Spring};
use super::precondition::{NetworkStiffness, AFTER_STEPS};
use crate::error::{positive, Result, SespError};
use crate::geometry::{norm, Pose};

/// Largest friction coefficient: at fixed stretch a spring at the Coulomb limit adds
/// (μ²/6) F_n to the normal force (the gradient of its energy, see
/// [`super::friction`]), and the contact's normal stiffness k √δ (3/2 − μ²/12) turns
/// negative beyond μ = √18 ≈ 4.24.
pub const MAX_FRICTION: f64 = 4.0;

/// Which relaxer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relaxer {
    /// Overdamped motion, velocity ∝ force, adaptive step, monotone energy.
    Overdamped,
    /// FIRE (Bitzek et al. 2006): inertial steps with velocity mixing and restarts.
    Fire,
    /// FIRE with a mass per body from its own contacts' stiffness (a Jacobi
    /// preconditioner, see [`masses`]): bodies held by soft contacts move on their own
    /// time scale instead of the stiffest contact's.
    FireMass,
    /// L-BFGS on the elastic energy (frictionless only): quasi-Newton directions from
    /// the last few steps' force changes, a backtracking (Armijo) line search, and the
    /// same `max_move` cap.
    Lbfgs,
    /// L-BFGS whose initial inverse Hessian is each body's inverse mass of
    /// [`Relaxer::FireMass`] (a Jacobi preconditioner): stiff face contacts and soft
    /// point contacts are then on one scale (docs/benchmarks.md).
    LbfgsMass,
    /// L-BFGS whose initial inverse Hessian, once a relaxation has taken
    /// [`super::precondition::AFTER_STEPS`] steps, is the inverse of the contact
    /// network's stiffness ([`super::precondition`]): jammed trials near the onset
    /// reach rest in fewer steps (docs/benchmarks.md).
    LbfgsNetwork,
}

impl Relaxer {
    /// Every relaxer, by its name in the Python API.
    pub const NAMES: [(&'static str, Relaxer); 6] = [
        ("fire", Relaxer::Fire),
        ("fire-mass", Relaxer::FireMass),
        ("overdamped", Relaxer::Overdamped),
        ("lbfgs", Relaxer::Lbfgs),
        ("lbfgs-mass", Relaxer::LbfgsMass),
        ("lbfgs-network", Relaxer::LbfgsNetwork),
    ];

    /// The relaxer of a run that names none: L-BFGS where the forces derive from an
    /// energy (frictionless), FIRE where tangential springs make them non-conservative.
    /// On the contact law's C¹ energy L-BFGS reached rest first on every shape measured
    /// (32 semicircles: 23.7 s against FIRE's 48.6 s; n = 1, ψ = π: 127 s, where FIRE
    /// had not finished after 6 CPU-minutes; docs/benchmarks.md).
    pub fn default_for(friction: f64) -> Relaxer {
        if friction > 0.0 {
            Relaxer::Fire
        } else {
            Relaxer::Lbfgs
        }
    }

    /// The name that leaves the choice to the run's friction ([`Relaxer::default_for`]).
    pub const AUTO: &'static str = "auto";

    /// The relaxer called `name`, or [`Relaxer::AUTO`]: [`Relaxer::default_for`]
    /// `friction`.
    pub fn named(name: &str, friction: f64) -> Option<Relaxer> {
        if name == Self::AUTO {
            return Some(Relaxer::default_for(friction));
        }
        Self::NAMES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|&(_, r)| r)
    }

    /// Its name in the Python API.
    pub fn name(self) -> &'static str {
        Self::NAMES
            .iter()
            .find(|(_, r)| *r == self)
            .map(|&(n, _)| n)
            .expect("every relaxer is in NAMES")
    }
}

/// Settings of a relaxation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelaxSpec {
    /// Hertz stiffness k (F = k δ^{3/2}).
    pub stiffness: f64,
    /// Rest when every body's force (and torque / R) is below this × the mean force.
    pub tolerance: f64,
    /// Give up after this many steps.
    pub max_steps: u64,
    /// Largest distance any point of a body may move in one step.
    pub max_move: f64,
    /// Overlaps at or below this count as touching, not pressing: a state whose
    /// largest overlap is this small is at rest (Hertz forces vanish as δ^{3/2}, so an
    /// unjammed state sheds its last overlaps only algebraically slowly).
    pub rest_depth: f64,
    /// A state whose pressure scale Σ|branch · F| / (2 A k) has fallen to this is at rest
    /// too (0: off).
    /// The packing protocol sets 1 % of its onset criterion: such a state is unjammed
    /// by that criterion, and following its overlaps to zero is the slowest part of an
    /// unjammed relaxation (Hertz forces vanish as δ^{3/2}).
    pub rest_pressure: f64,
    /// FIRE's time step cap as a fraction of 1/√K, K the stiffest contact's stiffness ×
    /// 12 (six contacts, both sides): 1.0 is 0.74 of the Gershgorin stability bound for
    /// arcs (rotation coupling included). Larger is faster and leans on FIRE's
    /// restarts; the measured cost and effect are in docs/accuracy_packing.md.
    pub dt_factor: f64,
    /// A relaxation is *stalled*, and stops unconverged, when over this many steps its
    /// energy has changed by less than 1e-4 of itself and its worst residual (force,
    /// torque / R, over the mean force) has fallen too slowly to reach `tolerance`
    /// within `max_steps` at the rate of the last four windows (0: never): a guard
    /// against runs that cannot reach rest, whose states are never counted as at rest.
    /// A slow relaxation is not cut. Where only this window's rate is too slow, L-BFGS
    /// clears its history (at most three times) and goes on.
    pub stall_window: u64,
    /// The relaxer.
    pub relaxer: Relaxer,
    /// Coulomb friction coefficient μ of every contact, 0 ..= [`MAX_FRICTION`] (0:
    /// frictionless, and no tangential state is kept at all). FIRE's step cap
    /// (`dt_factor`) counts normal stiffness only; tangential springs can make a disk's
    /// rotation up to 4× stiffer, which FIRE's restarts absorb at `dt_factor` ≤ 1 (the
    /// frictional tests) but which larger factors may not.
    pub friction: f64,
}

/// What a relaxation did.
#[derive(Debug, Clone, PartialEq)]
pub struct RelaxOutcome {
    /// Steps taken (force evaluations for FIRE; accepted steps for overdamped).
    pub steps: u64,
    /// Whether the rest criterion was met (never for a stalled relaxation).
    pub converged: bool,
    /// Whether it stopped because it stalled (see [`RelaxSpec::stall_window`]) short of
    /// the force criterion.
    pub stalled: bool,
    /// Whether the watcher of [`relax_watched`] stopped it (then not converged).
    pub stopped: bool,
    /// Forces at the final state.
    pub forces: Forces,
    /// Number of contact patches at the final state.
    pub contacts: usize,
    /// Contact patches per body at the final state.
    pub per_body: Vec<u32>,
    /// The final contact network.
    pub network: Vec<super::forces::PairContact>,
    /// The tangential springs of `network`'s contacts, in its order (empty when μ = 0).
    pub springs: Vec<Spring>,
}

/// What a relaxation's watcher ([`relax_watched`]) sees before each step.
pub struct Progress<'a> {
    /// Steps taken so far.
    pub steps: u64,
    /// Forces at the current state.
    pub forces: &'a Forces,
    /// The current contact network.
    pub network: &'a [super::forces::PairContact],
    radii: &'a [f64],
}

impl Progress<'_> {
    /// The worst residual over the mean contact force (max over bodies of |F| and
    /// |τ| / R): the rest criterion's measure, at rest below `tolerance`.
    pub fn residual(&self) -> f64 {
        residual(self.forces, self.radii)
    }
}

/// Per-body constants: radius of gyration about the origin and bounding radius.
fn body_scales(sys: &System) -> (Vec<f64>, Vec<f64>) {
    let g: Vec<f64> = sys
        .species
        .iter()
        .map(|&s| {
            let sh = &sys.shapes[s as usize];
            let c = sh.centroid();
            let j = sh.inertia() + sh.area() * (c[0] * c[0] + c[1] * c[1]);
            (j / sh.area()).sqrt().max(1e-12)
        })
        .collect();
    let r: Vec<f64> = sys
        .species
        .iter()
        .map(|&s| sys.shapes[s as usize].bounding_radius())
        .collect();
    (g, r)
}

fn at_rest(f: &Forces, r: &[f64], spec: &RelaxSpec, contacts: usize, area: f64) -> bool {
    // an overlap within a few rounding units of the coordinates is no overlap: no
    // move can resolve it (a pile of disks ended with one contact 4e-16 deep, forever)
    let resolution = 4.0 * f64::EPSILON * area.sqrt();
    if contacts == 0 || f.max_depth <= spec.rest_depth.max(resolution) {
        return true;
    }
    // |virial|, not the virial: nested contacts count negative and would pass for rest
    if f.virial_abs / (2.0 * area) <= spec.rest_pressure * spec.stiffness {
        return true;
    }
    let tol = spec.tolerance;
    let lim = tol * f.mean_force;
    f.force
        .iter()
        .zip(&f.torque)
        .zip(r)
        .all(|((fv, t), rr)| norm(fv[0], fv[1]) <= lim && t.abs() / rr <= lim)
}

/// Worst residual over the mean contact force: max over bodies of |F| and |τ| / R.
fn residual(f: &Forces, r: &[f64]) -> f64 {
    let worst = f
        .force
        .iter()
        .zip(&f.torque)
        .zip(r)
        .map(|((fv, t), rr)| norm(fv[0], fv[1]).max(t.abs() / rr))
        .fold(0.0, f64::max);
    worst / f.mean_force.max(f64::MIN_POSITIVE)
}

/// Windows the stall guard's final verdict measures the residual's rate over.
const SPAN: usize = 4;

/// What the stall guard says at the end of a window.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Verdict {
    /// Going on, or not the end of a window.
    Going,
    /// Flat energy, and at this window's rate the residual would not reach rest in the
    /// steps left: L-BFGS answers by forgetting its history.
    Stuck,
    /// Flat energy, and at the rate of the last [`SPAN`] windows the residual would not
    /// reach rest in the steps left: the relaxation stops, not at rest.
    Stalled,
}

/// Watches a relaxation for a stall. Every `window` steps it compares the best residual
/// with the best at earlier window ends: a relaxation is stuck when its energy changed
/// by less than 1e-4 of itself over the window and, at the rate the residual fell over
/// it, would not reach `tolerance` within the steps it has left (`max_steps`); stalled
/// when the rate over the last [`SPAN`] windows says the same. The residual of a slow
/// relaxation near jamming can sit above its best for a window while the relaxation
/// still reaches rest (64 n = 8 half-shapes at φ = 0.44375: rest in 27 717 L-BFGS
/// steps, cut at 28 000 by a one-window guard), so only a residual that fell too
/// slowly over several windows ends a relaxation.
struct Stall {
    window: u64,
    tolerance: f64,
    max_steps: u64,
    since: u64,
    energy: f64,
    best: f64,
    /// The best residual at the last window ends (at most [`SPAN`] + 1, oldest first).
    marks: std::collections::VecDeque<f64>,
}

impl Stall {
    fn new(spec: &RelaxSpec) -> Self {
        Stall {
            window: spec.stall_window,
            tolerance: spec.tolerance,
            max_steps: spec.max_steps,
            since: 0,
            energy: f64::NAN,
            best: f64::INFINITY,
            marks: std::collections::VecDeque::with_capacity(SPAN + 1),
        }
    }

    /// Records step `steps` with forces `f`.
    fn update(&mut self, steps: u64, f: &Forces, r: &[f64]) -> Verdict {
        if self.window == 0 {
            return Verdict::Going;
        }
        self.best = self.best.min(residual(f, r));
        if self.energy.is_nan() {
            (self.since, self.energy) = (steps, f.energy);
            self.marks.push_back(self.best);
            return Verdict::Going;
        }
        if steps - self.since < self.window {
            return Verdict::Going;
        }
        let flat = (f.energy - self.energy).abs() <= 1e-4 * self.energy;
        let left = self.max_steps.saturating_sub(steps) as f64;
        let last = *self.marks.back().expect("a first mark");
        let stuck = self.windows_to_rest(last, 1) * self.window as f64 > left;
        if self.marks.len() > SPAN {
            self.marks.pop_front();
        }
        let oldest = *self.marks.front().expect("a first mark");
        let spanned = self.marks.len();
        let stalled = self.windows_to_rest(oldest, spanned) * self.window as f64 > left;
        self.marks.push_back(self.best);
        (self.since, self.energy) = (steps, f.energy);
        if flat && stalled {
            Verdict::Stalled
        } else if flat && stuck {
            Verdict::Stuck
        } else {
            Verdict::Going
        }
    }

    /// Windows the residual needs to fall to the tolerance at the rate it fell since
    /// `then`, `windows` windows ago (infinite where it did not fall).
    fn windows_to_rest(&self, then: f64, windows: usize) -> f64 {
        let rate = (self.best / then).powf(1.0 / windows as f64);
        if self.best <= self.tolerance {
            0.0
        } else if rate < 1.0 {
            (self.tolerance / self.best).ln() / rate.ln()
        } else {
            f64::INFINITY
        }
    }
}

type Net = Vec<super::forces::PairContact>;

fn progress<'a>(
    steps: u64,
    forces: &'a Forces,
    network: &'a Net,
    radii: &'a [f64],
) -> Progress<'a> {
    Progress {
        steps,
        forces,
        network,
        radii,
    }
}

/// L-BFGS keeps this many curvature pairs (at most; see [`lbfgs_memory`]). A packing
/// near its onset is ill-conditioned: face contacts stiff along their normals, soft
/// along the sliding that unjams it. With the textbook 3–20 pairs (Nocedal & Wright,
/// *Numerical Optimization*, §7.2) its directions creep along the stiff modes: 500
/// n = 1 half-shapes (t = 0.1) compressed from φ = 0.40 to 0.41 took 132 937 steps to
/// rest with 8 pairs, about 32 000 with 32 and 6 999 with 128 (docs/benchmarks.md).
pub const LBFGS_MEMORY: usize = 128;

/// The fewest pairs L-BFGS keeps, however many bodies.
pub const LBFGS_MIN_MEMORY: usize = 8;

/// The history's size cap: 2 × 3 numbers per body per pair, so 128 pairs up to
/// about 10 000 bodies and fewer (at least 8) beyond.
pub const LBFGS_HISTORY_BYTES: usize = 64 << 20;

/// Curvature pairs L-BFGS keeps for `bodies` bodies: [`LBFGS_MEMORY`] within
/// [`LBFGS_HISTORY_BYTES`], never fewer than [`LBFGS_MIN_MEMORY`]. It depends on the count only, so a
/// seed gives the same run on every machine.
pub fn lbfgs_memory(bodies: usize) -> usize {
    let per_pair = 48 * bodies.max(1);
    (LBFGS_HISTORY_BYTES / per_pair).clamp(LBFGS_MIN_MEMORY, LBFGS_MEMORY)
}

/// One L-BFGS memory pair: the step s, the force change y (old − new), 1 / (s · y).
type Pair = (Vec<[f64; 3]>, Vec<[f64; 3]>, f64);

/// The tangential state a trial step starts from: the accepted springs and the poses
/// they were updated at.
struct Tangent {
    mu: f64,
    match_radius: f64,
    springs: Vec<Spring>,
    at: Vec<Pose>,
    /// The affine step's strain still to add to the carried springs (see
    /// [`super::friction::carry`]); cleared after the first evaluation.
    strain: f64,
}

impl Tangent {
    /// Takes the springs of an accepted state at `poses` as the new start.
    fn accept(&mut self, springs: Vec<Spring>, poses: &[Pose]) {
        if self.mu > 0.0 {
            self.springs = springs;
            self.at = poses.to_vec();
        }
    }
}

/// Forces at `sys`'s poses; with friction the springs carried from `tan` there too.
fn evaluate(
    sys: &System,
    k: f64,
    list: &mut PairList,
    tan: &Tangent,
) -> Result<(Forces, usize, Net, Vec<Spring>)> {
    let net = sys.network_listed(list)?;
    let mut f = elastic(&net, &sys.poses, k);
    let springs = if tan.mu > 0.0 {
        let mut xi = carry(
            &tan.springs,
            &net,
            &tan.at,
            &sys.poses,
            &sys.pbox,
            tan.match_radius,
            tan.strain,
        );
        coulomb(&net, &mut xi, &sys.poses, k, tan.mu, &mut f)
    } else {
        Vec::new()
    };
    Ok((f, net.len(), net, springs))
}

fn per_body(net: &Net, n: usize) -> Vec<u32> {
    let mut per = vec![0u32; n];
    for c in net {
        per[c.i as usize] += 1;
        per[c.j as usize] += 1;
    }
    per
}

fn wrap(sys: &mut System) {
    let (lx, ly) = (sys.pbox.lx, sys.pbox.ly);
    for p in sys.poses.iter_mut() {
        p.x = p.x.rem_euclid(lx);
        p.y = p.y.rem_euclid(ly);
        if p.x >= lx {
            p.x = 0.0;
        }
        if p.y >= ly {
            p.y = 0.0;
        }
    }
}

/// Moves every body by `dt` × its generalised velocity `v` (q-space), wrapped.
fn advance(poses: &[Pose], v: &[[f64; 3]], g: &[f64], dt: f64) -> Vec<Pose> {
    poses
        .iter()
        .zip(v)
        .zip(g)
        .map(|((p, v), g)| Pose::new(p.x + dt * v[0], p.y + dt * v[1], p.angle + dt * v[2] / g))
        .collect()
}

/// Fastest point speed for generalised velocity v: |v_xy| + R |v_θ| / g.
fn point_speed(v: &[[f64; 3]], g: &[f64], r: &[f64]) -> f64 {
    v.iter()
        .zip(g)
        .zip(r)
        .map(|((v, g), r)| norm(v[0], v[1]) + r * v[2].abs() / g)
        .fold(0.0, f64::max)
}

/// Σ over bodies of a · b in q-space, summed in body order (the same bits whatever the
/// thread count).
fn dot(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .sum()
}

/// Σ over bodies of w_i a_i · b_i (a body-weighted [`dot`]).
fn weighted(a: &[[f64; 3]], b: &[[f64; 3]], w: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(w)
        .map(|((a, b), w)| w * (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]))
        .sum()
}

/// Multiplies body i's entries of `v` by `factor` × w_i.
fn scale_by(v: &mut [[f64; 3]], factor: f64, w: &[f64]) {
    for (vi, wi) in v.iter_mut().zip(w) {
        vi.iter_mut().for_each(|x| *x *= factor * wi);
    }
}

/// Stiffness bound K of the stiffest contact for FIRE's and L-BFGS's step scale: 12 ×
/// its normal stiffness (six contacts, both sides), at least that of a Hertz contact
/// 1e-3 `max_move` deep.
fn stiffest(f: &Forces, k: f64, max_move: f64) -> f64 {
    let floor = 1.5 * k * (1e-3 * max_move).sqrt();
    f.max_stiffness.max(floor) * 6.0 * 2.0
}

/// Generalised forces (F, τ / g); bodies that do not `turn` get no rotational part.
fn generalised(f: &Forces, g: &[f64], turns: &[bool]) -> Vec<[f64; 3]> {
    f.force
        .iter()
        .zip(&f.torque)
        .zip(g.iter().zip(turns))
        .map(|((fv, t), (g, &turn))| [fv[0], fv[1], if turn { t / g } else { 0.0 }])
        .collect()
}

/// The lever of a force along `normal` applied at `arm` from a body's origin, in q
/// units: (arm × normal) / g, 0 for a body that does not `turn`.
pub(crate) fn lever(arm: [f64; 2], normal: [f64; 2], g: f64, turns: bool) -> f64 {
    if turns {
        (arm[0] * normal[1] - arm[1] * normal[0]) / g
    } else {
        0.0
    }
}

/// Per-body masses for [`Relaxer::FireMass`] and [`Relaxer::LbfgsMass`], in q-space:
/// m_i = Σ_c K_c (1 + w_ic²) over i's contacts, K_c the contact's normal stiffness and
/// w_ic = (arm × n) / g_i its lever arm in q units (0 for a body that does not turn),
/// at least the mean K_c.
///
/// Why this mass: a contact's energy is K_c (u_i − u_j)² / 2 with u_i = n · x_i + w_ic q_i,
/// and (u_i − u_j)² ≤ 2 u_i² + 2 u_j², u_i² ≤ (1 + w_ic²) |z_i|² (Cauchy–Schwarz, z_i
/// the body's three q coordinates). So zᵀ K z ≤ 2 Σ_i m_i |z_i|²: the mass-weighted
/// stiffness has no eigenvalue above 2, whatever the network, and the semi-implicit
/// Euler step is stable for dt < 2 / √2 = √2 in these units (the neglected terms are the
/// normals' turning, of relative size δ / R).
fn masses(net: &Net, poses: &[Pose], g: &[f64], turns: &[bool], k: f64) -> Vec<f64> {
    let mut m = vec![0.0f64; poses.len()];
    let mut total = 0.0;
    for c in net {
        let kc = k * c.patch.stiffness;
        total += kc;
        let (ai, aj) = c.arms(poses);
        let n = c.patch.normal;
        for (b, a) in [(c.i as usize, ai), (c.j as usize, aj)] {
            let w = lever(a, n, g[b], turns[b]);
            m[b] += kc * (1.0 + w * w);
        }
    }
    let floor = if net.is_empty() {
        1.5 * k
    } else {
        total / net.len() as f64
    };
    m.iter_mut()
        .for_each(|x| *x = x.max(floor).max(f64::MIN_POSITIVE));
    m
}

/// Relaxes `sys` in place until rest or `max_steps`, from no tangential history.
pub fn relax(sys: &mut System, spec: &RelaxSpec) -> Result<RelaxOutcome> {
    relax_from(sys, spec, Vec::new(), 0.0)
}

/// [`relax`] from the tangential `springs` of an earlier state (ignored when μ = 0),
/// whose origins were then scaled by s to give `sys`: `strain` = (s − 1) / s (0 for
/// none; see [`super::friction`]).
pub fn relax_from(
    sys: &mut System,
    spec: &RelaxSpec,
    springs: Vec<Spring>,
    strain: f64,
) -> Result<RelaxOutcome> {
    relax_watched(sys, spec, springs, strain, &mut |_| true)
}

/// [`relax_from`] with a watcher called before every step: returning false stops the
/// relaxation there, unconverged and `stopped` (a caller's interrupt, or a verdict it
/// can reach before rest). A watcher that always says true changes nothing.
pub fn relax_watched(
    sys: &mut System,
    spec: &RelaxSpec,
    springs: Vec<Spring>,
    strain: f64,
    watch: &mut dyn FnMut(&Progress) -> bool,
) -> Result<RelaxOutcome> {
    positive("stiffness", spec.stiffness)?;
    if !(0.0..=MAX_FRICTION).contains(&spec.friction) {
        return Err(SespError::invalid(
            "friction",
            spec.friction,
            format!("0 <= friction <= {MAX_FRICTION}"),
        ));
    }
    positive("tolerance", spec.tolerance)?;
    positive("max_move", spec.max_move)?;
    if !(spec.dt_factor.is_finite() && spec.dt_factor > 0.0 && spec.dt_factor <= 10.0) {
        return Err(SespError::invalid(
            "dt_factor",
            spec.dt_factor,
            "0 < dt_factor <= 10",
        ));
    }
    wrap(sys);
    let area = sys.pbox.lx * sys.pbox.ly;
    let (g, r) = body_scales(sys);
    // A frictionless disk's contacts all act through its centre: its rotation is not
    // integrated at all (its angle stays the bits it had), only rounding would turn it.
    let turns: Vec<bool> = disk_flags(sys.shapes, sys.species)
        .into_iter()
        .map(|disk| spec.friction > 0.0 || !disk)
        .collect();
    let k = spec.stiffness;
    // Pairs (and segment pairs) further apart than five steps' worst move are left out
    // until someone has moved two and a half (the list is rebuilt then): the same
    // contacts, far fewer tests. Five, not ten: the segment pairs kept are then fewer,
    // and rebuilding twice as often costs less than scanning them (docs/benchmarks.md).
    let mut list = PairList::new(5.0 * spec.max_move);
    let thin = sys
        .shapes
        .iter()
        .map(|s| s.thickness())
        .fold(f64::INFINITY, f64::min);
    let mut tan = Tangent {
        mu: spec.friction,
        match_radius: 0.5 * thin,
        springs: if spec.friction > 0.0 {
            springs
        } else {
            Vec::new()
        },
        at: sys.poses.clone(),
        strain,
    };
    let (mut f, mut nc, mut net, springs) = evaluate(sys, k, &mut list, &tan)?;
    tan.springs = springs;
    tan.strain = 0.0;
    let mut steps = 0u64;
    let mut stall = Stall::new(spec);
    let mut stalled = false;
    let mut stopped = false;
    let mut relaxer = spec.relaxer;
    if matches!(
        relaxer,
        Relaxer::Lbfgs | Relaxer::LbfgsMass | Relaxer::LbfgsNetwork
    ) {
        if spec.friction > 0.0 {
            return Err(SespError::invalid(
                "relaxer",
                relaxer.name(),
                "fire, fire-mass or overdamped when friction > 0 \
                 (L-BFGS needs forces that derive from an energy)",
            ));
        }
        let stiff = |f: &Forces| stiffest(f, k, spec.max_move);
        let precondition = relaxer == Relaxer::LbfgsMass;
        let by_network = relaxer == Relaxer::LbfgsNetwork;
        let memory = lbfgs_memory(sys.poses.len());
        // halvings before a step is taken as blocked by a jump of the energy
        const LINE_SEARCH: usize = 12;
        let mut hist: std::collections::VecDeque<Pair> = std::collections::VecDeque::new();
        let mut fg = generalised(&f, &g, &turns);
        // Stalls L-BFGS answers by forgetting its history before it calls one final.
        const RESTARTS: u32 = 3;
        let mut restarts = 0;
        while steps < spec.max_steps && !at_rest(&f, &r, spec, nc, area) {
            if !watch(&progress(steps, &f, &net, &r)) {
                stopped = true;
                break;
            }
            match stall.update(steps, &f, &r) {
                Verdict::Stalled => {
                    stalled = true;
                    break;
                }
                Verdict::Stuck if restarts < RESTARTS => {
                    // Curvature pairs from before the network changed can hold the
                    // directions in a creep (24 half-shapes n = 50: stuck at 6000
                    // steps, at rest 172 steps after the history was cleared).
                    restarts += 1;
                    hist.clear();
                    continue;
                }
                _ => {}
            }
            // two-loop recursion on the force (minus the gradient): d = H F, from
            // H0 = γ W, W = M⁻¹ (the bodies' Jacobi masses, see [`masses`]) or 1
            let inverse_mass: Vec<f64> = if precondition {
                masses(&net, &sys.poses, &g, &turns, k)
                    .iter()
                    .map(|m| 1.0 / m)
                    .collect()
            } else {
                vec![1.0; sys.poses.len()]
            };
            // a step that no contact's stiffness can overshoot: ½ in M's units (the
            // mass-weighted stiffness has no eigenvalue above 2), else 1 / K
            let first = if precondition { 0.5 } else { 1.0 / stiff(&f) };
            let mut q = fg.clone();
            let mut alphas = Vec::with_capacity(hist.len());
            for (sv, yv, rho) in hist.iter().rev() {
                let a = rho * dot(sv, &q);
                for (qi, yi) in q.iter_mut().zip(yv) {
                    for d in 0..3 {
                        qi[d] -= a * yi[d];
                    }
                }
                alphas.push(a);
            }
            // the newest pair's curvature in W's metric
            let gamma = match hist.back() {
                Some((sv, yv, _)) => {
                    dot(sv, yv) / weighted(yv, yv, &inverse_mass).max(f64::MIN_POSITIVE)
                }
                None => first,
            };
            // past its first steps, `lbfgs-network` starts from γ P⁻¹ instead (γ from the
            // newest pair in P⁻¹'s metric); a failed factorisation keeps the scalar
            let network = (by_network && steps >= AFTER_STEPS)
                .then(|| NetworkStiffness::new(&net, &sys.poses, &g, &turns, k))
                .flatten();
            match &network {
                Some(stiffness) => {
                    let scale = match hist.back() {
                        Some((sv, yv, _)) => {
                            dot(sv, yv) / dot(yv, &stiffness.solve(yv)).max(f64::MIN_POSITIVE)
                        }
                        None => 1.0,
                    };
                    q = stiffness.solve(&q);
                    q.iter_mut().flatten().for_each(|x| *x *= scale);
                }
                None => scale_by(&mut q, gamma, &inverse_mass),
            }
            for ((sv, yv, rho), a) in hist.iter().zip(alphas.iter().rev()) {
                let b = rho * dot(yv, &q);
                for (qi, si) in q.iter_mut().zip(sv) {
                    for d in 0..3 {
                        qi[d] += (a - b) * si[d];
                    }
                }
            }
            let mut dir = q;
            let mut slope = dot(&fg, &dir);
            if !(slope > 0.0 && slope.is_finite()) {
                // not downhill: forget the history, take a plain force step
                hist.clear();
                dir = match &network {
                    Some(stiffness) => stiffness.solve(&fg),
                    None => {
                        let mut plain = fg.clone();
                        scale_by(&mut plain, first, &inverse_mass);
                        plain
                    }
                };
                slope = dot(&fg, &dir);
            }
            let speed = point_speed(&dir, &g, &r);
            let mut step = 1.0f64.min(spec.max_move / speed.max(1e-300));
            let mut accepted = false;
            for _ in 0..LINE_SEARCH {
                let trial = advance(&sys.poses, &dir, &g, step);
                let old = std::mem::replace(&mut sys.poses, trial);
                let (f2, nc2, net2, _) = evaluate(sys, k, &mut list, &tan)?;
                steps += 1;
                if f2.energy <= f.energy - 1e-4 * step * slope
                    || (f2.energy <= f.energy && step * slope <= 1e-14 * f.energy)
                {
                    let fg2 = generalised(&f2, &g, &turns);
                    let sv: Vec<[f64; 3]> = dir
                        .iter()
                        .map(|a| [a[0] * step, a[1] * step, a[2] * step])
                        .collect();
                    let yv: Vec<[f64; 3]> = fg
                        .iter()
                        .zip(&fg2)
                        .map(|(a, b)| [a[0] - b[0], a[1] - b[1], a[2] - b[2]])
                        .collect();
                    let sy = dot(&sv, &yv);
                    if sy > 0.0 && sy.is_finite() {
                        if hist.len() == memory {
                            hist.pop_front();
                        }
                        hist.push_back((sv, yv, 1.0 / sy));
                    }
                    f = f2;
                    nc = nc2;
                    net = net2;
                    fg = fg2;
                    accepted = true;
                    break;
                }
                sys.poses = old;
                step *= 0.5;
            }
            wrap(sys);
            if !accepted {
                // The energy jumps where a concave pair's second contact appears (at
                // the depth swing, not at zero): every step along the force climbs,
                // and the force balance lies past the jump, where no energy descent
                // leads. FIRE, which follows forces only, takes over from here.
                relaxer = if precondition {
                    Relaxer::FireMass
                } else {
                    Relaxer::Fire
                };
                break;
            }
        }
    }
    match relaxer {
        Relaxer::Overdamped => {
            // dt in units where a unit force moves a body by dt; start where the
            // largest force moves a point by max_move, then adapt.
            let mut dt = f64::INFINITY;
            while !stopped && steps < spec.max_steps && !at_rest(&f, &r, spec, nc, area) {
                if !watch(&progress(steps, &f, &net, &r)) {
                    stopped = true;
                    break;
                }
                if stall.update(steps, &f, &r) == Verdict::Stalled {
                    stalled = true;
                    break;
                }
                let v = generalised(&f, &g, &turns);
                let speed = point_speed(&v, &g, &r);
                let mut step = dt.min(spec.max_move / speed.max(1e-300));
                loop {
                    let trial = advance(&sys.poses, &v, &g, step);
                    let old = std::mem::replace(&mut sys.poses, trial);
                    let (f2, nc2, net2, s2) = evaluate(sys, k, &mut list, &tan)?;
                    if f2.energy <= f.energy {
                        f = f2;
                        nc = nc2;
                        net = net2;
                        tan.accept(s2, &sys.poses);
                        dt = 1.5 * step;
                        break;
                    }
                    sys.poses = old;
                    step *= 0.5;
                    if step < 1e-300 {
                        // No downhill step exists at this precision: this is rest.
                        return Ok(RelaxOutcome {
                            steps,
                            converged: true,
                            stalled: false,
                            stopped: false,
                            forces: f,
                            contacts: nc,
                            per_body: per_body(&net, sys.poses.len()),
                            network: net,
                            springs: tan.springs,
                        });
                    }
                }
                steps += 1;
                wrap(sys);
            }
        }
        Relaxer::Fire | Relaxer::FireMass => {
            let (n_min, f_inc, f_dec, alpha0, f_alpha) = (5u32, 1.1, 0.5, 0.1, 0.99);
            let precondition = relaxer == Relaxer::FireMass;
            let mut v = vec![[0.0f64; 3]; sys.poses.len()];
            // Plain FIRE: unit mass per q; a contact of stiffness K oscillates with
            // period 2π / √K, K the contact's normal stiffness, so dt is capped from the
            // stiffest (`dt_factor` of 1 / √(12 K)). With masses (see [`masses`]) the
            // bound is √2 whatever the contacts, and `dt_factor` is the cap itself.
            let stiff = |f: &Forces| stiffest(f, k, spec.max_move);
            let cap = |f: &Forces| {
                if precondition {
                    spec.dt_factor
                } else {
                    spec.dt_factor / stiff(f).sqrt()
                }
            };
            let weigh = |net: &Net, poses: &[Pose]| {
                if precondition {
                    masses(net, poses, &g, &turns, k)
                } else {
                    vec![1.0; poses.len()]
                }
            };
            let mut m = weigh(&net, &sys.poses);
            let mut dt_max = cap(&f);
            let mut dt = 0.1 * dt_max;
            let mut alpha = alpha0;
            let mut positive = 0u32;
            while !stopped && steps < spec.max_steps && !at_rest(&f, &r, spec, nc, area) {
                if !watch(&progress(steps, &f, &net, &r)) {
                    stopped = true;
                    break;
                }
                if stall.update(steps, &f, &r) == Verdict::Stalled {
                    stalled = true;
                    break;
                }
                let fg = generalised(&f, &g, &turns);
                let p = dot(&v, &fg);
                if p > 0.0 {
                    // Mixing in mass-weighted coordinates (y = √m z): |v_y| and |F_y|.
                    let vn = v
                        .iter()
                        .zip(&m)
                        .map(|(a, m)| m * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]))
                        .sum::<f64>()
                        .sqrt();
                    let fnorm = fg
                        .iter()
                        .zip(&m)
                        .map(|(a, m)| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) / m)
                        .sum::<f64>()
                        .sqrt();
                    if fnorm > 0.0 {
                        for ((a, b), m) in v.iter_mut().zip(&fg).zip(&m) {
                            for d in 0..3 {
                                a[d] = (1.0 - alpha) * a[d] + alpha * vn * (b[d] / m) / fnorm;
                            }
                        }
                    }
                    positive += 1;
                    if positive > n_min {
                        dt = (dt * f_inc).min(dt_max);
                        alpha *= f_alpha;
                    }
                } else {
                    v.iter_mut().for_each(|a| *a = [0.0; 3]);
                    dt *= f_dec;
                    alpha = alpha0;
                    positive = 0;
                }
                // semi-implicit Euler: v += dt F / m, then move (capped)
                for ((a, b), m) in v.iter_mut().zip(&fg).zip(&m) {
                    for d in 0..3 {
                        a[d] += dt * (b[d] / m);
                    }
                }
                let speed = point_speed(&v, &g, &r);
                let step = dt.min(spec.max_move / speed.max(1e-300));
                sys.poses = advance(&sys.poses, &v, &g, step);
                wrap(sys);
                let (f2, nc2, net2, s2) = evaluate(sys, k, &mut list, &tan)?;
                f = f2;
                nc = nc2;
                net = net2;
                tan.accept(s2, &sys.poses);
                // the stiffest contact (or each body's own) sets how long a step may be
                if precondition {
                    m = weigh(&net, &sys.poses);
                }
                dt_max = cap(&f);
                dt = dt.min(dt_max);
                steps += 1;
            }
        }
        Relaxer::Lbfgs | Relaxer::LbfgsMass | Relaxer::LbfgsNetwork => {}
    }
    // a stalled or stopped relaxation ended short of rest: it is not converged
    let converged = !stalled && !stopped && at_rest(&f, &r, spec, nc, area);
    Ok(RelaxOutcome {
        steps,
        converged,
        stalled,
        stopped,
        forces: f,
        contacts: nc,
        per_body: per_body(&net, sys.poses.len()),
        network: net,
        springs: tan.springs,
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_lbfgs_history_is_long_and_bounded_in_bytes() {
        use super::{lbfgs_memory, LBFGS_HISTORY_BYTES, LBFGS_MEMORY};
        assert_eq!(lbfgs_memory(0), LBFGS_MEMORY);
        assert_eq!(lbfgs_memory(500), LBFGS_MEMORY);
        assert_eq!(lbfgs_memory(10_000), LBFGS_MEMORY);
        let many = 100_000;
        assert!(lbfgs_memory(many) < LBFGS_MEMORY);
        assert!(lbfgs_memory(many) * 48 * many <= LBFGS_HISTORY_BYTES);
        assert_eq!(lbfgs_memory(usize::MAX / 64), 8);
    }

    use super::*;
    use crate::geometry::{PeriodicBox, Shape};

    #[test]
    fn every_name_is_its_relaxer_and_auto_follows_friction() {
        for (name, relaxer) in Relaxer::NAMES {
            assert_eq!(Relaxer::named(name, 0.3), Some(relaxer));
            assert_eq!(relaxer.name(), name);
        }
        assert_eq!(Relaxer::named("auto", 0.0), Some(Relaxer::Lbfgs));
        assert_eq!(Relaxer::named("auto", 0.5), Some(Relaxer::Fire));
        assert_eq!(Relaxer::named("verlet", 0.0), None);
    }

    fn spec(relaxer: Relaxer) -> RelaxSpec {
        RelaxSpec {
            stiffness: 1.0,
            tolerance: 1e-4,
            max_steps: 100_000,
            max_move: 0.05,
            rest_depth: 1e-9,
            rest_pressure: 0.0,
            dt_factor: 1.0,
            stall_window: 0,
            relaxer,
            friction: 0.0,
        }
    }

    fn forces(energy: f64, residual: f64) -> Forces {
        Forces {
            force: vec![[residual, 0.0]],
            torque: vec![0.0],
            energy,
            virial: 0.0,
            virial_abs: 0.0,
            mean_force: 1.0,
            max_depth: 0.1,
            max_stiffness: 0.0,
        }
    }

    #[test]
    fn stall_needs_flat_energy_and_a_residual_that_cannot_reach_rest() {
        let r = [1.0];
        let guard = |window: u64, max_steps: u64| {
            Stall::new(&RelaxSpec {
                stall_window: window,
                max_steps,
                ..spec(Relaxer::Fire)
            })
        };
        let hits = |s: &mut Stall, residual: &dyn Fn(f64) -> f64, energy: &dyn Fn(f64) -> f64| {
            (0..=300)
                .filter(|&k| {
                    s.update(k, &forces(energy(k as f64), residual(k as f64)), &r)
                        == Verdict::Stalled
                })
                .collect::<Vec<u64>>()
        };
        let flat = |k: f64| 1.0 + 1e-8 * k;
        // flat energy, residual stuck at 2: stalled at the end of every window
        let stuck = hits(&mut guard(100, 10_000), &|_| 2.0, &flat);
        assert_eq!(stuck, vec![100, 200, 300]);
        // energy still falling by 1e-3 per window: never stalled
        let falling = hits(&mut guard(100, 10_000), &|_| 2.0, &|k| 1.0 - 1e-5 * k);
        assert!(falling.is_empty());
        // residual falling 10 % per window: rest (1e-4) in 94 windows. Slow, not stuck,
        // where the budget allows it; stalled where it does not.
        let slow = |k: f64| 2.0 * 0.9f64.powf(k / 100.0);
        assert!(hits(&mut guard(100, 1_000_000), &slow, &flat).is_empty());
        assert_eq!(
            hits(&mut guard(100, 5_000), &slow, &flat),
            vec![100, 200, 300]
        );
        // window 0: off
        assert!(hits(&mut guard(0, 10_000), &|_| 2.0, &flat).is_empty());
        // a residual that falls 100-fold in a window and then sits for one: stuck for
        // that window (L-BFGS restarts), not stalled, as the last windows fell fast
        let halting = |k: f64| {
            if k < 200.0 {
                2.0 * 0.01f64.powf(k / 100.0)
            } else {
                2e-4
            }
        };
        let verdicts: Vec<Verdict> = {
            let mut s = guard(100, 10_000);
            (0..=300)
                .map(|k| s.update(k, &forces(flat(k as f64), halting(k as f64)), &r))
                .filter(|v| *v != Verdict::Going)
                .collect()
        };
        assert_eq!(verdicts[0], Verdict::Stuck, "{verdicts:?}");
        assert!(!verdicts.contains(&Verdict::Stalled), "{verdicts:?}");
    }

    /// 30 bodies piled in a corner: deep overlaps, some nearly coincident.
    /// 36 bidisperse disks (radii 0.5, 0.7) jittered on a 6 × 6 grid of spacing 1.05: a
    /// dense disordered state (φ ≈ 1 in a 6.3 box).
    fn dense() -> Vec<Pose> {
        (0..36)
            .map(|k| {
                let j = (k * 7919 % 36) as f64 * 0.013;
                Pose::new(1.05 * (k % 6) as f64 + j, 1.05 * (k / 6) as f64 - j, 0.0)
            })
            .collect()
    }

    fn pile() -> Vec<Pose> {
        (0..30)
            .map(|k| {
                Pose::new(
                    1.0 + 0.05 * (k % 6) as f64,
                    1.0 + 0.07 * (k / 6) as f64,
                    0.0,
                )
            })
            .collect()
    }

    #[test]
    fn deep_overlaps_relax_without_blowing_up() {
        // 30 disks piled in a corner of a roomy box: deep overlaps, some coincident-ish
        let shapes = [Shape::disk(0.5).unwrap()];
        let species = vec![0u32; 30];
        for relaxer in [
            Relaxer::Overdamped,
            Relaxer::Fire,
            Relaxer::FireMass,
            Relaxer::Lbfgs,
            Relaxer::LbfgsMass,
        ] {
            let mut sys = System {
                shapes: &shapes,
                species: &species,
                poses: pile(),
                pbox: PeriodicBox::new(12.0, 12.0).unwrap(),
            };
            let out = relax(&mut sys, &spec(relaxer)).unwrap();
            assert!(sys.poses.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
            assert!(out.converged, "{relaxer:?}");
            assert!(
                out.forces.max_depth <= 1e-9,
                "{relaxer:?}: {}",
                out.forces.max_depth
            );
        }
    }

    #[test]
    fn a_time_step_at_the_stability_bound_still_relaxes() {
        // dt_factor 1/0.74 is the Gershgorin bound itself, 3 is past it: FIRE's
        // restarts (power < 0 halves dt) must keep the relaxation finite and bring it to
        // rest, from deep overlaps (a pile) and from a dense disordered state (φ ≈ 1)
        let shapes = [Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
        for dt_factor in [1.0 / 0.74, 3.0] {
            let dense = dense();
            for (poses, side) in [(pile(), 12.0), (dense, 6.3)] {
                let species: Vec<u32> = (0..poses.len() as u32).map(|k| k % 2).collect();
                let sys = System {
                    shapes: &shapes,
                    species: &species,
                    poses,
                    pbox: PeriodicBox::new(side, side).unwrap(),
                };
                for relaxer in [
                    Relaxer::Fire,
                    Relaxer::FireMass,
                    Relaxer::Lbfgs,
                    Relaxer::LbfgsMass,
                ] {
                    let mut sys = sys.clone();
                    let spec = RelaxSpec {
                        dt_factor,
                        rest_depth: 0.0,
                        ..spec(relaxer)
                    };
                    let out = relax(&mut sys, &spec).unwrap();
                    assert!(sys.poses.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
                    assert!(out.forces.energy.is_finite());
                    assert!(
                        out.converged,
                        "{relaxer:?} {dt_factor} {side}: {} steps",
                        out.steps
                    );
                }
            }
        }
    }

    #[test]
    fn crossing_semicircles_separate() {
        let shapes = [Shape::sesp(2.0, std::f64::consts::PI, 0.2, None, 1.0, Some(1e-3)).unwrap()];
        let species = vec![0u32; 2];
        // Crossing centre lines (turned and shifted) separate, and so does the perfectly
        // nested pair (the same way round, shifted by half a thickness into the
        // opening: the whole crescent overlaps, pushed apart at both tips).
        for relaxer in [
            Relaxer::Overdamped,
            Relaxer::Fire,
            Relaxer::FireMass,
            Relaxer::Lbfgs,
            Relaxer::LbfgsMass,
        ] {
            for b in [
                Pose::new(3.3, 3.2, 1.3),
                Pose::new(3.6, 2.4, 2.5),
                Pose::new(3.1, 3.0, 0.0),
            ] {
                let mut sys = System {
                    shapes: &shapes,
                    species: &species,
                    poses: vec![Pose::new(3.0, 3.0, 0.0), b],
                    pbox: PeriodicBox::new(8.0, 8.0).unwrap(),
                };
                let out = relax(&mut sys, &spec(relaxer)).unwrap();
                assert!(
                    out.converged && out.forces.max_depth <= 1e-9,
                    "{relaxer:?} {b:?}"
                );
            }
        }
    }

    #[test]
    fn frictional_disks_come_to_rest_inside_the_coulomb_cone() {
        // a dense bidisperse pile with μ = 0.5: both relaxers reach rest with every net
        // force and torque (tangential ones included) below the criterion, no spring
        // outside the cone, and the overdamped energy (springs included) never rising
        let shapes = [Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
        let dense = dense();
        let species: Vec<u32> = (0..36).map(|k| k % 2).collect();
        for relaxer in [Relaxer::Overdamped, Relaxer::Fire, Relaxer::FireMass] {
            let mut sys = System {
                shapes: &shapes,
                species: &species,
                poses: dense.clone(),
                pbox: PeriodicBox::new(6.3, 6.3).unwrap(),
            };
            let fspec = RelaxSpec {
                friction: 0.5,
                rest_depth: 0.0,
                ..spec(relaxer)
            };
            let out = relax(&mut sys, &fspec).unwrap();
            assert!(
                out.converged && !out.stalled,
                "{relaxer:?}: {} steps",
                out.steps
            );
            assert_eq!(out.springs.len(), out.network.len());
            let (_, r) = body_scales(&sys);
            assert!(at_rest(&out.forces, &r, &fspec, out.contacts, 6.3 * 6.3));
            let mut slipping = 0;
            for (c, s) in out.network.iter().zip(&out.springs) {
                assert_eq!((c.i, c.j), (s.i, s.j));
                let cap = 0.5 * c.patch.depth.powf(1.5);
                assert!(s.force.abs() <= cap * (1.0 + 1e-12), "{relaxer:?}");
                slipping += s.sliding as usize;
            }
            // not every contact is at the limit
            assert!(slipping < out.springs.len(), "{relaxer:?}: {slipping}");
            // disks held by friction turn (their tangential forces exert torques)
            assert!(
                sys.poses.iter().any(|p| p.angle.abs() > 1e-6),
                "{relaxer:?}"
            );
            // and the same pile without friction does not turn them at all
            let mut free = System {
                shapes: &shapes,
                species: &species,
                poses: dense.clone(),
                pbox: PeriodicBox::new(6.3, 6.3).unwrap(),
            };
            let f0 = relax(&mut free, &spec(relaxer)).unwrap();
            assert!(f0.springs.is_empty());
            assert!(free.poses.iter().all(|p| p.angle == 0.0));
        }
    }

    #[test]
    fn a_negative_friction_is_refused() {
        let shapes = [Shape::disk(0.5).unwrap()];
        let mut sys = System {
            shapes: &shapes,
            species: &[0, 0],
            poses: vec![Pose::new(1.0, 1.0, 0.0), Pose::new(1.9, 1.0, 0.0)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        };
        for mu in [-0.1, f64::NAN, f64::INFINITY, 4.5] {
            let spec = RelaxSpec {
                friction: mu,
                ..spec(Relaxer::Fire)
            };
            let e = relax(&mut sys, &spec).unwrap_err().to_string();
            assert!(e.contains("friction"), "{e}");
        }
    }

    #[test]
    fn masses_bound_the_contact_stiffness_by_two() {
        // The bound of `masses`: in mass-weighted q coordinates the contacts' normal
        // stiffness Σ_c K_c b_c b_cᵀ has no eigenvalue above 2 (b_c = u_j − u_i, see
        // `masses`). Checked on the contact network of a squeezed, disordered mixture
        // of semicircles (lever arms, turning bodies) and disks (no turning).
        let shapes = [
            Shape::sesp(2.0, std::f64::consts::PI, 0.2, None, 1.0, Some(1e-3)).unwrap(),
            Shape::disk(0.4).unwrap(),
        ];
        let species: Vec<u32> = (0..24).map(|k| (k % 3 == 0) as u32).collect();
        let poses: Vec<Pose> = (0..24)
            .map(|k| {
                let j = (k * 7919 % 24) as f64 * 0.037;
                Pose::new(
                    1.1 * (k % 6) as f64 + j,
                    1.3 * (k / 6) as f64 - j,
                    0.7 * k as f64,
                )
            })
            .collect();
        let sys = System {
            shapes: &shapes,
            species: &species,
            poses,
            pbox: PeriodicBox::new(6.4, 5.0).unwrap(),
        };
        let net = sys.network().unwrap();
        assert!(net.len() > 30, "{} contacts", net.len());
        let (g, _) = body_scales(&sys);
        let turns: Vec<bool> = disk_flags(sys.shapes, sys.species)
            .into_iter()
            .map(|disk| !disk)
            .collect();
        let k = 2.5;
        let m = masses(&net, &sys.poses, &g, &turns, k);
        let n = 3 * sys.poses.len();
        let mut kq = nalgebra::DMatrix::<f64>::zeros(n, n);
        for c in &net {
            let (i, j) = (c.i as usize, c.j as usize);
            let (ai, aj) = c.arms(&sys.poses);
            let nrm = c.patch.normal;
            let mut b = vec![0.0; n];
            for (body, arm, sign) in [(i, ai, -1.0), (j, aj, 1.0)] {
                let w = if turns[body] {
                    (arm[0] * nrm[1] - arm[1] * nrm[0]) / g[body]
                } else {
                    0.0
                };
                b[3 * body] += sign * nrm[0];
                b[3 * body + 1] += sign * nrm[1];
                b[3 * body + 2] += sign * w;
            }
            let b = nalgebra::DVector::from_vec(b);
            kq += k * c.patch.stiffness * &b * b.transpose();
        }
        let s = nalgebra::DVector::from_iterator(n, (0..n).map(|r| 1.0 / m[r / 3].sqrt()));
        let scaled =
            nalgebra::DMatrix::from_diagonal(&s) * kq * nalgebra::DMatrix::from_diagonal(&s);
        let top = scaled
            .symmetric_eigenvalues()
            .iter()
            .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
        assert!(top <= 2.0 + 1e-9, "largest eigenvalue {top}");
        // and the bound is not loose by orders of magnitude (it is the right scale)
        assert!(top > 0.5, "largest eigenvalue {top}");
    }

    #[test]
    fn lbfgs_refuses_friction_and_descends_on_disks() {
        let shapes = [Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
        let species: Vec<u32> = (0..30).map(|k| k % 2).collect();
        let sys = System {
            shapes: &shapes,
            species: &species,
            poses: pile(),
            pbox: PeriodicBox::new(12.0, 12.0).unwrap(),
        };
        for relaxer in [Relaxer::Lbfgs, Relaxer::LbfgsMass] {
            let frictional = RelaxSpec {
                friction: 0.3,
                ..spec(relaxer)
            };
            let err = relax(&mut sys.clone(), &frictional)
                .unwrap_err()
                .to_string();
            assert!(
                err.contains("relaxer") && err.contains(relaxer.name()),
                "{err}"
            );
        }
        // Disks have one contact per pair, so the energy has no jumps and L-BFGS never
        // hands over to FIRE: its energy falls at every evaluation it accepts, and it
        // needs fewer evaluations than FIRE to the same rest.
        let mut last = f64::INFINITY;
        for steps in [1u64, 2, 4, 8, 16, 32, 64, 128] {
            let mut s = sys.clone();
            let out = relax(
                &mut s,
                &RelaxSpec {
                    max_steps: steps,
                    ..spec(Relaxer::Lbfgs)
                },
            )
            .unwrap();
            assert!(
                out.forces.energy <= last,
                "{steps}: {} > {last}",
                out.forces.energy
            );
            last = out.forces.energy;
        }
        // A jammed state (36 bidisperse disks at φ ≈ 1) is where L-BFGS pays: fewer
        // force evaluations than FIRE to the same rest criterion.
        let dense = dense();
        let species: Vec<u32> = (0..36).map(|k| k % 2).collect();
        let jammed = System {
            shapes: &shapes,
            species: &species,
            poses: dense,
            pbox: PeriodicBox::new(6.3, 6.3).unwrap(),
        };
        let (mut a, mut b) = (jammed.clone(), jammed.clone());
        let lbfgs = relax(&mut a, &spec(Relaxer::Lbfgs)).unwrap();
        let fire = relax(&mut b, &spec(Relaxer::Fire)).unwrap();
        assert!(lbfgs.converged && fire.converged);
        assert!(
            lbfgs.forces.max_depth > 1e-3,
            "jammed: {}",
            lbfgs.forces.max_depth
        );
        assert!(
            lbfgs.steps < fire.steps,
            "{} >= {}",
            lbfgs.steps,
            fire.steps
        );
    }
}
