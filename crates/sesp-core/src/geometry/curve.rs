//! The smooth centre line behind a sampled SeSP, and the exact closest points of two
//! placed centre lines near a polyline estimate.
//!
//! The polyline is what the searches walk, but its chords meet at kinks: on the concave
//! side of a thick polyline each kink is a V-groove of angle ≈ √(8 ε / R) (ε the chord
//! tolerance), and a tip resting in one feels a tangential force of that fraction of the
//! contact force pointing into the groove from both sides. No state is then at rest to
//! better than that fraction, and relaxations stall (measured: residual force 3–6 % of
//! the mean contact force at ε = 1e-4 … 1e-3). Contacts are therefore placed on the
//! true curve: starting from the closest polyline pair, a bounded Newton iteration finds
//! the local minimum of the distance between the two curves. Its depth is a smooth
//! function of the poses and its normal is the exact gradient, so the Hertz forces are
//! conservative and independent of the sampling tolerance.

use super::superellipse::Superellipse;
use std::f64::consts::TAU;

/// The exact centre line of a SeSP, parametrised by the polar angle φ, or by the paper's
/// parametric angle θ where the curve has corners or cusps (n, m ≤ 1: there
/// x = A sgn(cos θ)|cos θ|^(2/n) has exponents ≥ 2 and finite derivatives, while r(φ)
/// has r′ ∝ |φ|^(n−1), infinite at a cusp), or, on the diamond n = m = 1, by a
/// parameter that runs linearly along each face (no trigonometry: sin/cos and atan2
/// were a quarter of an n = 1 packing's step, perf), with the parameter of every
/// polyline vertex (increasing; unwrapped past 2π for closed rings). All three are the
/// same on the axes, so the axis points sit at multiples of π/2 in every chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Chart {
    curve: Superellipse,
    /// Whether the parameter is the parametric angle θ (else the polar angle φ, or the
    /// diamond's face parameter where `straight`).
    parametric: bool,
    polar: Vec<f64>,
    closed: bool,
    /// The curve is the unit circle (n = m = 2, A = 1): r = 1 exactly, no powers.
    circle: bool,
    /// The curve is straight between its corners (n = m = 1: |x|/A + |y| = 1), charted
    /// by [`face_param`].
    straight: bool,
    /// Largest distance of the curve from its polyline (the sampling tolerance).
    pub chord_error: f64,
    /// Vertices at a corner or cusp of the curve ([`Chart::kink`]), increasing.
    kinks: Vec<usize>,
}

/// A point of a centre line with its first and second derivative in the parameter.
#[derive(Debug, Clone, Copy)]
pub struct Jet {
    /// The point.
    pub p: [f64; 2],
    /// d p / d parameter.
    pub d1: [f64; 2],
    /// d² p / d parameter².
    pub d2: [f64; 2],
}

/// The polar angle of a point, or its parametric angle θ (cos θ = sgn(x)|x/A|^(n/2),
/// sin θ = sgn(y)|y|^(m/2)), or the diamond's face parameter ([`face_param`]), in
/// (−π, π].
fn angle_of(curve: &Superellipse, parametric: bool, v: [f64; 2]) -> f64 {
    if is_diamond(curve) {
        return face_param(curve.aspect, v);
    }
    let (cy, cx) = if parametric {
        (
            v[1].signum() * super::superellipse::pow(v[1].abs(), 0.5 * curve.m),
            v[0].signum() * super::superellipse::pow((v[0] / curve.aspect).abs(), 0.5 * curve.n),
        )
    } else {
        (v[1], v[0])
    };
    cy.atan2(cx)
}

/// Whether the curve is the diamond |x|/A + |y| = 1 (n = m = 1): straight between its
/// corners, charted by [`face_param`].
fn is_diamond(curve: &Superellipse) -> bool {
    curve.n == 1.0 && curve.m == 1.0
}

/// The diamond's corner on the axis at quarter turn `q` (any integer; period 4).
fn diamond_corner(aspect: f64, q: i64) -> [f64; 2] {
    match q.rem_euclid(4) {
        0 => [aspect, 0.0],
        1 => [0.0, 1.0],
        2 => [-aspect, 0.0],
        _ => [0.0, -1.0],
    }
}

/// The diamond's chart parameter of a point of it, in (−π, π]: the face of quarter q
/// (corners at t = qπ/2 and (q + 1)π/2) plus the fraction u along it, t = (q + u)π/2.
fn face_param(aspect: f64, v: [f64; 2]) -> f64 {
    let (x, y) = (v[0] / aspect, v[1]);
    let (q, u) = if y >= 0.0 && x > 0.0 {
        (0.0, y)
    } else if y > 0.0 {
        (1.0, -x)
    } else if x < 0.0 {
        (2.0, -y)
    } else {
        (3.0, x)
    };
    let t = (q + u.clamp(0.0, 1.0)) * std::f64::consts::FRAC_PI_2;
    if t > std::f64::consts::PI {
        t - TAU
    } else {
        t
    }
}

impl Chart {
    /// The chart of `vertices` sampled from `curve` (vertices ordered by polar angle).
    pub fn new(curve: Superellipse, vertices: &[[f64; 2]], closed: bool, tol: f64) -> Self {
        let parametric = curve.n <= 1.0 && curve.m <= 1.0 && !is_diamond(&curve);
        let mut polar: Vec<f64> = Vec::with_capacity(vertices.len());
        for v in vertices {
            let mut a = angle_of(&curve, parametric, *v);
            if let Some(&prev) = polar.last() {
                while a < prev - 1e-12 {
                    a += TAU;
                }
            } else if a < 0.0 {
                a += TAU;
            }
            polar.push(a);
        }
        let mut chart = Chart {
            circle: curve.n == 2.0 && curve.m == 2.0 && curve.aspect == 1.0,
            straight: is_diamond(&curve),
            curve,
            parametric,
            polar,
            closed,
            chord_error: tol,
            kinks: Vec::new(),
        };
        chart.kinks = (0..chart.polar.len())
            .filter(|&k| chart.kink(k as i64).is_some())
            .collect();
        chart
    }

    /// The vertices at corners or cusps of the curve, increasing.
    #[inline]
    pub fn kinks(&self) -> &[usize] {
        &self.kinks
    }

    /// Polar angle of vertex `k`; for closed rings any integer k (periodic, unwrapped).
    #[inline]
    pub fn vertex_param(&self, k: i64) -> f64 {
        let n = self.polar.len() as i64;
        if self.closed {
            let (q, r) = (k.div_euclid(n), k.rem_euclid(n));
            self.polar[r as usize] + TAU * q as f64
        } else {
            self.polar[k.clamp(0, n - 1) as usize]
        }
    }

    /// Parameter window covering segments `i − reach … i + reach`, and whether each end
    /// is the curve's true end (an open arc's tip) rather than a cut of the window.
    pub fn window(&self, i: usize, reach: i64) -> (f64, f64, bool, bool) {
        let n = self.polar.len() as i64;
        let (lo, hi) = (i as i64 - reach, i as i64 + 1 + reach);
        if self.closed {
            (self.vertex_param(lo), self.vertex_param(hi), false, false)
        } else {
            (
                self.vertex_param(lo),
                self.vertex_param(hi),
                lo <= 0,
                hi >= n - 1,
            )
        }
    }

    /// Vertex `k`'s corner or cusp exponent, if it has one: at the axis points the curve
    /// |x/A|ⁿ + |y|ᵐ = 1 is kinked where the exponent of the vanishing coordinate is at
    /// most 1 (m at φ = 0, π; n at φ = ±π/2): a corner for 1, a cusp below. Every axis
    /// point inside the sector is a vertex (the sampling is quadrant by quadrant).
    pub fn kink(&self, k: i64) -> Option<f64> {
        let phi = self.vertex_param(k);
        let quarter = phi / std::f64::consts::FRAC_PI_2;
        let q = quarter.round();
        if (quarter - q).abs() > 1e-12 {
            return None;
        }
        let e = if (q as i64).rem_euclid(2) == 0 {
            self.curve.m
        } else {
            self.curve.n
        };
        (e <= 1.0).then_some(e)
    }

    /// Vertices of the sampled centre line.
    pub fn vertex_count(&self) -> usize {
        self.polar.len()
    }

    /// Whether the centre line is a closed loop.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Parameter of the point at fraction `u` along segment `i`.
    pub fn segment_param(&self, i: usize, u: f64) -> f64 {
        let (a, b) = (self.vertex_param(i as i64), self.vertex_param(i as i64 + 1));
        a + u * (b - a)
    }

    /// Polar radius and its first two derivatives at φ, given (sin φ, cos φ).
    fn radius(&self, phi: f64, (s, co): (f64, f64)) -> (f64, f64, f64) {
        let c = &self.curve;
        let r = c.radius_cs(co.abs(), s.abs());
        if c.m == c.n {
            // With u = |cos φ|/A, v = |sin φ| and S = Σ_w (r w)^(n−1) w' (w = u, v):
            // r' = −r² S and r'' = −2 r r' S − r² S', using w'' = −w. Written in r w ≤ 1
            // so nothing overflows for large n.
            let n = c.n;
            let (u, v) = (co.abs() / c.aspect, s.abs());
            let (du, dv) = (-co.signum() * s / c.aspect, s.signum() * co);
            let mut sum = 0.0;
            let mut parts = [(0.0, 0.0, 0.0, 0.0); 2];
            for (k, (w, dw)) in [(u, du), (v, dv)].into_iter().enumerate() {
                let rw = r * w;
                let p1 = if dw == 0.0 && rw == 0.0 {
                    0.0
                } else {
                    super::superellipse::pow(rw, n - 1.0)
                };
                sum += p1 * dw;
                parts[k] = (w, dw, rw, p1);
            }
            let r1 = -r * r * sum;
            let mut dsum = 0.0;
            for (w, dw, rw, p1) in parts {
                let p2 = if rw > 0.0 { p1 / rw } else { 0.0 };
                dsum += (n - 1.0) * p2 * (r1 * w + r * dw) * dw - p1 * w;
            }
            (r, r1, -2.0 * r * r1 * sum - r * r * dsum)
        } else {
            let r_of = |phi: f64| {
                let (s, co) = phi.sin_cos();
                c.radius_cs(co.abs(), s.abs())
            };
            let h = 1e-5;
            let (rp, rm) = (r_of(phi + h), r_of(phi - h));
            (r, (rp - rm) / (2.0 * h), (rp - 2.0 * r + rm) / (h * h))
        }
    }

    /// The curve point at polar angle φ.
    #[inline]
    pub fn point(&self, phi: f64) -> [f64; 2] {
        if self.straight {
            return self.face_jet(phi).p;
        }
        if self.parametric {
            return self.parametric_jet(phi).p;
        }
        let (s, co) = phi.sin_cos();
        if self.circle {
            return [co, s];
        }
        let r = self.curve.radius_cs(co.abs(), s.abs());
        [r * co, r * s]
    }

    /// The curve point at polar angle φ with its derivatives. The unit circle (the
    /// semicircles of the paper's reference scene) takes no powers: radius_cs and the
    /// derivative sums were ~15 % of a semicircle packing's step (perf).
    #[inline]
    pub fn jet(&self, phi: f64) -> Jet {
        if self.straight {
            return self.face_jet(phi);
        }
        if self.parametric {
            return self.parametric_jet(phi);
        }
        let (s, c) = phi.sin_cos();
        if self.circle {
            return Jet {
                p: [c, s],
                d1: [-s, c],
                d2: [-c, -s],
            };
        }
        let (r, r1, r2) = self.radius(phi, (s, c));
        Jet {
            p: [r * c, r * s],
            d1: [r1 * c - r * s, r1 * s + r * c],
            d2: [(r2 - r) * c - 2.0 * r1 * s, (r2 - r) * s + 2.0 * r1 * c],
        }
    }
}

impl Chart {
    /// Whether the curve is the unit circle (its nearest point to any point is radial).
    #[inline]
    pub fn is_circle(&self) -> bool {
        self.circle
    }

    /// Whether the curve is straight between its corners (n = m = 1), so that the nearest
    /// point of a piece is that of the chord between the piece's ends.
    #[inline]
    pub fn is_straight(&self) -> bool {
        self.straight
    }

    /// The parameter of a point of the curve, in (−π, π] (the inverse of the chart's
    /// map).
    pub fn parameter_of(&self, v: [f64; 2]) -> f64 {
        angle_of(&self.curve, self.parametric, v)
    }

    /// Whether the parameter is the parametric angle θ rather than the polar angle.
    #[inline]
    pub fn is_parametric(&self) -> bool {
        self.parametric
    }

    /// The diamond's point at parameter t ([`face_param`]) with its t-derivatives: linear
    /// along the face of quarter ⌊t / (π/2)⌋ (the face after a corner at the corner).
    fn face_jet(&self, t: f64) -> Jet {
        let quarter = t / std::f64::consts::FRAC_PI_2;
        let q = quarter.floor();
        let u = quarter - q;
        let a = self.curve.aspect;
        let (c0, c1) = (diamond_corner(a, q as i64), diamond_corner(a, q as i64 + 1));
        let d = [c1[0] - c0[0], c1[1] - c0[1]];
        let speed = 1.0 / std::f64::consts::FRAC_PI_2;
        Jet {
            p: [c0[0] + u * d[0], c0[1] + u * d[1]],
            d1: [d[0] * speed, d[1] * speed],
            d2: [0.0, 0.0],
        }
    }

    /// The point of the paper's parametric form at θ with its θ-derivatives: with
    /// p = 2/n ≥ 2, d/dθ sgn(c)|c|^p = −p |c|^(p−1) sin θ and
    /// d²/dθ² = p sgn(c) ((p − 1)|c|^(p−2) sin²θ − |c|^p) (c = cos θ; likewise for y).
    fn parametric_jet(&self, theta: f64) -> Jet {
        let (s, c) = theta.sin_cos();
        let (p, q, a) = (2.0 / self.curve.n, 2.0 / self.curve.m, self.curve.aspect);
        // one power per coordinate (e − 2 ≥ 0; the paper's n = 1 and 0.5 take none):
        // pow was 30 % of a diamond pair's contact law (perf)
        let part = |w: f64, e: f64| {
            let aw = w.abs();
            let w2 = super::superellipse::pow(aw, e - 2.0);
            let w1 = w2 * aw;
            let w0 = w1 * aw;
            (w.signum() * w0, e * w1, e * w.signum(), w0, w2)
        };
        let (x0, x1, sx, ax, x2) = part(c, p);
        let (y0, y1, sy, ay, y2) = part(s, q);
        Jet {
            p: [a * x0, y0],
            d1: [-a * x1 * s, y1 * c],
            d2: [
                a * sx * ((p - 1.0) * x2 * s * s - ax),
                sy * ((q - 1.0) * y2 * c * c - ay),
            ],
        }
    }
}

/// One side of a closest-point problem, in a common frame.
pub enum Side<'a> {
    /// A smooth curve, placed by a rotation (cos, sin) and a translation.
    Curve {
        /// The chart.
        chart: &'a Chart,
        /// Rotation as (cos, sin).
        rot: [f64; 2],
        /// Translation.
        shift: [f64; 2],
        /// Parameter window (lo, hi) and whether each bound is a true end.
        window: (f64, f64, bool, bool),
    },
    /// A straight segment p0 → p1 (already placed), parameter u ∈ [0, 1].
    Segment([f64; 2], [f64; 2]),
}

impl Side<'_> {
    /// Whether the side has no kinks: n, m > 1 (n = 1 has corners, n < 1 cusps).
    fn smooth(&self) -> bool {
        match self {
            Side::Curve { chart, .. } => chart.curve.n > 1.0 && chart.curve.m > 1.0,
            Side::Segment(..) => true,
        }
    }

    fn eval(&self, t: f64) -> Jet {
        match self {
            Side::Curve {
                chart, rot, shift, ..
            } => {
                let j = chart.jet(t);
                let r =
                    |v: [f64; 2]| [rot[0] * v[0] - rot[1] * v[1], rot[1] * v[0] + rot[0] * v[1]];
                let p = r(j.p);
                Jet {
                    p: [p[0] + shift[0], p[1] + shift[1]],
                    d1: r(j.d1),
                    d2: r(j.d2),
                }
            }
            Side::Segment(p0, p1) => Jet {
                p: [p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])],
                d1: [p1[0] - p0[0], p1[1] - p0[1]],
                d2: [0.0, 0.0],
            },
        }
    }

    fn point(&self, t: f64) -> [f64; 2] {
        match self {
            Side::Curve {
                chart, rot, shift, ..
            } => {
                let p = chart.point(t);
                [
                    rot[0] * p[0] - rot[1] * p[1] + shift[0],
                    rot[1] * p[0] + rot[0] * p[1] + shift[1],
                ]
            }
            Side::Segment(p0, p1) => [p0[0] + t * (p1[0] - p0[0]), p0[1] + t * (p1[1] - p0[1])],
        }
    }

    fn bounds(&self) -> (f64, f64) {
        match self {
            Side::Curve { window, .. } => (window.0, window.1),
            Side::Segment(p0, p1) if p0 == p1 => (0.0, 0.0),
            Side::Segment(..) => (0.0, 1.0),
        }
    }

    /// Whether parameter t sits on a bound that is only a cut of the search window.
    fn at_cut(&self, t: f64) -> bool {
        match self {
            Side::Curve { window, .. } => {
                (t <= window.0 && !window.2) || (t >= window.1 && !window.3)
            }
            Side::Segment(..) => false,
        }
    }
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// How a closest-point search ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Closest {
    /// A local minimum: the two closest points.
    Found([f64; 2], [f64; 2]),
    /// Converged on a cut of a search window: the minimum lies beyond it.
    AtCut,
    /// No convergence (a kink of the curve, rounding), or a non-finite point.
    Failed,
}

/// Local minimum of |A(s) − B(t)| from (s0, t0) within the sides' bounds: a projected
/// Newton iteration with backtracking. Returns the two closest points, or `None` when
/// it did not converge or stopped on a cut of a search window (the caller then keeps
/// the polyline estimate).
pub fn closest_points(a: &Side, b: &Side, s0: f64, t0: f64) -> Option<([f64; 2], [f64; 2])> {
    match closest_search(a, b, s0, t0) {
        Closest::Found(pa, pb) => Some((pa, pb)),
        _ => None,
    }
}

/// [`closest_points`], saying why it found no minimum.
pub fn closest_search(a: &Side, b: &Side, s0: f64, t0: f64) -> Closest {
    search(a, b, s0, t0, false)
}

/// [`closest_search`] that also checks the point it stops at: the line between the two
/// points must be normal to each curve (to 1e-6 rad) unless that curve is pinned at its
/// true end with the gradient pointing out ([`Closest::Failed`] otherwise). On nearly
/// flat stretches (the zero-curvature points of n > 2) the backtracking can run out of
/// representable decrease away from the minimum and stop there; a search whose start
/// is only a candidate (a further depth peak of a contact group) must not report that.
pub fn closest_stationary(a: &Side, b: &Side, s0: f64, t0: f64) -> Closest {
    search(a, b, s0, t0, true)
}

fn search(a: &Side, b: &Side, s0: f64, t0: f64, strict: bool) -> Closest {
    let (lo, hi) = {
        let (a0, a1) = a.bounds();
        let (b0, b1) = b.bounds();
        ([a0, b0], [a1, b1])
    };
    let mut x = [s0.clamp(lo[0], hi[0]), t0.clamp(lo[1], hi[1])];
    let obj = |x: &[f64; 2]| {
        let (pa, pb) = (a.point(x[0]), b.point(x[1]));
        let d = [pa[0] - pb[0], pa[1] - pb[1]];
        0.5 * dot(d, d)
    };
    let scale = [(hi[0] - lo[0]).max(1e-300), (hi[1] - lo[1]).max(1e-300)];
    let mut converged = false;
    // The jets at x when already evaluated (a full step's trial): the points the
    // objective takes are the jets' own, bit for bit, so a trial's jets serve the next
    // iteration and one evaluation per side per iteration is the common case.
    let mut at_x: Option<(Jet, Jet)> = None;
    // (motion, largest parameter step over its window) of the last step
    let mut last = (0.0f64, 0.0f64);
    let smooth = a.smooth() && b.smooth();
    for _ in 0..80 {
        let (ja, jb) = at_x.take().unwrap_or_else(|| (a.eval(x[0]), b.eval(x[1])));
        let r = [ja.p[0] - jb.p[0], ja.p[1] - jb.p[1]];
        let g = [dot(r, ja.d1), -dot(r, jb.d1)];
        let h = [
            [dot(ja.d1, ja.d1) + dot(r, ja.d2), -dot(ja.d1, jb.d1)],
            [-dot(ja.d1, jb.d1), dot(jb.d1, jb.d1) - dot(r, jb.d2)],
        ];
        // free variables: not pinned at a bound by a gradient pushing outwards
        let free = [0, 1].map(|k| {
            hi[k] > lo[k] && !((x[k] <= lo[k] && g[k] > 0.0) || (x[k] >= hi[k] && g[k] < 0.0))
        });
        let mut dx = [0.0; 2];
        match (free[0], free[1]) {
            (true, true) => {
                let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
                if h[0][0] > 0.0 && det > 1e-14 * h[0][0] * h[1][1].abs().max(1e-300) {
                    dx = [
                        -(h[1][1] * g[0] - h[0][1] * g[1]) / det,
                        -(h[0][0] * g[1] - h[1][0] * g[0]) / det,
                    ];
                } else {
                    for k in 0..2 {
                        dx[k] = -g[k] / h[k][k].abs().max(1e-12);
                    }
                }
            }
            (true, false) | (false, true) => {
                let k = if free[0] { 0 } else { 1 };
                dx[k] = -g[k]
                    / if h[k][k] > 0.0 {
                        h[k][k]
                    } else {
                        h[k][k].abs().max(1e-12)
                    };
            }
            (false, false) => {
                at_x = Some((ja, jb));
                converged = true;
                break;
            }
        }
        // at most a quarter window per step
        for k in 0..2 {
            dx[k] = dx[k].clamp(-0.25 * scale[k], 0.25 * scale[k]);
        }
        // How far the step moves the closest points. Below 1e-7 the objective cannot
        // tell better from worse (its change is under its rounding), but Newton is then
        // in its quadratic regime: take the steps unguarded until they vanish.
        let speed = [dot(ja.d1, ja.d1).sqrt(), dot(jb.d1, jb.d1).sqrt()];
        let motion = (0..2).map(|k| (dx[k] * speed[k]).abs()).fold(0.0, f64::max);
        let rel = (0..2).map(|k| (dx[k] / scale[k]).abs()).fold(0.0, f64::max);
        if motion < 1e-7 {
            if motion < 1e-14 {
                // a step below rounding: x is the answer, and its jets are at hand
                at_x = Some((ja, jb));
                converged = true;
                break;
            }
            x = [0, 1].map(|k| (x[k] + dx[k]).clamp(lo[k], hi[k]));
            // Quadratic convergence seen on smooth curves (this step ≤ 10 × the last
            // one squared, in the points and in the parameters): the next would move
            // the points by ≤ 10 × motion² < 1e-13. Not at kinks: at an n < 1 cusp the
            // steps shrink like this on the way to a point that is no minimum, and the
            // steps after them leave it (a stop there duplicated a contact).
            if smooth && motion < 10.0 * last.0 * last.0 && rel < 10.0 * last.1 * last.1 {
                converged = true;
                break;
            }
            last = (motion, rel);
            continue;
        }
        last = (motion, rel);
        // the objective at x from the jets already evaluated (the bits obj(&x) gives)
        let f0 = 0.5 * dot(r, r);
        let mut step = 1.0;
        let mut next = x;
        let mut moved = false;
        for tries in 0..40 {
            next = [0, 1].map(|k| (x[k] + step * dx[k]).clamp(lo[k], hi[k]));
            let f1 = if tries == 0 {
                // the full step usually holds: evaluate its jets, not just its points
                let jets = (a.eval(next[0]), b.eval(next[1]));
                let d = [jets.0.p[0] - jets.1.p[0], jets.0.p[1] - jets.1.p[1]];
                at_x = Some(jets);
                0.5 * dot(d, d)
            } else {
                at_x = None;
                obj(&next)
            };
            if f1 <= f0 {
                moved = true;
                break;
            }
            step *= 0.5;
        }
        let change = (0..2)
            .map(|k| (next[k] - x[k]).abs() / scale[k])
            .fold(0.0, f64::max);
        if !moved || change < 1e-15 {
            at_x = None; // evaluated at `next`, which is not taken
            converged = true;
            break;
        }
        x = next;
        if change < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Closest::Failed;
    }
    if a.at_cut(x[0]) || b.at_cut(x[1]) {
        return Closest::AtCut;
    }
    if strict {
        let (ja, jb) = (a.eval(x[0]), b.eval(x[1]));
        let r = [ja.p[0] - jb.p[0], ja.p[1] - jb.p[1]];
        let g = [dot(r, ja.d1), -dot(r, jb.d1)];
        let len = dot(r, r).sqrt();
        let ok = [(0, &ja), (1, &jb)].into_iter().all(|(k, j)| {
            let side = if k == 0 { a } else { b };
            let out = (x[k] <= lo[k] && g[k] > 0.0) || (x[k] >= hi[k] && g[k] < 0.0);
            g[k].abs() <= 1e-6 * len * dot(j.d1, j.d1).sqrt() || (out && !side.at_cut(x[k]))
        });
        if !ok {
            return Closest::Failed;
        }
    }
    let (pa, pb) = match at_x {
        Some((ja, jb)) => (ja.p, jb.p),
        None => (a.point(x[0]), b.point(x[1])),
    };
    if pa.iter().chain(&pb).all(|v| v.is_finite()) {
        Closest::Found(pa, pb)
    } else {
        Closest::Failed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn circle() -> Chart {
        let c = Superellipse {
            n: 2.0,
            m: 2.0,
            aspect: 1.0,
        };
        let v: Vec<[f64; 2]> = (0..64)
            .map(|k| {
                let a = TAU * k as f64 / 64.0;
                [a.cos(), a.sin()]
            })
            .collect();
        Chart::new(c, &v, true, 1e-3)
    }

    #[test]
    fn jet_of_a_circle() {
        let ch = circle();
        for phi in [0.1, 1.0, 2.5, 4.0] {
            let j = ch.jet(phi);
            assert!((j.p[0] - phi.cos()).abs() < 1e-14);
            assert!((j.d1[0] + phi.sin()).abs() < 1e-9 && (j.d1[1] - phi.cos()).abs() < 1e-9);
            assert!((j.d2[0] + phi.cos()).abs() < 1e-6 && (j.d2[1] + phi.sin()).abs() < 1e-6);
        }
    }

    #[test]
    fn jet_derivatives_match_finite_differences() {
        for (n, m, a) in [
            (4.0, 4.0, 1.0),
            (8.0, 8.0, 1.0),
            (4.0, 3.0, 2.0),
            (1.5, 1.5, 1.0),
        ] {
            let ch = Chart::new(Superellipse { n, m, aspect: a }, &[[1.0, 0.0]], false, 1e-3);
            for phi in [0.3, 1.1, 2.0, 3.7, 5.5] {
                let h = 1e-6;
                let (p, q) = (ch.jet(phi + h).p, ch.jet(phi - h).p);
                let j = ch.jet(phi);
                let (p1, q1) = (ch.jet(phi + h).d1, ch.jet(phi - h).d1);
                for d in 0..2 {
                    let fd = (p[d] - q[d]) / (2.0 * h);
                    assert!(
                        (fd - j.d1[d]).abs() < 1e-6 * (1.0 + fd.abs()),
                        "n={n} {phi}"
                    );
                    let fd2 = (p1[d] - q1[d]) / (2.0 * h);
                    assert!(
                        (fd2 - j.d2[d]).abs() < 1e-4 * (1.0 + fd2.abs()),
                        "n={n} {phi}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_diamond_is_charted_linearly_along_each_face() {
        // |x|/A + |y| = 1: corners on the axes at multiples of π/2, points in between
        // moving at constant speed, and the inverse map returning each point's parameter
        let curve = Superellipse {
            n: 1.0,
            m: 1.0,
            aspect: 1.5,
        };
        let ch = Chart::new(curve, &[[1.5, 0.0]], false, 1e-3);
        assert!(ch.is_straight() && !ch.is_parametric());
        for q in -4..8 {
            let t = q as f64 * std::f64::consts::FRAC_PI_2;
            let expected = diamond_corner(1.5, q);
            let p = ch.point(t);
            assert!((p[0] - expected[0]).abs() < 1e-15 && (p[1] - expected[1]).abs() < 1e-15);
        }
        for t in [-3.0, -2.0, -0.7, 0.1, 1.0, 2.5, 3.1] {
            let j = ch.jet(t);
            assert!(
                (j.p[0].abs() / 1.5 + j.p[1].abs() - 1.0).abs() < 1e-15,
                "on the curve"
            );
            assert!((ch.parameter_of(j.p) - t).abs() < 1e-14, "inverse at {t}");
            let h = 1e-6;
            let (p, m) = (ch.point(t + h), ch.point(t - h));
            for d in 0..2 {
                assert!(((p[d] - m[d]) / (2.0 * h) - j.d1[d]).abs() < 1e-8);
            }
            assert_eq!(j.d2, [0.0, 0.0]);
        }
    }

    #[test]
    fn concentric_circle_and_point_outside() {
        // the closest point of a unit circle to (2, 1) is (2, 1)/√5 from any nearby start
        let ch = circle();
        let a = Side::Curve {
            chart: &ch,
            rot: [1.0, 0.0],
            shift: [0.0, 0.0],
            window: (0.0, 1.5, false, false),
        };
        let b = Side::Segment([2.0, 1.0], [2.0, 1.0]);
        let (pa, _) = closest_points(&a, &b, 0.2, 0.0).unwrap();
        let s = 5f64.sqrt();
        assert!((pa[0] - 2.0 / s).abs() < 1e-12 && (pa[1] - 1.0 / s).abs() < 1e-12);
    }

    #[test]
    fn two_placed_circles() {
        // circles of radius 1 at the origin and at (2.5, 0.5): closest points on the line
        // of centres
        let ch = circle();
        let a = Side::Curve {
            chart: &ch,
            rot: [1.0, 0.0],
            shift: [0.0, 0.0],
            window: (-1.0, 1.0, false, false),
        };
        let (c, s) = (0.7f64.cos(), 0.7f64.sin());
        let b = Side::Curve {
            chart: &ch,
            rot: [c, s],
            shift: [2.5, 0.5],
            window: (2.0, 4.0, false, false),
        };
        let (pa, pb) = closest_points(&a, &b, 0.0, 3.0).unwrap();
        let l = 2.5f64.hypot(0.5);
        let u = [2.5 / l, 0.5 / l];
        assert!((pa[0] - u[0]).abs() < 1e-10 && (pa[1] - u[1]).abs() < 1e-10);
        assert!((pb[0] - (2.5 - u[0])).abs() < 1e-10 && (pb[1] - (0.5 - u[1])).abs() < 1e-10);
    }

    #[test]
    fn a_cut_window_is_not_an_answer() {
        let ch = circle();
        let a = Side::Curve {
            chart: &ch,
            rot: [1.0, 0.0],
            shift: [0.0, 0.0],
            window: (0.0, 0.2, false, false),
        };
        let b = Side::Segment([0.0, 3.0], [0.0, 3.0]);
        assert!(closest_points(&a, &b, 0.1, 0.0).is_none());
    }
}
