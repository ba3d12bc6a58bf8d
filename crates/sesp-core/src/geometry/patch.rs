//! Contact patches: the elastic-foundation law between two thick centre lines.
//!
//! Two thick shapes overlap where their centre lines come closer than the sum m of
//! their half-widths. Along a's centre line the overlap depth is
//! δ_b(s) = m − dist(c_a(s), C_b) wherever that is positive, and likewise along b's. The
//! elastic energy of the pair is a bed of independent springs along both lines (the
//! elastic-foundation, or Winkler, model of contact mechanics; Johnson, *Contact
//! Mechanics*, 1985, §5.8):
//!
//! U = (k′/2) [w_a ∫_a δ_b(s)² ds + w_b ∫_b δ_a(t)² dt],
//!
//! with w_a = w_b = ½ between two lines (the law is symmetric in the two bodies) and
//! w = 1 on the line side of a line–disk pair (a disk has no line to integrate along).
//! The integrand is continuous with a continuous derivative in the poses wherever it
//! is integrated, so U is C¹: faces pressed together, corners and cusps against faces,
//! nested arcs and crossing centre lines all have a force that is −∇U, with no jump of
//! the deepest point between a face's ends (the stall of point contacts).
//!
//! Two curved lines of reduced radius of curvature R (1/R = 1/R_a + 1/R_b) pressed by
//! δ feel F = (4√2/3) k′ √R δ^{3/2}: the Hertz exponent. k′ = [`FOUNDATION`] k, so a
//! curved contact of R = 1 (the curve's half-width, the unit of length) feels exactly
//! F = k δ^{3/2}, the law of a disk pair, which stays Hertzian as it was. Flat faces of
//! overlap length L feel F = k′ L δ, a linear spring: a face contact is as stiff as its
//! length.
//!
//! The integrals are Gauss–Legendre sums on the exact curves ([`super::curve`]; exact
//! polylines for rods and user polylines), split where the integrand is not smooth:
//! at the polyline's vertices (the curve's corners and cusps are among them), the
//! depth's maximum on each segment (a crossing of the centre lines is one), the
//! roots δ = 0, and the points where the nearest feature of the other line changes
//! (its face gives way to its corner, one arm of a cusp to the other). Near a cusp of
//! exponent e < 1 the polar parameter is substituted by τ = |φ − φ_c|^e, in which the
//! line's speed is bounded. The integrand vanishes with its slope at every root, so a
//! root found to within ε changes U by O(ε³): the sums are converged to far below the
//! force criteria of the relaxations (the tests compare −∇U by finite differences).
//!
//! Each connected overlap is one [`Patch`]: its net force and torques, energy, normal
//! stiffness and the bars it counts as in the rigidity analysis (two for an extended
//! patch, one for a point-like one).

use super::capsules::{find_near, find_near_among};
use super::curve::{Chart, Jet};
use super::overlap::{check_pair, pair_frame, PairFrame};
use super::pose::{PeriodicBox, Pose};
use super::shape::Shape;
use crate::error::Result;

/// k′ / k: the foundation stiffness per unit length, 3 / (4√2), so that a curved contact
/// of reduced radius of curvature 1 feels F = k δ^{3/2}.
pub const FOUNDATION: f64 = 0.75 * std::f64::consts::FRAC_1_SQRT_2;

/// A patch counts as two bars in the rigidity analysis when the spread of its force
/// along the contact (twice the weighted standard deviation of the node points) exceeds
/// this fraction of the smaller body's bounding radius (docs/decisions.md: measured
/// spreads of point-like and face contacts in packings).
pub const EXTENDED: f64 = 0.1;

/// One connected overlap of two bodies a and b, everything per unit stiffness k, in the
/// lab frame.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Patch {
    /// Centre of pressure: the force-weighted mean of the patch's contact points (each
    /// half-way into the overlap), next to a's origin (not wrapped into the box).
    pub point: [f64; 2],
    /// Unit direction of the net force on b.
    pub normal: [f64; 2],
    /// Deepest overlap of the patch.
    pub depth: f64,
    /// Net force on b (−force on a), per unit k.
    pub force: [f64; 2],
    /// Torques on a and on b about their origins, per unit k.
    pub torque: [f64; 2],
    /// Elastic energy, per unit k.
    pub energy: f64,
    /// Normal stiffness d|F|/dδ (a uniform push of b along `normal`), per unit k.
    pub stiffness: f64,
    /// d stiffness / dδ, per unit k (the patch's roots moving out as it deepens).
    pub stiffness_slope: f64,
    /// Length of the overlap along the centre lines (mean of the two lines; 0 for disks).
    pub length: f64,
    /// Bars the patch counts as in the rigidity analysis: 1, or 2 for an extended patch.
    pub bars: u8,
    /// The bars' points (the same point twice for one bar).
    pub bar_points: [[f64; 2]; 2],
    /// The bars' unit normals.
    pub bar_normals: [[f64; 2]; 2],
}

/// Every contact patch of the two thick shapes (empty when they do not overlap).
pub fn patches(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> Result<Vec<Patch>> {
    patches_by(a, pa, b, pb, pbox, None)
}

/// [`patches`] searching only the segment pairs `near` (see
/// [`super::contact::near_segments`]): the same patches while that list is valid.
pub fn patches_among(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    near: &[(u32, u32)],
) -> Result<Vec<Patch>> {
    patches_by(a, pa, b, pb, pbox, Some(near))
}

fn is_disk(s: &Shape) -> bool {
    s.vertices() == [[0.0, 0.0]]
}

fn patches_by(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    near: Option<&[(u32, u32)]>,
) -> Result<Vec<Patch>> {
    if is_disk(a) && is_disk(b) {
        check_pair(a, pa, b, pb, pbox)?;
        let mut d = [pb.x - pa.x, pb.y - pa.y];
        if let Some(bx) = pbox {
            d = bx.wrap(d);
        }
        return Ok(hertz_pair(a.radius(), b.radius(), pa, d)
            .into_iter()
            .collect());
    }
    let slack = a.chord_error() + b.chord_error();
    let Some(f) = pair_frame(a, pa, b, pb, pbox, slack)? else {
        return Ok(Vec::new());
    };
    let reach = f.margin + slack;
    let mut hits: Vec<(u32, u32, f64)> = Vec::new();
    let mut keep = |i: u32, j: u32, d2: f64| {
        hits.push((i, j, d2));
        false
    };
    match near {
        None => {
            find_near(a.capsules(), b.capsules(), &f.rel, reach, false, &mut keep);
        }
        Some(list) => {
            find_near_among(a.capsules(), b.capsules(), &f.rel, reach, list, &mut keep);
        }
    }
    if hits.is_empty() {
        return Ok(Vec::new());
    }
    Ok(integrate_pair(a, pa, b, &f, &hits))
}

/// The Hertzian patch of two disks of radii ra, rb, b's centre at `d` from a's (None when
/// apart; concentric disks are pushed apart along +x).
fn hertz_pair(ra: f64, rb: f64, pa: &Pose, d: [f64; 2]) -> Option<Patch> {
    let r = super::norm(d[0], d[1]);
    let m = ra + rb;
    if r >= m || r.is_nan() {
        return None;
    }
    let normal = if r > 0.0 {
        [d[0] / r, d[1] / r]
    } else {
        [1.0, 0.0]
    };
    let depth = m - r;
    let at = ra - 0.5 * depth;
    let point = [pa.x + normal[0] * at, pa.y + normal[1] * at];
    let mag = depth * depth.sqrt();
    Some(Patch {
        point,
        normal,
        depth,
        force: [mag * normal[0], mag * normal[1]],
        torque: [0.0, 0.0],
        energy: 0.4 * mag * depth,
        stiffness: 1.5 * depth.sqrt(),
        stiffness_slope: 0.75 / depth.sqrt(),
        length: 0.0,
        bars: 1,
        bar_points: [point; 2],
        bar_normals: [normal; 2],
    })
}

// ---------------------------------------------------------------------------------
// A centre line placed in a's frame

/// One centre line in a's frame: the exact curve of a SeSP, an exact polyline, or a
/// disk's point. Parameters: the polar angle for a chart (vertex k at
/// [`Chart::vertex_param`]), k + fraction on segment k of a polyline.
struct Line<'a> {
    shape: &'a Shape,
    chart: Option<&'a Chart>,
    rot: [f64; 2],
    shift: [f64; 2],
    nseg: i64,
    closed: bool,
}

/// A smooth piece of a line: the vertices that bound it (unwrapped, lo < hi), or the
/// whole of a closed line without kinks (`None` bounds).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    bounds: Option<(i64, i64)>,
}

impl<'a> Line<'a> {
    fn new(shape: &'a Shape, iso: Option<&parry2d_f64::math::Isometry<f64>>) -> Self {
        let (rot, shift) = match iso {
            Some(m) => (
                [m.rotation.cos_angle(), m.rotation.sin_angle()],
                [m.translation.x, m.translation.y],
            ),
            None => ([1.0, 0.0], [0.0, 0.0]),
        };
        Line {
            shape,
            chart: shape.chart(),
            rot,
            shift,
            nseg: shape.segments().len() as i64,
            closed: shape.is_closed(),
        }
    }

    #[inline]
    fn vparam(&self, k: i64) -> f64 {
        match self.chart {
            Some(c) => c.vertex_param(k),
            None => k as f64,
        }
    }

    #[inline]
    fn wrap_vertex(&self, k: i64) -> u32 {
        if self.closed {
            k.rem_euclid(self.nseg) as u32
        } else {
            k.clamp(0, self.nseg) as u32
        }
    }

    /// The smooth piece holding segment `seg` (unwrapped): between the kinks around it,
    /// or the line's ends; every segment of a polyline is a piece of its own.
    #[inline]
    fn piece(&self, seg: i64) -> Piece {
        let Some(chart) = self.chart else {
            return Piece {
                bounds: Some((seg, seg + 1)),
            };
        };
        let kinks = chart.kinks();
        if self.closed {
            if kinks.is_empty() {
                return Piece { bounds: None };
            }
            let n = self.nseg;
            let (q, r) = (seg.div_euclid(n), seg.rem_euclid(n));
            // last kink <= r (or the last one, a turn earlier) and first kink > r
            let pos = kinks.partition_point(|&k| (k as i64) <= r);
            let lo = if pos > 0 {
                kinks[pos - 1] as i64
            } else {
                kinks[kinks.len() - 1] as i64 - n
            };
            let hi = if pos < kinks.len() {
                kinks[pos] as i64
            } else {
                kinks[0] as i64 + n
            };
            return Piece {
                bounds: Some((lo + q * n, hi + q * n)),
            };
        }
        let pos = kinks.partition_point(|&k| (k as i64) <= seg);
        let lo = if pos > 0 { kinks[pos - 1] as i64 } else { 0 };
        let hi = kinks
            .get(pos)
            .map_or(self.nseg, |&k| (k as i64).min(self.nseg));
        Piece {
            bounds: Some((lo, hi.max(seg + 1))),
        }
    }

    /// Whether vertex k is a corner or cusp of a chart (where a parametric chart's speed
    /// vanishes).
    #[inline]
    fn is_kink(&self, k: i64) -> bool {
        self.chart.is_some_and(|c| {
            let kinks = c.kinks();
            !kinks.is_empty() && {
                let v = if self.closed {
                    k.rem_euclid(self.nseg)
                } else {
                    k
                };
                v >= 0 && kinks.binary_search(&(v as usize)).is_ok()
            }
        })
    }

    /// The piece's identity (its first vertex, wrapped; `u32::MAX` for a whole loop).
    #[inline]
    fn piece_id(&self, p: Piece) -> u32 {
        match p.bounds {
            Some((lo, _)) => self.wrap_vertex(lo),
            None => u32::MAX,
        }
    }

    #[inline]
    fn place(&self, v: [f64; 2]) -> [f64; 2] {
        [
            self.rot[0] * v[0] - self.rot[1] * v[1],
            self.rot[1] * v[0] + self.rot[0] * v[1],
        ]
    }

    /// A point of the body frame, placed (rotated, then shifted).
    #[inline]
    fn locate(&self, v: [f64; 2]) -> [f64; 2] {
        let q = self.place(v);
        [q[0] + self.shift[0], q[1] + self.shift[1]]
    }

    /// A placed point, back in the body frame (the inverse of [`Line::locate`]).
    #[inline]
    fn to_body(&self, p: [f64; 2]) -> [f64; 2] {
        let d = sub(p, self.shift);
        [
            self.rot[0] * d[0] + self.rot[1] * d[1],
            -self.rot[1] * d[0] + self.rot[0] * d[1],
        ]
    }

    /// The placed point and derivatives at parameter t (of segment `seg` for polylines).
    #[inline]
    fn jet(&self, t: f64, seg: i64) -> Jet {
        let j = match self.chart {
            Some(c) => c.jet(t),
            None => {
                let k = if self.closed {
                    seg.rem_euclid(self.nseg)
                } else {
                    seg.clamp(0, self.nseg - 1)
                } as usize;
                let [p0, p1] = self.shape.segments()[k];
                let u = t - seg as f64;
                Jet {
                    p: [p0[0] + u * (p1[0] - p0[0]), p0[1] + u * (p1[1] - p0[1])],
                    d1: [p1[0] - p0[0], p1[1] - p0[1]],
                    d2: [0.0, 0.0],
                }
            }
        };
        Jet {
            p: self.locate(j.p),
            d1: self.place(j.d1),
            d2: self.place(j.d2),
        }
    }

    /// The placed jet of the unit circle at the angle whose (sin, cos) is given.
    #[inline]
    fn circle_jet(&self, s: f64, c: f64) -> Jet {
        Jet {
            p: self.locate([c, s]),
            d1: self.place([-s, c]),
            d2: self.place([-c, -s]),
        }
    }

    /// Segment (unwrapped, near `hint`) whose parameter range holds t.
    fn seg_of(&self, t: f64, hint: i64) -> i64 {
        if self.chart.is_none() {
            return hint;
        }
        let mut k = hint;
        for _ in 0..4 * self.nseg.max(4) {
            if t < self.vparam(k) && (self.closed || k > 0) {
                k -= 1;
            } else if t > self.vparam(k + 1) && (self.closed || k < self.nseg - 1) {
                k += 1;
            } else {
                break;
            }
        }
        k
    }

    /// Segments between segments a and b (around a closed line the shorter way).
    fn seg_gap(&self, a: i64, b: i64) -> i64 {
        if self.closed {
            let d = (a - b).rem_euclid(self.nseg);
            d.min(self.nseg - d)
        } else {
            (a - b).abs()
        }
    }
}

/// What a point's nearest place on a line is: inside a smooth piece (its id) on one side
/// of the line, or a vertex (a kink or an end, wrapped) or a disk's centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Feature {
    Piece(u32, bool),
    Vertex(u32),
}

/// The nearest point of a line to a point P.
#[derive(Debug, Clone, Copy)]
struct Foot {
    t: f64,
    seg: i64,
    jet: Jet,
    dist: f64,
    feature: Feature,
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// Changes of the nearest feature of the other line that one Gauss interval is split at.
const SPLITS: u32 = 4;

/// Longest parameter range of one Gauss interval on a parametric-angle chart (n ≤ 1):
/// 4-point Gauss is then exact to ~1e-11 for the trigonometric polynomials of
/// frequency ~6 that the squared depth along a face is in θ. At the search tolerance
/// 1e-3 an n = 1 segment spans 0.098 rad, so it is one interval (0.035 split it in
/// three: n = 1 pairs 5–12 % slower, forces the same to the gradient test's 1e-5).
const PARAMETRIC_SPAN: f64 = 0.1;

/// Halvings of the bracket around a change of the other line's nearest feature where
/// the foot moves on continuously (a piece gives way to its end vertex): the gap left,
/// 2⁻²⁴ ≈ 6e-8 of a node spacing, is integrated by the trapezoid rule, an error of
/// O(gap²) in U and in the force, whose integrands are both continuous there.
const SWITCH_HALVINGS: u32 = 24;

/// Halvings where the force's integrand jumps: the foot jumps (one arm of a cusp or
/// corner to the other) or the centre lines cross (the normal flips; `Pass::jumps`).
/// The trapezoid is then wrong by O(gap × jump), and as the bisection's grid slides
/// past the change that error is a sawtooth in the poses. At 24 halvings it was 2e-4 of a corner-on-arms
/// pair's force (n = 50, crossing lines), a noise floor on which L-BFGS stalled in n = 50 packings near
/// jamming; at 48 (a gap of 4e-15) it is at rounding (docs/hard_cases.md).
const JUMP_HALVINGS: u32 = 48;

/// Feet this far apart across a bracket are on two sides of a jump.
const FOOT_JUMP: f64 = 1e-6;

/// Whether two feet are more than [`FOOT_JUMP`] apart: on two sides of a jump.
fn feet_apart(p: [f64; 2], q: [f64; 2]) -> bool {
    super::norm(p[0] - q[0], p[1] - q[1]) > FOOT_JUMP
}

/// Depth slopes dg/du this different across a bracket are on two sides of a crossing
/// of the centre lines (where the slope flips sign; a smooth slope changes by about
/// its curvature × the gap, 6e-8 × a node spacing, across a continuous change).
const SLOPE_JUMP: f64 = 1e-6;

/// Splits of a Gauss interval at the linear model's root from a deep end
/// ([`Pass::integrate_knees`]).
const KNEE_SPLITS: u32 = 3;

/// A deep end's slope must exceed the far end's by 1 / this for a knee split
/// ([`Pass::knee`]); the split point reaches the far end as the ratio rises to it.
const KNEE: f64 = 0.1;

/// A knee's far end must also be this much shallower than its deep end, in units of
/// [`KNEE`]: the split is for a fall into a near-zero tail, not for a rise out of a
/// shallow minimum (crossing centre lines, where the linear model's root is no root).
const TAIL: f64 = 10.0;

/// A Gauss interval is halved where its chord × the distance's bend exceeds this (a
/// vertex of the other line closer than 4 chords, or a piece as sharply curved).
const SHARP: f64 = 0.25;

/// Halvings of a Gauss interval towards a nearby vertex of the other line.
const GRADE: u32 = 10;

/// How far inside a segment (relative to its parameter range) a corner or cusp is
/// evaluated, where the parametric chart's derivatives are one-sided.
const NUDGE: f64 = 1e-12;

/// Segments either side of the current one that a projection step may cross.
const WINDOW: i64 = 4;

/// Y's candidates for one X segment are the hits that are local minima of the polyline
/// distance along Y (no adjacent hit of the same piece nearer): one per basin of the
/// distance to Y. A sharply bent piece (the corners of n = 8 and 50) holds a nearest
/// point on each side of its bend, as few as three segments apart where the point lies
/// near the corner's axis, and a projection from one does not reach the other; a
/// warm start stands only for the candidates within this many segments of where it
/// settled. Keeping one candidate in every 8 segments dropped the other side of an
/// n = 8 corner: the foot stayed on the far side, and the energy jumped by 0.3 % where
/// the nearest hit changed sides (docs/hard_cases.md). It decides where to search only.
/// Integrals are split where the nearest feature changes or the nearest point jumps
/// from one basin to another ([`Eval::jumped`]), never where it slides over many short
/// segments of one piece (a side against a squircle's corner): a split there came and
/// went under a 2.5e-10 move, and the energy jumped with it.
const BASIN: i64 = 1;

impl Line<'_> {
    /// The nearest point to P on the piece holding segment `seg`: Newton on the squared
    /// distance from `t0`, steps capped to a window of segments, never uphill.
    fn project_piece(&self, p: [f64; 2], seg: i64, t0: f64, jet0: Option<Jet>) -> Foot {
        let piece = self.piece(seg);
        let (plo, phi) = match piece.bounds {
            Some((lo, hi)) => {
                let (a, b) = (self.vparam(lo), self.vparam(hi));
                // a hair inside at corners and cusps (one-sided derivatives)
                let ha = if self.is_kink(lo) {
                    NUDGE * (self.vparam(lo + 1) - a)
                } else {
                    0.0
                };
                let hb = if self.is_kink(hi) {
                    NUDGE * (b - self.vparam(hi - 1))
                } else {
                    0.0
                };
                (a + ha, b - hb)
            }
            None => (f64::NEG_INFINITY, f64::INFINITY),
        };
        if self.chart.is_some_and(|c| c.is_circle()) {
            return self.project_circle(p, seg, t0, piece, plo, phi);
        }
        if let (Some(chart), Some((lo, hi))) = (self.chart, piece.bounds) {
            if chart.is_straight() {
                return self.project_straight(p, seg, chart, piece, (lo, hi), (plo, phi));
            }
        }
        // steps of at most a quarter of a window of segments around the start
        let cap =
            0.25 * (self.vparam(seg + 1 + WINDOW).min(phi) - self.vparam(seg - WINDOW).max(plo));
        let size = 1.0 + dot(p, p).sqrt();
        // a polyline's piece is its segment; a chart's jets need no segment
        let mut t = t0.clamp(plo, phi);
        // a warm start's own jet serves the first Newton step
        let mut jet = match jet0 {
            Some(j) if t == t0 => j,
            _ => self.jet(t, seg),
        };
        for _ in 0..40 {
            let r = sub(jet.p, p);
            let f = 0.5 * dot(r, r);
            let g = dot(r, jet.d1);
            let speed2 = dot(jet.d1, jet.d1);
            let h = speed2 + dot(r, jet.d2);
            let at_end = t <= plo || t >= phi;
            // at a corner or cusp the parametric speed vanishes: a minimum there if
            // the distance grows inwards to second order
            let stationary = at_end && g.abs() <= 1e-14 * size * size;
            if (t <= plo && g > 0.0) || (t >= phi && g < 0.0) || (stationary && h >= 0.0) {
                break; // pinned at the piece's end
            }
            let mut dt = if stationary {
                // a maximum of the distance: step inwards
                0.2 * cap * if t <= plo { 1.0 } else { -1.0 }
            } else if h > 0.0 {
                -g / h
            } else {
                -g / speed2.max(1e-300)
            };
            if cap > 0.0 {
                dt = dt.clamp(-cap, cap);
            }
            // never uphill (halving the step); a step that moves the point by less than
            // 1e-5 is Newton's last one (it leaves ~1e-10 of the size, and the distance
            // is stationary: ~1e-20), taken even where rounding makes it look uphill
            let mut last = false;
            let mut taken = false;
            for _ in 0..30 {
                let next = (t + dt).clamp(plo, phi);
                if next == t {
                    break;
                }
                let jn = self.jet(next, seg);
                let rn = sub(jn.p, p);
                let speed = speed2.max(dot(jn.d1, jn.d1)).sqrt();
                let tiny = (next - t).abs() * speed < 1e-5 * size;
                if 0.5 * dot(rn, rn) <= f || tiny {
                    (t, jet, last, taken) = (next, jn, tiny, true);
                    break;
                }
                dt *= 0.5;
            }
            if !taken || last {
                break;
            }
        }
        // At a corner or cusp the parametric speed vanishes, and Newton stops where its
        // steps no longer move the point, short of the end in the parameter: a foot
        // within rounding of an end's point is the end's
        let at = |bound: f64, k: i64| {
            (t - bound).abs() <= 1e-6 * (phi - plo) && {
                let q = self.jet(bound, k).p;
                super::norm(q[0] - jet.p[0], q[1] - jet.p[1]) <= 1e-13 * size
            }
        };
        let ends = match piece.bounds {
            Some((lo, hi)) => (t <= plo || at(plo, lo), t >= phi || at(phi, hi - 1)),
            None => (false, false),
        };
        self.foot(p, t, seg, jet, piece, ends)
    }

    /// The foot at parameter t (point and derivatives `jet`) of the piece: the piece's
    /// lower or upper end vertex where `ends` says it is at one, else inside the piece.
    fn foot(
        &self,
        p: [f64; 2],
        t: f64,
        seg: i64,
        jet: Jet,
        piece: Piece,
        ends: (bool, bool),
    ) -> Foot {
        let feature = match (piece.bounds, ends) {
            (Some((lo, _)), (true, _)) => Feature::Vertex(self.wrap_vertex(lo)),
            (Some((_, hi)), (_, true)) => Feature::Vertex(self.wrap_vertex(hi)),
            _ => Feature::Piece(self.piece_id(piece), cross(jet.d1, sub(p, jet.p)) >= 0.0),
        };
        Foot {
            t,
            seg: self.seg_of(t, seg),
            jet,
            dist: super::norm(jet.p[0] - p[0], jet.p[1] - p[1]),
            feature,
        }
    }

    /// [`Line::project_piece`] on the unit circle: the nearest point is radial, at the
    /// polar angle of P (unwrapped next to `t0`), or the piece's end nearer to it.
    fn project_circle(
        &self,
        p: [f64; 2],
        seg: i64,
        t0: f64,
        piece: Piece,
        plo: f64,
        phi: f64,
    ) -> Foot {
        // P in the body frame, relative to the circle's centre
        let local = self.to_body(p);
        let raw = local[1].atan2(local[0]);
        let turns = ((t0 - raw) / std::f64::consts::TAU).round();
        let free = raw + turns * std::f64::consts::TAU;
        // outside the piece: the end nearer along the circle (both ends are reached
        // along it, the nearer end is the nearer point)
        let t = if free < plo || free > phi {
            let gap = |b: f64| {
                let x = (free - b).rem_euclid(std::f64::consts::TAU);
                x.min(std::f64::consts::TAU - x)
            };
            if gap(plo) <= gap(phi) {
                plo
            } else {
                phi
            }
        } else {
            free
        };
        let rho = super::norm(local[0], local[1]);
        let jet = if t == free && rho > 0.0 {
            // radial: the foot's (cos, sin) is P's direction, no trigonometry
            self.circle_jet(local[1] / rho, local[0] / rho)
        } else {
            self.jet(t, seg)
        };
        self.foot(p, t, seg, jet, piece, (t <= plo, t >= phi))
    }

    /// The polyline's vertex k (unwrapped), placed: a point of the curve itself.
    fn placed_vertex(&self, k: i64) -> [f64; 2] {
        let v = if self.closed {
            self.shape.segments()[k.rem_euclid(self.nseg) as usize][0]
        } else if k >= self.nseg {
            self.shape.segments()[(self.nseg - 1) as usize][1]
        } else {
            self.shape.segments()[k.max(0) as usize][0]
        };
        self.locate(v)
    }

    /// [`Line::project_piece`] on a straight piece (n = m = 1 between corners): the
    /// nearest point of the chord between the piece's end vertices, which is the piece
    /// itself, its parameter from the chart's inverse map. No Newton, no jets.
    fn project_straight(
        &self,
        p: [f64; 2],
        seg: i64,
        chart: &Chart,
        piece: Piece,
        (lo, hi): (i64, i64),
        (plo, phi): (f64, f64),
    ) -> Foot {
        let (q0, q1) = (self.placed_vertex(lo), self.placed_vertex(hi));
        let d = sub(q1, q0);
        let l2 = dot(d, d);
        let u = if l2 > 0.0 {
            dot(sub(p, q0), d) / l2
        } else {
            0.0
        };
        let (t, point, feature) = if u <= 0.0 {
            (plo, q0, Feature::Vertex(self.wrap_vertex(lo)))
        } else if u >= 1.0 {
            (phi, q1, Feature::Vertex(self.wrap_vertex(hi)))
        } else {
            let point = [q0[0] + u * d[0], q0[1] + u * d[1]];
            // the foot's parameter in the body frame, unwrapped into the piece
            let raw = chart.parameter_of(self.to_body(point));
            let mid = 0.5 * (plo + phi);
            let turns = ((mid - raw) / std::f64::consts::TAU).round();
            let t = (raw + turns * std::f64::consts::TAU).clamp(plo, phi);
            let side = cross(d, sub(p, point)) >= 0.0;
            (t, point, Feature::Piece(self.piece_id(piece), side))
        };
        // the chord's direction stands for the tangent (only its direction is read:
        // the side, and a curvature of 0)
        let jet = Jet {
            p: point,
            d1: d,
            d2: [0.0, 0.0],
        };
        Foot {
            t,
            seg: self.seg_of(t, seg),
            jet,
            dist: super::norm(p[0] - point[0], p[1] - point[1]),
            feature,
        }
    }

    /// Start parameter on segment k for the nearest point to P (from the chord, whose
    /// ends are the polyline's vertices: the curve's own points).
    fn chord_start(&self, p: [f64; 2], k: i64) -> f64 {
        let (t0, t1) = (self.vparam(k), self.vparam(k + 1));
        let w = if self.closed {
            k.rem_euclid(self.nseg)
        } else {
            k.clamp(0, self.nseg - 1)
        } as usize;
        let [v0, v1] = self.shape.segments()[w];
        let (q0, q1) = (self.locate(v0), self.locate(v1));
        let d = sub(q1, q0);
        let l2 = dot(d, d);
        let u = if l2 > 0.0 {
            (dot(sub(p, q0), d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        t0 + u * (t1 - t0)
    }

    /// The nearest point to P on the piece of segment `seg` from `warm` (else from the
    /// chord) and, where that is a kink, on the pieces beyond it.
    fn project(&self, p: [f64; 2], seg: i64, warm: Option<&Foot>) -> Foot {
        if is_disk(self.shape) {
            let q = self.shift;
            return Foot {
                t: 0.0,
                seg: 0,
                jet: Jet {
                    p: q,
                    d1: [0.0, 0.0],
                    d2: [0.0, 0.0],
                },
                dist: super::norm(p[0] - q[0], p[1] - q[1]),
                feature: Feature::Vertex(0),
            };
        }
        let mut foot = match warm {
            Some(w) => self.project_piece(p, seg, w.t, Some(w.jet)),
            None => self.project_piece(p, seg, self.chord_start(p, seg), None),
        };
        for _ in 0..4 {
            let Feature::Vertex(_) = foot.feature else {
                break;
            };
            let Some((lo, hi)) = self.piece(foot.seg).bounds else {
                break;
            };
            let at_lo = 2.0 * foot.t <= self.vparam(lo) + self.vparam(hi);
            let other = if at_lo { lo - 1 } else { hi };
            if !self.closed && !(0..self.nseg).contains(&other) {
                break; // a true end of the line
            }
            let alt = self.project_piece(p, other, foot.t, None);
            if alt.dist < foot.dist {
                foot = alt;
            } else {
                break;
            }
        }
        foot
    }
}

// ---------------------------------------------------------------------------------
// Integration along one line

/// Gauss–Legendre nodes and weights on [−1, 1], 4 points (exact to degree 7; 3 points
/// miss 2e-5 of the force of two n = 8 flanks pressed together, measured).
const GAUSS: [(f64, f64); NODES] = [
    (-0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
    (-0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.339_981_043_584_856_3, 0.652_145_154_862_546_1),
    (0.861_136_311_594_052_6, 0.347_854_845_137_453_9),
];

/// Gauss nodes per interval.
const NODES: usize = 4;

/// Depth and its derivatives at one parameter of the integrated line.
#[derive(Debug, Clone, Copy)]
struct Eval {
    u: f64,
    jet: Jet,
    foot: Foot,
    /// m − distance.
    g: f64,
    /// dg/du.
    dg: f64,
    /// d²g/du².
    ddg: f64,
    /// |∂²D/∂s²| across the other line's foot: how sharply the distance D bends
    /// (1/D at a vertex, |κ / (1 − κ D)| on a piece of curvature κ); a Gauss interval
    /// much longer than 1 / bend does not resolve it.
    bend: f64,
    /// The nearest point is not where the warm start's projection settled (more than
    /// [`FOOT_JUMP`] from it): between the warm start's point and this one the foot
    /// jumped from one basin of the other line to another, possibly of one piece.
    jumped: bool,
}

/// A node's contribution: the two lines' points on its line of action, the unit vector
/// from a's to b's, how deep, with which weight (integration measure × pass weight).
#[derive(Debug, Clone, Copy)]
struct Node {
    a_point: [f64; 2],
    b_point: [f64; 2],
    dir: [f64; 2],
    depth: f64,
    weight: f64,
}

/// A connected overlap found by one pass: its nodes and the segments it touches on a
/// and on b (its own and its feet's).
#[derive(Debug, Default, Clone)]
struct Component {
    nodes: Vec<Node>,
    segs_a: Vec<i64>,
    segs_b: Vec<i64>,
    depth: f64,
    /// Σ over its roots of the pass weight × |ds/dg| (the stiffness slope / k′).
    slope: f64,
}

/// The deepest g of an interval from its ends and Gauss nodes: a parabola through the
/// deepest point and its neighbours where that is inside (its vertex, no deeper than
/// the rise to it allows), else the deepest point.
fn interpolated_peak(l: &Eval, nodes: &[Eval; NODES], r: &Eval) -> f64 {
    let mut pts = [(0.0, 0.0); NODES + 2];
    pts[0] = (l.u, l.g);
    for (p, e) in pts[1..=NODES].iter_mut().zip(nodes) {
        *p = (e.u, e.g);
    }
    pts[NODES + 1] = (r.u, r.g);
    let (k, &(_, gk)) = pts
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .expect("nodes and ends");
    if k == 0 || k == NODES + 1 {
        return gk;
    }
    let ((x0, y0), (x1, y1), (x2, y2)) = (pts[k - 1], pts[k], pts[k + 1]);
    // divided differences: y = y1 + b (x − x1) + c (x − x1)(x − x0)... in Newton form
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let c = (d12 - d01) / (x2 - x0);
    if c >= 0.0 {
        return gk;
    }
    // vertex of y = y1 + d01 (x − x1) + c (x − x1)(x − x0)
    let xv = 0.5 * (x0 + x1) - d01 / (2.0 * c);
    let yv = y1 + d01 * (xv - x1) + c * (xv - x1) * (xv - x0);
    if xv > x0 && xv < x2 && yv.is_finite() {
        yv.max(gk).min(gk + (gk - y0.min(y2)))
    } else {
        gk
    }
}

fn push_seg(v: &mut Vec<i64>, s: i64) {
    if v.last() != Some(&s) {
        v.push(s);
    }
}

/// One pass: integrate along line X the overlap with line Y.
struct Pass<'l, 'a> {
    x: &'l Line<'a>,
    y: &'l Line<'a>,
    m: f64,
    weight: f64,
    x_is_a: bool,
    /// Y's candidate segments for the current X segment: the hits nearer than their
    /// neighbours on Y (one per basin of the distance, see [`BASIN`]), nearest first.
    cands: Vec<i64>,
    /// Some piece of Y holds more than one of `cands` (a bent piece, one candidate per
    /// basin): only then can the foot jump without its feature changing.
    bent: bool,
    /// Evaluations at X's vertices, shared by the segments either side.
    cache: Vec<(i64, Eval)>,
    /// The current segment's mean speed |Δc| / Δu: the scale of its termination tests
    /// (the speed at a corner or cusp vanishes).
    speed: f64,
}

impl Pass<'_, '_> {
    /// g and its derivatives at parameter u of X's segment `seg`, Y's nearest point
    /// searched from `warm` (its segment and parameter) and on every candidate piece.
    fn eval(&self, u: f64, seg: i64, warm: Option<Foot>) -> Eval {
        let jet = self.x.jet(u, seg);
        let mut foot: Option<Foot> = None;
        let mut consider = |f: Foot| {
            if foot.is_none_or(|b| f.dist < b.dist) {
                foot = Some(f);
            }
        };
        // a warm start stands for the candidates of its piece next to where it settled
        let mut settled: Option<[f64; 2]> = None;
        let first = warm.map(|w| {
            let f = self.y.project(jet.p, w.seg, Some(&w));
            settled = Some(f.jet.p);
            let at = (self.y.piece_id(self.y.piece(f.seg)), f.seg);
            consider(f);
            at
        });
        for &c in &self.cands {
            if first.is_some_and(|(id, fs)| {
                self.y.piece_id(self.y.piece(c)) == id && self.y.seg_gap(c, fs) <= BASIN
            }) {
                continue;
            }
            consider(self.y.project(jet.p, c, None));
        }
        let foot = foot.expect("a warm start or a candidate");
        let jumped = settled.is_some_and(|q| feet_apart(q, foot.jet.p));
        let r = sub(jet.p, foot.jet.p);
        let dist = foot.dist;
        let (dg, ddg, bend) = if dist > 0.0 {
            let n = [r[0] / dist, r[1] / dist];
            let t = [-n[1], n[0]];
            let vt = dot(jet.d1, t);
            // the distance's Hessian along the foot's tangent: 1/D at a vertex,
            // −κ / (1 − κ D) on a piece (κ the curvature towards P)
            let h = match foot.feature {
                Feature::Vertex(_) => 1.0 / dist,
                Feature::Piece(..) => {
                    let s2 = dot(foot.jet.d1, foot.jet.d1).max(1e-300);
                    let k = dot(foot.jet.d2, n) / s2;
                    -k / (1.0 - k * dist)
                }
            };
            (-dot(n, jet.d1), -(dot(n, jet.d2) + vt * vt * h), h.abs())
        } else {
            (0.0, 0.0, 0.0)
        };
        Eval {
            u,
            jet,
            foot,
            g: self.m - dist,
            dg,
            ddg,
            bend,
            jumped,
        }
    }

    fn vertex_eval(&mut self, k: i64, seg: i64) -> Eval {
        if self.x.is_kink(k) {
            // The parametric speed vanishes at a corner or cusp and the second
            // derivative is one-sided: evaluate a hair inside this segment
            let (u0, u1) = (self.x.vparam(seg), self.x.vparam(seg + 1));
            let hair = NUDGE * (u1 - u0);
            let u = if k == seg { u0 + hair } else { u1 - hair };
            return self.eval(u, seg, None);
        }
        let key = if self.x.closed {
            k.rem_euclid(self.x.nseg)
        } else {
            k
        };
        if let Some(&(_, e)) = self.cache.iter().find(|(v, _)| *v == key) {
            return Eval {
                u: self.x.vparam(k),
                ..e
            };
        }
        let e = self.eval(self.x.vparam(k), seg, None);
        self.cache.push((key, e));
        e
    }

    fn warm(e: &Eval) -> Option<Foot> {
        Some(e.foot)
    }

    /// The extremum of g on [a, b] where `sign` × g' is > 0 at a and < 0 at b (a
    /// maximum for sign 1, a minimum for −1), or the first point found past zero
    /// (g > 0 towards a maximum, g ≤ 0 towards a minimum): safeguarded Newton on g' (a
    /// crossing of the lines, where g' jumps, is found by bisection).
    fn extremum(&self, mut a: Eval, mut b: Eval, seg: i64, sign: f64) -> Eval {
        let speed = self.speed;
        let newton = |e: &Eval| {
            if sign * e.ddg < 0.0 {
                e.u - e.dg / e.ddg
            } else {
                f64::NAN
            }
        };
        let mut guess = newton(&a);
        if !(guess > a.u && guess < b.u) {
            guess = 0.5 * (a.u + b.u);
        }
        let mut x = a;
        for _ in 0..60 {
            x = self.eval(guess, seg, Self::warm(&x));
            if sign * x.dg > 0.0 {
                a = x;
            } else {
                b = x;
            }
            // A point past zero is all the callers need: inside the overlap around a
            // maximum (its roots are bracketed either side, g being unimodal on a
            // segment), outside it at a minimum
            if (sign > 0.0 && x.g > 0.0) || (sign < 0.0 && x.g <= 0.0) {
                break;
            }
            let width = (b.u - a.u) * speed;
            let nt = newton(&x);
            let inside = nt > a.u && nt < b.u;
            let step = (nt - x.u).abs() * speed;
            // Newton's own model of the extremum, converged: it stays on this side of 0
            let model = x.g - 0.5 * x.dg * x.dg / x.ddg;
            let settled = inside && step < 1e-8 && sign * model < -1e-12 * self.m;
            if width < 1e-13 || x.dg == 0.0 || (inside && step < 1e-14) || settled {
                break;
            }
            guess = if inside && step < 0.5 * width {
                nt
            } else {
                0.5 * (a.u + b.u)
            };
        }
        x
    }

    /// The end on the overlap side of the root of g between `out` (g ≤ 0) and `inn`
    /// (g > 0): safeguarded Newton. U changes by O(ε³) with the root's error ε.
    fn root(&self, mut out: Eval, mut inn: Eval, seg: i64) -> Eval {
        let speed = self.speed;
        let length = (out.u - inn.u).abs() * speed;
        let (l, h) = (out.u.min(inn.u), out.u.max(inn.u));
        // From an extremum (g' ≈ 0) the quadratic model's root; else Newton from the
        // end nearer the root
        let quadratic = if inn.ddg < 0.0 {
            let d = (inn.dg * inn.dg - 2.0 * inn.g * inn.ddg).sqrt();
            let step = if out.u > inn.u {
                (-inn.dg - d) / inn.ddg
            } else {
                (-inn.dg + d) / inn.ddg
            };
            inn.u + step
        } else {
            f64::NAN
        };
        let mut x = if -out.g < inn.g { out } else { inn };
        let newton = |x: &Eval, l: f64, h: f64| {
            let nt = x.u - x.g / x.dg;
            if nt > l && nt < h {
                nt
            } else {
                0.5 * (l + h)
            }
        };
        let mut guess = if quadratic > l && quadratic < h {
            quadratic
        } else {
            newton(&x, l, h)
        };
        let mut converged = false;
        for _ in 0..60 {
            let moved = (guess - x.u).abs() * speed;
            x = self.eval(guess, seg, Self::warm(&x));
            if x.g <= 0.0 {
                out = x;
            } else {
                inn = x;
            }
            // a root within ε changes U by O(ε³) and the forces by O(ε²): Newton's next
            // step below 1e-5 of the interval is left untaken
            let (l, h) = (out.u.min(inn.u), out.u.max(inn.u));
            let next = (x.g / x.dg).abs() * speed;
            if x.g.abs() <= 1e-15 * self.m
                || next < 1e-5 * length
                || moved < 1e-7 * length
                || (h - l) * speed < 1e-14
            {
                converged = true;
                break;
            }
            guess = newton(&x, l, h);
        }
        // Newton may close in from outside: its last point is the root (g clamped to
        // 0, the sliver it leaves is O(ε³)); unconverged, the bracket's inner end
        let mut end = if converged { x } else { inn };
        end.g = end.g.max(0.0);
        end
    }

    /// Where Y's nearest feature changes between a and b: the last evaluation with a's
    /// feature and the first with another (bisection to [`SWITCH_HALVINGS`], or to
    /// [`JUMP_HALVINGS`] where the foot jumps).
    fn switch(&self, mut a: Eval, mut b: Eval, seg: i64) -> (Eval, Eval) {
        let fa = a.foot.feature;
        for k in 0..JUMP_HALVINGS {
            if k >= SWITCH_HALVINGS && !Self::jumps(&a, &b) {
                break;
            }
            let mid = 0.5 * (a.u + b.u);
            if !(mid > a.u && mid < b.u) {
                break;
            }
            let e = self.eval(mid, seg, Self::warm(&a));
            if e.foot.feature == fa && !e.jumped {
                a = e;
            } else {
                b = e;
            }
        }
        (a, b)
    }

    /// Whether Y's nearest point at b lies in another basin than a's (of one feature):
    /// projected from a's foot, b's point settles more than [`FOOT_JUMP`] from b's foot.
    /// Only where a piece of Y is bent (more than one basin among the candidates).
    fn basin_jump(&self, a: &Eval, b: &Eval) -> bool {
        if !self.bent || a.foot.feature != b.foot.feature {
            return false;
        }
        let settled = self.y.project(b.jet.p, a.foot.seg, Some(&a.foot));
        feet_apart(settled.jet.p, b.foot.jet.p)
    }

    /// Whether the force's integrand jumps between a and b, two sides of a change of
    /// feature: the foot jumps (feet more than [`FOOT_JUMP`] apart), or the centre
    /// lines cross (the depth's slope flips, by more than [`SLOPE_JUMP`]).
    fn jumps(a: &Eval, b: &Eval) -> bool {
        feet_apart(a.foot.jet.p, b.foot.jet.p) || (a.dg - b.dg).abs() > SLOPE_JUMP
    }

    /// Where [l, r] is split at a knee ([`Pass::integrate_knees`]), and the end to
    /// start from. From the deep end e (g > 0, falling into the interval) the linear
    /// model's root lies g / |g'| in; the interval bends there into a tail when the far
    /// end is both flatter and shallower: ρ, the larger of the slope ratio and
    /// [`TAIL`] × the depth ratio, is small. The split point slides from that root
    /// (ρ = 0) to the far end (ρ = [`KNEE`]), where it leaves nothing to split: it is
    /// continuous in the poses, and a profile of one steady slope is never split.
    fn knee<'e>(l: &'e Eval, r: &'e Eval) -> Option<(f64, &'e Eval)> {
        let width = r.u - l.u;
        let reach = |deep: &Eval, far: &Eval, inward: f64| {
            let falling = deep.g > 0.0 && inward * deep.dg < 0.0;
            let root = deep.g / deep.dg.abs();
            // a tail: the far end both flatter and shallower (near zero)
            let ratio = (far.dg.abs() / deep.dg.abs()).max(TAIL * far.g.max(0.0) / deep.g);
            (falling && root < width && ratio < KNEE).then(|| root + (width - root) * ratio / KNEE)
        };
        let from_l = reach(l, r, 1.0).map(|d| (l.u + d, l));
        let from_r = reach(r, l, -1.0).map(|d| (r.u - d, r));
        let pick = match (from_l, from_r) {
            (Some(a), Some(b)) => Some(if a.0 - l.u <= r.u - b.0 { a } else { b }),
            (a, b) => a.or(b),
        };
        pick.filter(|&(u, _)| u > l.u && u < r.u)
    }

    /// Gauss nodes (u, du weight) on [l, r].
    fn nodes_on(l: f64, r: f64) -> [(f64, f64); NODES] {
        let (c, h) = (0.5 * (l + r), 0.5 * (r - l));
        GAUSS.map(|(x, w)| (c + h * x, h * w))
    }

    /// Integrates [l, r] of X's segment `seg` (g ≥ 0 between) into `comp`, split where
    /// Y's nearest feature changes (at most `splits` more times).
    fn integrate(&self, l: Eval, r: Eval, seg: i64, splits: u32, grade: u32, comp: &mut Component) {
        self.integrate_knees(l, r, seg, splits, grade, KNEE_SPLITS, comp);
    }

    /// [`Pass::integrate`] with `knees` splits left at the linear model's root from a
    /// deep end. A steep fall into a near-flat tail (a tip pressed in, the other
    /// body's face lying almost flat beyond it) puts the overlap's weight within
    /// g / |g'| of the deep end, a boundary layer that one Gauss interval over the
    /// whole tail does not resolve (3 % of a patch's energy, and an error that moved
    /// with the poses: docs/hard_cases.md). The split point moves continuously with the
    /// poses and reaches the far end exactly where the layer fills the interval, so
    /// the quadrature stays continuous where the split begins.
    #[allow(clippy::too_many_arguments)]
    fn integrate_knees(
        &self,
        l: Eval,
        r: Eval,
        seg: i64,
        splits: u32,
        grade: u32,
        knees: u32,
        comp: &mut Component,
    ) {
        if r.u <= l.u {
            return;
        }
        if knees > 0 {
            if let Some((u, warm)) = Self::knee(&l, &r) {
                let mid = self.eval(u, seg, Self::warm(warm));
                self.integrate_knees(l, mid, seg, splits, grade, knees - 1, comp);
                self.integrate_knees(mid, r, seg, splits, grade, knees - 1, comp);
                return;
            }
        }
        // Gauss nodes resolve a few oscillations of the parameter's trigonometry per
        // interval: a parametric angle (corners, cusps) crowds its points near the
        // axes, and a long straight segment there needs several intervals
        let most = if self.x.chart.is_some_and(|c| c.is_parametric()) {
            PARAMETRIC_SPAN
        } else {
            f64::INFINITY
        };
        if r.u - l.u > most {
            let parts = ((r.u - l.u) / most).ceil();
            let mut prev = l;
            for k in 1..=parts as usize {
                let next = if k == parts as usize {
                    r
                } else {
                    let u = l.u + (r.u - l.u) * k as f64 / parts;
                    self.eval(u, seg, Self::warm(&prev))
                };
                self.integrate_knees(prev, next, seg, splits, grade, knees, comp);
                prev = next;
            }
            return;
        }
        let nodes = Self::nodes_on(l.u, r.u);
        let mut evals = [l; NODES];
        let mut prev = l;
        for (k, &(u, _)) in nodes.iter().enumerate() {
            evals[k] = self.eval(u, seg, Self::warm(&prev));
            prev = evals[k];
        }
        // a vertex of Y closer than a few interval lengths, or a piece curved more
        // sharply, makes the distance a sharp hyperbola here (deep overlaps, a line
        // passing near the other's corner or end, a flat face against a squircle's
        // corner): halve until the Gauss nodes resolve it
        if grade > 0 {
            let chord = super::norm(r.jet.p[0] - l.jet.p[0], r.jet.p[1] - l.jet.p[1]);
            let sharp = evals.iter().chain([&l, &r]).any(|e| e.bend * chord > SHARP);
            if sharp {
                let mid = self.eval(0.5 * (l.u + r.u), seg, Self::warm(&l));
                self.integrate_knees(l, mid, seg, splits, grade - 1, knees, comp);
                self.integrate_knees(mid, r, seg, splits, grade - 1, knees, comp);
                return;
            }
        }
        if splits > 0 {
            let mut last = l;
            for (k, e) in evals.iter().chain(std::iter::once(&r)).enumerate() {
                // nodes were projected from the one before (`jumped`); r was not
                let jumped = if k < NODES {
                    e.jumped
                } else {
                    self.basin_jump(&last, e)
                };
                if e.foot.feature != last.foot.feature || jumped {
                    // the integrand is kinked where the feature changes: split there,
                    // the gap between the two sides by the trapezoid rule (the
                    // integrand is continuous across it: an error of O(gap²))
                    let (a, b) = self.switch(last, *e, seg);
                    self.integrate_knees(l, a, seg, splits - 1, grade, knees, comp);
                    self.push_gap(&a, &b, seg, comp);
                    self.integrate_knees(b, r, seg, splits - 1, grade, knees, comp);
                    return;
                }
                last = *e;
            }
        }
        comp.depth = comp.depth.max(interpolated_peak(&l, &evals, &r));
        for (e, &(_, w)) in evals.iter().zip(&nodes) {
            self.push_node(e, w, seg, comp);
        }
    }

    /// The gap [a, b] left by the bisection around a change of Y's nearest feature, by
    /// the trapezoid rule (the integrand is continuous across it: an error of O(gap²)).
    fn push_gap(&self, a: &Eval, b: &Eval, seg: i64, comp: &mut Component) {
        let half = 0.5 * (b.u - a.u);
        self.push_node(a, half, seg, comp);
        self.push_node(b, half, seg, comp);
    }

    /// One quadrature node at `e` with parameter weight `w` (nothing where g ≤ 0).
    fn push_node(&self, e: &Eval, w: f64, seg: i64, comp: &mut Component) {
        if e.g <= 0.0 || w <= 0.0 {
            return;
        }
        let (xp, yp) = (e.jet.p, e.foot.jet.p);
        let (a_point, b_point) = if self.x_is_a { (xp, yp) } else { (yp, xp) };
        let d = sub(b_point, a_point);
        let len = super::norm(d[0], d[1]);
        if len == 0.0 {
            return;
        }
        comp.nodes.push(Node {
            a_point,
            b_point,
            dir: [d[0] / len, d[1] / len],
            depth: e.g,
            weight: w * dot(e.jet.d1, e.jet.d1).sqrt() * self.weight,
        });
        let (sa, sb) = if self.x_is_a {
            (seg, e.foot.seg)
        } else {
            (e.foot.seg, seg)
        };
        push_seg(&mut comp.segs_a, sa);
        push_seg(&mut comp.segs_b, sb);
    }

    fn root_slope(&self, e: &Eval, comp: &mut Component) {
        let speed = dot(e.jet.d1, e.jet.d1).sqrt();
        if e.dg != 0.0 {
            comp.slope += self.weight * (speed / e.dg.abs()).min(1e6);
        }
    }

    /// The overlap on X's segment `seg`, continuing the last of `comps` when `open`
    /// (the overlap reached the segment's start); leaves `open` for the next segment.
    fn segment(&mut self, seg: i64, comps: &mut Vec<Component>, open: &mut bool) {
        let e0 = self.vertex_eval(seg, seg);
        let e1 = self.vertex_eval(seg + 1, seg);
        let chord = super::norm(e1.jet.p[0] - e0.jet.p[0], e1.jet.p[1] - e0.jet.p[1]);
        self.speed = (chord / (e1.u - e0.u)).max(1e-300);
        self.spans(e0, e1, seg, SPLITS, comps, open);
    }

    /// [`Pass::span`] on [e0, e1], split first where Y's nearest feature changes (at
    /// most `splits` times). There g is the larger of two smooth depths (one arm of a
    /// cusp gives way to the other, a face to its end) and can fall and rise again
    /// across the change: more extrema than one span holds. The bisection's gap
    /// between two sides is integrated by the trapezoid rule, as in `integrate`.
    fn spans(
        &mut self,
        e0: Eval,
        e1: Eval,
        seg: i64,
        splits: u32,
        comps: &mut Vec<Component>,
        open: &mut bool,
    ) {
        if splits == 0 || (e0.foot.feature == e1.foot.feature && !self.basin_jump(&e0, &e1)) {
            self.span(e0, e1, seg, comps, open);
            return;
        }
        let (a, b) = self.switch(e0, e1, seg);
        self.span(e0, a, seg, comps, open);
        if *open && b.g > 0.0 {
            self.push_gap(&a, &b, seg, comps.last_mut().expect("open"));
        }
        *open = *open && b.g > 0.0;
        self.spans(b, e1, seg, splits - 1, comps, open);
    }

    /// The overlap on [e0, e1] of X's segment `seg`, on which Y's nearest feature is one
    /// (or changes without a kink of g), continuing the last of `comps` when `open`.
    fn span(&mut self, e0: Eval, e1: Eval, seg: i64, comps: &mut Vec<Component>, open: &mut bool) {
        // g on a span is taken to have at most one extremum inside (segments are short
        // against every curvature): a maximum where g' falls through 0, a minimum
        // where it rises
        // At a corner or cusp the parametric angle's speed vanishes and so does g': the
        // slope just inside has the sign of g'' there (g ≈ g₀ + ½ g'' Δu²)
        let mean_speed = self.speed;
        let slope = |e: &Eval, lower: bool| {
            if dot(e.jet.d1, e.jet.d1).sqrt() > 1e-9 * mean_speed {
                e.dg
            } else if lower {
                e.ddg
            } else {
                -e.ddg
            }
        };
        let (s0, s1) = (slope(&e0, true), slope(&e1, false));
        // the intervals of the segment where g > 0 (g has at most one extremum inside:
        // a maximum where g' falls through 0, a minimum where it rises)
        let mut parts: [Option<(Eval, Eval)>; 2] = [None, None];
        // a maximum inside where both ends are out: the overlap, if any, is around it
        let top = (s0 > 0.0 && s1 < 0.0 && e0.g <= 0.0 && e1.g <= 0.0)
            .then(|| self.extremum(e0, e1, seg, 1.0));
        let peak = top.map_or(e0.g.max(e1.g), |t| t.g);
        match (e0.g > 0.0, e1.g > 0.0) {
            (true, true) => {
                let low = (s0 < 0.0 && s1 > 0.0).then(|| self.extremum(e0, e1, seg, -1.0));
                match low.filter(|m| m.g <= 0.0) {
                    // a dip below zero: two overlaps
                    Some(m) => {
                        parts = [
                            Some((e0, self.root(m, e0, seg))),
                            Some((self.root(m, e1, seg), e1)),
                        ]
                    }
                    None => parts[0] = Some((e0, e1)),
                }
            }
            (true, false) => parts[0] = Some((e0, self.root(e1, e0, seg))),
            (false, true) => parts[0] = Some((self.root(e0, e1, seg), e1)),
            (false, false) => {
                if let Some(top) = top.filter(|t| t.g > 0.0) {
                    parts[0] = Some((self.root(e0, top, seg), self.root(e1, top, seg)));
                }
            }
        }
        let mut continuing = *open && e0.g > 0.0;
        for (l, r) in parts.into_iter().flatten() {
            if !continuing {
                comps.push(Component::default());
            }
            let comp = comps.last_mut().expect("pushed");
            for end in [&l, &r] {
                // a root of g, not the segment's end: it moves out as the patch deepens
                if end.u != e0.u && end.u != e1.u {
                    self.root_slope(end, comp);
                }
            }
            self.integrate(l, r, seg, SPLITS, GRADE, comp);
            // the extremum that started it, if it was searched
            comp.depth = comp.depth.max(peak.min(self.m));
            // a dip below zero ends this component; the rise starts the next
            continuing = r.g > 0.0;
        }
        *open = e1.g > 0.0;
    }
}

/// Patches of a and b from the segment pairs within reach `hits`, in a's frame `f`.
fn integrate_pair(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    f: &PairFrame,
    hits: &[(u32, u32, f64)],
) -> Vec<Patch> {
    let la = Line::new(a, None);
    let lb = Line::new(b, Some(&f.iso));
    let (da, db) = (is_disk(a), is_disk(b));
    let mut comps: Vec<Component> = Vec::new();
    for x_is_a in [true, false] {
        let (x, y, x_disk, y_disk) = if x_is_a {
            (&la, &lb, da, db)
        } else {
            (&lb, &la, db, da)
        };
        if x_disk {
            continue;
        }
        // (X segment, Y segment, distance²) by X segment, then distance
        let mut list: Vec<(i64, i64, f64)> = hits
            .iter()
            .map(|&(i, j, d2)| {
                if x_is_a {
                    (i as i64, j as i64, d2)
                } else {
                    (j as i64, i as i64, d2)
                }
            })
            .collect();
        list.sort_unstable_by(|p, q| p.0.cmp(&q.0).then(p.2.total_cmp(&q.2)).then(p.1.cmp(&q.1)));
        let mut pass = Pass {
            x,
            y,
            m: f.margin,
            weight: if y_disk { 1.0 } else { 0.5 },
            x_is_a,
            cands: Vec::new(),
            bent: false,
            cache: Vec::new(),
            speed: 1.0,
        };
        let mut open = false;
        let mut last: Option<i64> = None;
        let mut k = 0;
        // the pieces of the current segment's candidates (one buffer for all)
        let mut seen: Vec<u32> = Vec::new();
        while k < list.len() {
            let seg = list[k].0;
            let mut end = k;
            pass.cands.clear();
            pass.bent = false;
            seen.clear();
            while end < list.len() && list[end].0 == seg {
                let c = list[end].1;
                let id = y.piece_id(y.piece(c));
                // hits come nearest first: a neighbour on Y listed before is nearer
                let nearer_neighbour = list[k..end]
                    .iter()
                    .any(|h| y.seg_gap(h.1, c) == 1 && y.piece_id(y.piece(h.1)) == id);
                if !nearer_neighbour {
                    pass.bent |= seen.contains(&id);
                    seen.push(id);
                    pass.cands.push(c);
                }
                end += 1;
            }
            if last != Some(seg - 1) {
                open = false;
            }
            pass.segment(seg, &mut comps, &mut open);
            last = Some(seg);
            k = end;
        }
    }
    comps.retain(|c| !c.nodes.is_empty());
    if comps.is_empty() {
        return Vec::new();
    }
    let groups = merge(&comps, &la, &lb);
    let ell = a.bounding_radius().min(b.bounding_radius());
    let o_b = [f.iso.translation.x, f.iso.translation.y];
    let (s, c) = pa.angle.sin_cos();
    let rot = |v: [f64; 2]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
    let lab = |v: [f64; 2]| {
        let q = rot(v);
        [pa.x + q[0], pa.y + q[1]]
    };
    groups
        .iter()
        .filter_map(|g| assemble(&comps, g, a.radius(), o_b, ell))
        .map(|p| Patch {
            point: lab(p.point),
            normal: rot(p.normal),
            force: rot(p.force),
            bar_points: p.bar_points.map(lab),
            bar_normals: p.bar_normals.map(rot),
            ..p
        })
        .collect()
}

/// Groups of components that touch the same segments of both lines (to within one).
fn merge(comps: &[Component], la: &Line, lb: &Line) -> Vec<Vec<usize>> {
    let near = |line: &Line, s: &[i64], t: &[i64]| {
        let n = line.nseg;
        s.iter().any(|&x| {
            t.iter().any(|&y| {
                let d = if line.closed {
                    (x - y).rem_euclid(n).min((y - x).rem_euclid(n))
                } else {
                    (x - y).abs()
                };
                d <= 1
            })
        })
    };
    let mut parent: Vec<usize> = (0..comps.len()).collect();
    fn root(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for i in 0..comps.len() {
        for j in i + 1..comps.len() {
            if near(la, &comps[i].segs_a, &comps[j].segs_a)
                && near(lb, &comps[i].segs_b, &comps[j].segs_b)
            {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                if ri != rj {
                    parent[ri.max(rj)] = ri.min(rj);
                }
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut index = vec![usize::MAX; comps.len()];
    for i in 0..comps.len() {
        let r = root(&mut parent, i);
        if index[r] == usize::MAX {
            index[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[index[r]].push(i);
    }
    groups
}

/// The patch of a group of components, in a's frame (b's origin at `o_b`; `ell` the
/// length that an extended patch's spread is measured against).
fn assemble(
    comps: &[Component],
    group: &[usize],
    ra: f64,
    o_b: [f64; 2],
    ell: f64,
) -> Option<Patch> {
    let mut force = [0.0; 2];
    let (mut ta, mut tb, mut energy, mut length) = (0.0, 0.0, 0.0, 0.0);
    let mut tensor = [0.0; 3];
    let (mut fsum, mut cx, mut cy) = (0.0, 0.0, 0.0);
    let (mut depth, mut slope) = (0.0f64, 0.0);
    let mut points: Vec<([f64; 2], [f64; 2], f64)> = Vec::new();
    for &k in group {
        let c = &comps[k];
        depth = depth.max(c.depth);
        slope += c.slope;
        for nd in &c.nodes {
            let f = FOUNDATION * nd.weight * nd.depth;
            let fb = [f * nd.dir[0], f * nd.dir[1]];
            force[0] += fb[0];
            force[1] += fb[1];
            // the force on b acts at b's point, −fb on a at a's: one line of action
            tb += cross(sub(nd.b_point, o_b), fb);
            ta -= cross(nd.a_point, fb);
            energy += 0.5 * f * nd.depth;
            length += nd.weight;
            let w = FOUNDATION * nd.weight;
            tensor[0] += w * nd.dir[0] * nd.dir[0];
            tensor[1] += w * nd.dir[0] * nd.dir[1];
            tensor[2] += w * nd.dir[1] * nd.dir[1];
            let at = ra - 0.5 * nd.depth;
            let p = [
                nd.a_point[0] + nd.dir[0] * at,
                nd.a_point[1] + nd.dir[1] * at,
            ];
            fsum += f;
            cx += f * p[0];
            cy += f * p[1];
            points.push((p, nd.dir, f));
        }
    }
    if fsum <= 0.0 || fsum.is_nan() {
        return None;
    }
    let point = [cx / fsum, cy / fsum];
    let fl = super::norm(force[0], force[1]);
    let normal = if fl > 1e-12 * fsum {
        [force[0] / fl, force[1] / fl]
    } else {
        // no net force (a ring nested all round): the strongest node's direction
        points
            .iter()
            .max_by(|x, y| x.2.total_cmp(&y.2))
            .expect("fsum > 0")
            .1
    };
    let stiffness = normal[0] * normal[0] * tensor[0]
        + 2.0 * normal[0] * normal[1] * tensor[1]
        + normal[1] * normal[1] * tensor[2];
    let (bars, bar_points, bar_normals) = bars_of(&points, point, normal, fsum, ell);
    Some(Patch {
        point,
        normal,
        depth,
        force,
        torque: [ta, tb],
        energy,
        stiffness,
        stiffness_slope: slope * FOUNDATION,
        length,
        bars,
        bar_points,
        bar_normals,
    })
}

/// The bars a patch counts as: one at its centre of pressure, or, where its force is
/// spread along the contact by more than [`EXTENDED`] × `ell`, two, at the centres of
/// pressure of its two halves with their mean normals (a face pressed on a face resists
/// rotation; nested arcs resist translation along the arc).
#[allow(clippy::type_complexity)]
fn bars_of(
    points: &[([f64; 2], [f64; 2], f64)],
    centre: [f64; 2],
    normal: [f64; 2],
    fsum: f64,
    ell: f64,
) -> (u8, [[f64; 2]; 2], [[f64; 2]; 2]) {
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (p, _, f) in points {
        let d = sub(*p, centre);
        sxx += f * d[0] * d[0];
        sxy += f * d[0] * d[1];
        syy += f * d[1] * d[1];
    }
    let (sxx, sxy, syy) = (sxx / fsum, sxy / fsum, syy / fsum);
    let lam = 0.5 * (sxx + syy) + (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    let one = (1, [centre; 2], [normal; 2]);
    if 2.0 * lam.max(0.0).sqrt() <= EXTENDED * ell {
        return one;
    }
    let v = if sxx >= syy {
        [lam - syy, sxy]
    } else {
        [sxy, lam - sxx]
    };
    let l = super::norm(v[0], v[1]);
    if l <= 0.0 || l.is_nan() {
        return one;
    }
    let axis = [v[0] / l, v[1] / l];
    let mut acc = [([0.0; 2], [0.0; 2], 0.0); 2];
    for (p, n, f) in points {
        let k = (dot(sub(*p, centre), axis) >= 0.0) as usize;
        acc[k].0 = [acc[k].0[0] + f * p[0], acc[k].0[1] + f * p[1]];
        acc[k].1 = [acc[k].1[0] + f * n[0], acc[k].1[1] + f * n[1]];
        acc[k].2 += f;
    }
    if !(acc[0].2 > 0.0 && acc[1].2 > 0.0) {
        return one;
    }
    let mut pts = [centre; 2];
    let mut nrm = [normal; 2];
    for k in 0..2 {
        let (p, n, w) = acc[k];
        pts[k] = [p[0] / w, p[1] / w];
        let l = super::norm(n[0], n[1]).max(1e-300);
        nrm[k] = [n[0] / l, n[1] / l];
    }
    (2, pts, nrm)
}
