//! The Lamé curve of a SeSP and its adaptive sampling.
//!
//! The paper's parametric form is x(θ) = A·sgn(cos θ)|cos θ|^(2/n),
//! y(θ) = sgn(sin θ)|sin θ|^(2/m). It satisfies |x/A|^n + |y|^m = 1 (the paper's
//! implicit equation |x|^m + |y/A|^n = 1 swaps the roles of m, n and A; sesp follows
//! the parametric form). The aperture ψ is a *polar* angle seen from the origin, so
//! the curve is sampled in the polar angle φ: the point at φ is r(φ)(cos φ, sin φ) with
//! r solving (r cos φ / A)^n + (r sin φ)^m = 1. This avoids the parametric angle
//! entirely (whose map to φ squeezes the flat sides of n = 50 into θ < 1e-10) and keeps
//! the points exact on the axes, where |cos θ|^(2/n) would turn a rounding error of
//! 6e-17 into 1e-4.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// Parameters of the superellipse (Lamé curve) |x/A|^n + |y|^m = 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Superellipse {
    /// Exponent acting on x (the paper's n).
    pub n: f64,
    /// Exponent acting on y (the paper's m; the study uses m = n).
    pub m: f64,
    /// Aspect ratio A: half-extent along x (the half-extent along y is 1).
    pub aspect: f64,
}

/// (cos φ, sin φ) for φ in [0, π/2], exact on the axes: at φ = π/2 the cosine is 0,
/// not 6e-17, because it is computed as sin(π/2 − φ) near the upper end.
#[inline]
pub fn cos_sin_q1(phi: f64) -> (f64, f64) {
    if phi <= FRAC_PI_4 {
        (phi.cos(), phi.sin())
    } else {
        let u = FRAC_PI_2 - phi;
        (u.sin(), u.cos())
    }
}

/// x^e for x ≥ 0, with the exponents the study's shapes use (n ∈ {0.5, 1, 2, 4, 8}
/// give e ∈ {0, 0.125, 0.25, 0.5, 1, 2, 3, 4, 7, 8}) and every other whole e up to 64
/// (n = 50) done by multiplications and square roots: `powf` was 18 % of a semicircle
/// packing's time and 15 % of an n = 8 pair's contact law (perf, e = 7 in the
/// radius's derivative), and for these this is exact or within a few ulps of it.
#[inline]
pub(crate) fn pow(x: f64, e: f64) -> f64 {
    if e == 1.0 {
        x
    } else if e == 2.0 {
        x * x
    } else if e == 0.5 {
        x.sqrt()
    } else if e == 3.0 {
        x * x * x
    } else if e == 4.0 {
        let x2 = x * x;
        x2 * x2
    } else if e == 0.25 {
        x.sqrt().sqrt()
    } else if e == 8.0 {
        let x2 = x * x;
        let x4 = x2 * x2;
        x4 * x4
    } else if e == 0.125 {
        x.sqrt().sqrt().sqrt()
    } else if e == 0.0 {
        1.0
    } else if e == 7.0 {
        let x2 = x * x;
        x2 * x2 * x2 * x
    } else if e.fract() == 0.0 && (1.0..=64.0).contains(&e) {
        x.powi(e as i32)
    } else {
        x.powf(e)
    }
}

impl Superellipse {
    /// Polar radius r(φ) of the curve for φ in the first quadrant.
    pub fn radius_q1(&self, phi: f64) -> f64 {
        let (c, s) = cos_sin_q1(phi);
        self.radius_cs(c, s)
    }

    /// Polar radius of the curve in the direction (c, s) = (|cos φ|, |sin φ|).
    pub fn radius_cs(&self, c: f64, s: f64) -> f64 {
        let u = c / self.aspect;
        let v = s;
        if self.m == self.n {
            // r = (u^n + v^n)^(-1/n), written to stay finite for n up to 1e3 and beyond.
            let (big, small) = if u >= v { (u, v) } else { (v, u) };
            let q = pow(small / big, self.n);
            1.0 / (big * pow(1.0 + q, 1.0 / self.n))
        } else {
            // f(r) = (r u)^n + (r v)^m - 1 is increasing in r; bisect in log r.
            let f = |r: f64| (r * u).powf(self.n) + (r * v).powf(self.m) - 1.0;
            let mut lo = 1e-12_f64.ln();
            let mut hi = (self.aspect * self.aspect + 1.0).sqrt().ln() + 1e-12;
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid.exp()) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
                if hi - lo < 1e-16 {
                    break;
                }
            }
            (0.5 * (lo + hi)).exp()
        }
    }

    /// The curve point at polar angle φ in the first quadrant.
    pub fn point_q1(&self, phi: f64) -> [f64; 2] {
        let (c, s) = cos_sin_q1(phi);
        let r = self.radius_q1(phi);
        [r * c, r * s]
    }

    /// The parametric point (x(θ), y(θ)) of the paper, for any θ.
    pub fn point_parametric(&self, theta: f64) -> [f64; 2] {
        let (s, c) = theta.sin_cos();
        [
            self.aspect * c.signum() * c.abs().powf(2.0 / self.n),
            s.signum() * s.abs().powf(2.0 / self.m),
        ]
    }

    /// Parametric angle θ in [0, π/2] of the point at polar angle φ in [0, π/2]:
    /// closed form θ = atan(tan(φ)^(n/2)) for m = n, A = 1, a bisection otherwise.
    pub fn parametric_angle_q1(&self, phi: f64) -> f64 {
        if phi <= 0.0 {
            return 0.0;
        }
        if phi >= FRAC_PI_2 {
            return FRAC_PI_2;
        }
        if self.m == self.n && self.aspect == 1.0 {
            return phi.tan().powf(self.n / 2.0).atan();
        }
        // polar angle of the parametric point is increasing in θ.
        let polar = |t: f64| {
            let (s, c) = t.sin_cos();
            (s.powf(2.0 / self.m)).atan2(self.aspect * c.powf(2.0 / self.n))
        };
        let (mut lo, mut hi) = (0.0, FRAC_PI_2);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if polar(mid) > phi {
                hi = mid;
            } else {
                lo = mid;
            }
            if hi - lo < 1e-17 {
                break;
            }
        }
        0.5 * (lo + hi)
    }

    /// Adaptive polyline of the curve for polar angles in [phi_a, phi_b] ⊂ [0, π/2],
    /// refined until the distance of probe points of the curve to each chord is at most
    /// `tol`. Endpoints are exact. Returns the points in increasing φ.
    pub fn sample_q1(&self, phi_a: f64, phi_b: f64, tol: f64) -> Vec<[f64; 2]> {
        let mut out = vec![self.point_q1(phi_a)];
        if phi_b <= phi_a {
            return out;
        }
        // A minimum of 16 intervals per quadrant keeps the probes from missing a corner.
        let pieces = ((16.0 * (phi_b - phi_a) / FRAC_PI_2).ceil() as usize).max(1);
        let mut prev_phi = phi_a;
        for i in 1..=pieces {
            let phi = if i == pieces {
                phi_b
            } else {
                phi_a + (phi_b - phi_a) * (i as f64) / (pieces as f64)
            };
            let p0 = *out.last().expect("non-empty");
            let p1 = self.point_q1(phi);
            self.refine(prev_phi, p0, phi, p1, tol, 0, &mut out);
            prev_phi = phi;
        }
        out
    }

    #[allow(clippy::too_many_arguments)] // a recursion carrying its interval and output
    fn refine(
        &self,
        a: f64,
        pa: [f64; 2],
        b: f64,
        pb: [f64; 2],
        tol: f64,
        depth: u32,
        out: &mut Vec<[f64; 2]>,
    ) {
        let mid = 0.5 * (a + b);
        let pm = self.point_q1(mid);
        let mut worst = point_segment_distance(pm, pa, pb);
        if worst <= tol {
            // the midpoint passed: probe the quarter points too
            for f in [0.25, 0.75] {
                let p = self.point_q1(a + f * (b - a));
                worst = worst.max(point_segment_distance(p, pa, pb));
            }
        }
        if worst > tol && depth < 60 && mid > a && mid < b {
            self.refine(a, pa, mid, pm, tol, depth + 1, out);
            self.refine(mid, pm, b, pb, tol, depth + 1, out);
        } else {
            out.push(pb);
        }
    }
}

/// Euclidean distance from point `p` to the segment [a, b].
pub fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let w = [p[0] - a[0], p[1] - a[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    let s = if dd > 0.0 {
        ((w[0] * d[0] + w[1] * d[1]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [w[0] - s * d[0], w[1] - s * d[1]];
    (q[0] * q[0] + q[1] * q[1]).sqrt()
}

/// Centre line of a SeSP with aperture `psi`: the part of the curve at polar angles in
/// [ψ/2, 2π − ψ/2], ordered by increasing polar angle. Mirror symmetric about the x axis
/// to the bit (the lower half is the upper half with y negated), and about the y axis
/// where the sector allows. Returns `(points, closed)`; ψ = 0 gives a closed loop with the
/// point (A, 0) stored once.
pub fn sesp_centre_line(curve: &Superellipse, psi: f64, tol: f64) -> (Vec<[f64; 2]>, bool) {
    let half = 0.5 * psi;
    // Upper half: polar angles [half, π], built from first-quadrant samples.
    let mut upper: Vec<[f64; 2]> = Vec::new();
    if half < FRAC_PI_2 {
        upper.extend(curve.sample_q1(half, FRAC_PI_2, tol));
        // Second quadrant: mirror of the whole first quadrant, walked from π/2 to π.
        let q1 = curve.sample_q1(0.0, FRAC_PI_2, tol);
        upper.extend(q1.iter().rev().skip(1).map(|p| [-p[0], p[1]]));
    } else {
        // Only part of the second quadrant: φ in [half, π] ↔ φ' = π − φ in [0, π − half].
        let q = curve.sample_q1(0.0, (PI - half).max(0.0), tol);
        upper.extend(q.iter().rev().map(|p| [-p[0], p[1]]));
    }
    // Lower half: mirror in y, walked from π onwards (skip the shared point at φ = π).
    let n_upper = upper.len();
    let mut pts = upper.clone();
    for i in (0..n_upper - 1).rev() {
        let p = upper[i];
        pts.push([p[0], -p[1]]);
    }
    if psi == 0.0 {
        // Closed: the first point (A, 0) and the last (its mirror, the same point) coincide.
        pts.pop();
        (pts, true)
    } else {
        (pts, false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_exponents_agree_with_powf() {
        for e in [
            0.0, 0.125, 0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 7.0, 8.0, 0.3, 8.5, 49.0, 50.0,
        ] {
            // a squaring doubles the relative error it is given: powi's is up to ~e ulps
            let ulps = if e > 8.0 { e } else { 4.0 };
            for k in 1..=2000 {
                let x = k as f64 * 1e-3;
                let (fast, slow) = (pow(x, e), x.powf(e));
                assert!(
                    (fast - slow).abs() <= ulps * f64::EPSILON * slow,
                    "{x}^{e}: {fast} vs {slow}"
                );
            }
        }
    }

    #[test]
    fn axes_points_are_exact() {
        for n in [0.5, 1.0, 2.0, 8.0, 50.0] {
            let c = Superellipse {
                n,
                m: n,
                aspect: 1.0,
            };
            assert_eq!(c.point_q1(0.0), [1.0, 0.0]);
            assert_eq!(c.point_q1(FRAC_PI_2), [0.0, 1.0]);
        }
    }

    #[test]
    fn polar_point_lies_on_parametric_curve() {
        for (n, m, a) in [
            (2.0, 2.0, 1.0),
            (8.0, 8.0, 1.0),
            (0.5, 0.5, 1.0),
            (4.0, 3.0, 2.0),
            (50.0, 50.0, 1.0),
        ] {
            let c = Superellipse { n, m, aspect: a };
            for k in 1..50 {
                let phi = FRAC_PI_2 * k as f64 / 50.0;
                let p = c.point_q1(phi);
                let res = (p[0] / a).abs().powf(n) + p[1].abs().powf(m) - 1.0;
                assert!(res.abs() < 1e-12, "n={n} m={m} A={a} phi={phi} res={res}");
                // The parametric point at the solved θ sits at the same polar angle. For
                // n = 50 the flat sides live at |θ − π/2| < 1e-30, which no f64 near π/2
                // can hold: the reason sesp samples in φ, not θ.
                if n > 8.0 {
                    continue;
                }
                let th = c.parametric_angle_q1(phi);
                let q = c.point_parametric(th);
                assert!(
                    (q[1].atan2(q[0]) - phi).abs() < 1e-9,
                    "n={n}: {p:?} vs {q:?}"
                );
            }
        }
    }

    #[test]
    fn sampling_meets_tolerance() {
        for n in [0.5, 2.0, 8.0, 50.0] {
            let c = Superellipse {
                n,
                m: n,
                aspect: 1.0,
            };
            let tol = 1e-4;
            let pts = c.sample_q1(0.0, FRAC_PI_2, tol);
            // dense check of the Hausdorff distance curve -> polyline
            let mut worst: f64 = 0.0;
            for k in 0..=20000 {
                let p = c.point_q1(FRAC_PI_2 * k as f64 / 20000.0);
                let d = pts
                    .windows(2)
                    .map(|w| point_segment_distance(p, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
            assert!(worst <= 1.05 * tol, "n={n}: worst {worst}");
        }
    }

    #[test]
    fn centre_line_is_mirror_symmetric() {
        for n in [0.5, 2.0, 8.0] {
            let c = Superellipse {
                n,
                m: n,
                aspect: 1.0,
            };
            for psi in [0.0, 1.0, PI, 4.0] {
                let (pts, closed) = sesp_centre_line(&c, psi, 1e-4);
                assert_eq!(closed, psi == 0.0);
                let k = pts.len();
                if !closed {
                    for i in 0..k {
                        let (p, q) = (pts[i], pts[k - 1 - i]);
                        assert_eq!(p[0], q[0]);
                        assert_eq!(p[1], -q[1]);
                    }
                    let phi0 = pts[0][1].atan2(pts[0][0]);
                    assert!((phi0 - psi / 2.0).abs() < 1e-14);
                }
            }
        }
    }
}
