//! Coulomb friction: a tangential spring at every contact patch, capped at μ F_n.
//!
//! Friction is history: the tangential force of a contact depends on how far its two
//! surfaces have slid past each other since it formed (Cundall & Strack 1979). Each
//! contact keeps that stretch ξ along its tangent t = (−n_y, n_x) at its centre of
//! pressure; the force on j is F_t = −k_t ξ t, and where |k_t ξ| would pass μ F_n the
//! contact slips: ξ is cut back to μ F_n / k_t, which dissipates the excess. The
//! tangential stiffness is Mindlin's at Poisson ratio 0, k_t = dF_n/dδ, the patch's
//! normal stiffness: (3/2) k √δ for Hertz, k′ L for a face of overlap length L. It
//! vanishes with the overlap of a curved contact like the normal force, so a contact
//! that opens leaves no spring behind. The spring's energy ½ k_t ξ² is part of the
//! energy the relaxers lower, and the forces include its gradient along the normal:
//! a stretched spring also pushes the bodies apart by ½ ξ² dk_t/dδ, (3/8) k ξ² / √δ for
//! Hertz, at most μ²/6 of F_n. (For patches the derivative is taken for a uniform
//! deepening, [`crate::geometry::Patch::stiffness_slope`]; it is exact for disks.)
//! Without that term the overdamped relaxer, which accepts only steps that lower the
//! energy, stalls short of rest (measured: residual stuck at 3e-4 of the mean force on
//! a dense pile).
//!
//! A packing increment stretches them too: scaling every origin by s (the box's affine
//! step; growing the particles in place is the same state in other units) moves j's
//! material point at a contact by (s − 1) b relative to i's, b the branch vector, whose
//! tangential part is (s − 1) b·t. That is zero for disks (b along the normal) but not
//! for other shapes; [`carry`] adds it to the springs it carries (`strain` = (s − 1) / s
//! times the new branch).
//!
//! A contact of the new network inherits the spring of the old contact of the same
//! pair whose arm from i's origin is nearest to its own, if that is within
//! `match_radius` (half the thinnest thickness: concave pairs' contact points on
//! different parts of the outlines are further apart than that). None of this exists
//! when μ = 0: the frictionless dynamics never builds a spring.

use super::forces::{Forces, PairContact};
use crate::geometry::{norm, PeriodicBox, Pose};
use serde::{Deserialize, Serialize};

/// A contact within this relative distance of the Coulomb limit counts as sliding: a
/// contact capped at one step and pressed deeper by rounding-level motion at the next
/// is still at the limit.
pub const SLIDING: f64 = 1e-6;

/// A contact's tangential spring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spring {
    /// First body of the contact (i < j).
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// Contact point minus i's origin when the spring was last updated.
    pub arm: [f64; 2],
    /// Stretch along the contact tangent (−n_y, n_x).
    pub xi: f64,
    /// Tangential force on j along that tangent, −k_t ξ (|force| ≤ μ F_n).
    pub force: f64,
    /// Whether the contact is slipping (|F_t| at μ F_n).
    pub sliding: bool,
}

/// The springs of `net` at poses `new`, carried from `old` (the springs at poses
/// `before`) and stretched by the relative motion of the two surfaces at each contact
/// point, plus `strain` × branch·t for a carried spring (an affine step in between, see
/// the module docs; 0 within a relaxation). `old` and `net` are both ordered by (i, j),
/// as the networks are.
pub fn carry(
    old: &[Spring],
    net: &[PairContact],
    before: &[Pose],
    new: &[Pose],
    pbox: &PeriodicBox,
    match_radius: f64,
    strain: f64,
) -> Vec<f64> {
    let r2 = match_radius * match_radius;
    let mut start = 0usize;
    net.iter()
        .map(|c| {
            while start < old.len() && (old[start].i, old[start].j) < (c.i, c.j) {
                start += 1;
            }
            let (i, j) = (c.i as usize, c.j as usize);
            let (p, n) = (c.patch.point, c.patch.normal);
            let arm = [p[0] - new[i].x, p[1] - new[i].y];
            let t = [-n[1], n[0]];
            let mut xi = 0.0;
            let mut best = r2;
            for s in old[start..].iter().take_while(|s| (s.i, s.j) == (c.i, c.j)) {
                let d2 = (s.arm[0] - arm[0]).powi(2) + (s.arm[1] - arm[1]).powi(2);
                if d2 <= best {
                    best = d2;
                    xi = s.xi + strain * (c.branch[0] * t[0] + c.branch[1] * t[1]);
                }
            }
            // motion of each body's material point now at the contact since `before`
            let moved = |k: usize, a: [f64; 2]| {
                let d = pbox.wrap([new[k].x - before[k].x, new[k].y - before[k].y]);
                let (s, co) = (new[k].angle - before[k].angle).sin_cos();
                // a − R(−Δθ) a: the point's own displacement by the turn
                let back = [co * a[0] + s * a[1], -s * a[0] + co * a[1]];
                [d[0] + a[0] - back[0], d[1] + a[1] - back[1]]
            };
            let ui = moved(i, arm);
            let uj = moved(j, [arm[0] - c.branch[0], arm[1] - c.branch[1]]);
            xi + (uj[0] - ui[0]) * t[0] + (uj[1] - ui[1]) * t[1]
        })
        .collect()
}

/// Adds the tangential forces of springs `xi` (one per contact of `net`, cut back to
/// the Coulomb cone in place) to `f`, with stiffness `k` and friction coefficient `mu`,
/// and returns the springs.
pub fn coulomb(
    net: &[PairContact],
    xi: &mut [f64],
    poses: &[Pose],
    k: f64,
    mu: f64,
    f: &mut Forces,
) -> Vec<Spring> {
    let mut out = Vec::with_capacity(net.len());
    for (c, x) in net.iter().zip(xi.iter_mut()) {
        let p = &c.patch;
        let kt = k * p.stiffness;
        let cap = mu * k * norm(p.force[0], p.force[1]);
        if kt * x.abs() > cap {
            *x = x.signum() * cap / kt;
        }
        // at the limit to within rounding of the steps that keep a state at rest
        let sliding = kt * x.abs() >= (1.0 - SLIDING) * cap;
        let ft = -kt * *x;
        // k_t grows with the overlap, so the spring's energy ½ k_t ξ² pushes the bodies
        // apart by ∂/∂δ of it: the normal part that makes these forces its gradient
        let fn_extra = 0.5 * k * p.stiffness_slope * *x * *x;
        let n = p.normal;
        let t = [-n[1], n[0]];
        let fj = [ft * t[0] + fn_extra * n[0], ft * t[1] + fn_extra * n[1]];
        let ai = f.apply(c, poses, fj);
        f.energy += 0.5 * kt * *x * *x;
        out.push(Spring {
            i: c.i,
            j: c.j,
            arm: ai,
            xi: *x,
            force: ft,
            sliding,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::forces::{elastic, System};
    use crate::geometry::Shape;

    fn pair(dy: f64, angle: f64) -> (Vec<PairContact>, Vec<Pose>) {
        let s = [Shape::disk(0.5).unwrap()];
        let sys = System {
            shapes: &s,
            species: &[0, 0],
            poses: vec![Pose::new(2.0, 2.0, 0.0), Pose::new(2.9, 2.0 + dy, angle)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        };
        (sys.network().unwrap(), sys.poses)
    }

    #[test]
    fn sliding_and_rolling_stretch_the_spring_by_the_surface_motion() {
        let pbox = PeriodicBox::new(10.0, 10.0).unwrap();
        let (net0, p0) = pair(0.0, 0.0);
        let mut xi0 = vec![0.0];
        let mut f0 = elastic(&net0, &p0, 1.0);
        let springs = coulomb(&net0, &mut xi0, &p0, 1.0, 10.0, &mut f0);
        // j slides up by 1e-4 (tangent (0, 1) for normal (1, 0)): ξ = 1e-4
        let (net1, p1) = pair(1e-4, 0.0);
        let xi = carry(&springs, &net1, &p0, &p1, &pbox, 0.25, 0.0);
        assert!((xi[0] - 1e-4).abs() < 1e-9, "{xi:?}");
        // j turns by φ about its centre: its surface point at the contact (arm a_j,
        // pointing to −x) moves by φ ẑ × a_j = φ a_j,x ŷ
        let aj = net0[0].patch.point[0] - p0[1].x;
        assert!(aj < 0.0);
        let (net2, p2) = pair(0.0, 1e-4);
        let xi = carry(&springs, &net2, &p0, &p2, &pbox, 0.25, 0.0);
        assert!((xi[0] - 1e-4 * aj).abs() < 1e-9, "{xi:?}");
        // i turning the other way moves its surface point along with j's (gears): the
        // pair rolls and the spring is not stretched; turning the same way doubles it
        let ai = net0[0].patch.point[0] - p0[0].x;
        for turn in [-1e-4, 1e-4] {
            let mut p3 = p2.clone();
            p3[0] = Pose::new(2.0, 2.0, turn);
            let xi = carry(&springs, &net2, &p0, &p3, &pbox, 0.25, 0.0);
            let want = 1e-4 * aj - turn * ai;
            assert!((xi[0] - want).abs() < 1e-9, "{turn}: {xi:?} vs {want}");
        }
        assert!(
            (1e-4 * (aj + ai)).abs() < 1e-5,
            "the gear case nearly cancels"
        );
    }

    #[test]
    fn the_force_is_capped_at_mu_times_the_normal_force() {
        let (net, p) = pair(0.0, 0.0);
        let k = 2.0;
        let fnorm = k * 0.1f64.powf(1.5);
        let kt = 1.5 * k * 0.1f64.sqrt();
        for (xi0, mu, want_xi, slides) in [
            (1e-3, 0.5, 1e-3, false),
            (1.0, 0.5, 0.5 * fnorm / kt, true),
            (-1.0, 0.5, -0.5 * fnorm / kt, true),
        ] {
            let mut f = elastic(&net, &p, k);
            let mut xi = vec![xi0];
            let s = coulomb(&net, &mut xi, &p, k, mu, &mut f);
            assert!((xi[0] - want_xi).abs() < 1e-15 && s[0].sliding == slides);
            // the tangential force on j is along −ξ t = −ξ ŷ, and balances i's
            let ft = -kt * want_xi;
            assert!((f.force[1][1] - ft).abs() < 1e-12 && (f.force[0][1] + ft).abs() < 1e-12);
            // and turns both disks the same way (arms a_i along +x, a_j along −x)
            let (ai, aj) = (
                net[0].patch.point[0] - p[0].x,
                net[0].patch.point[0] - p[1].x,
            );
            assert!((f.torque[1] - aj * ft).abs() < 1e-12);
            assert!((f.torque[0] + ai * ft).abs() < 1e-12);
            assert!(f.force[1][1].abs() <= mu * fnorm * (1.0 + 1e-12));
        }
    }

    #[test]
    fn a_spring_follows_its_own_contact_of_a_concave_pair() {
        // two contacts of one pair: each new contact takes the spring of the old contact
        // nearest to it, none of a contact too far away
        let disks = [Shape::disk(0.5).unwrap()];
        let template = System {
            shapes: &disks,
            species: &[0, 0],
            poses: vec![Pose::new(0.0, 0.0, 0.0), Pose::new(0.99, 0.0, 0.0)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        }
        .network()
        .unwrap()[0];
        let c = |y: f64| {
            let mut c = template;
            c.patch.point = [1.0, y];
            c
        };
        let old = [
            Spring {
                i: 0,
                j: 1,
                arm: [1.0, -0.5],
                xi: 1.0,
                force: 0.0,
                sliding: false,
            },
            Spring {
                i: 0,
                j: 1,
                arm: [1.0, 0.5],
                xi: 2.0,
                force: 0.0,
                sliding: false,
            },
        ];
        let p = vec![Pose::new(0.0, 0.0, 0.0), Pose::new(1.0, 0.0, 0.0)];
        let pbox = PeriodicBox::new(10.0, 10.0).unwrap();
        let xi = carry(&old, &[c(0.49), c(-0.48), c(0.0)], &p, &p, &pbox, 0.1, 0.0);
        assert_eq!(xi, vec![2.0, 1.0, 0.0]);
    }

    #[test]
    fn the_forces_are_the_gradient_of_the_energy() {
        // Two disks touching, springs stretched beforehand (inside the cone):
        // E(q) = (2/5) k δ^{5/2}·(Hertz prefactor) + ½ k_t ξ² with ξ carried from q0 to
        // q; the force and torque on each body must be −∂E/∂(x, y, θ) at q0 (central
        // differences). Disks because there dk_t/dδ is exact; for extended patches the
        // spring's normal push uses a uniform deepening (module docs).
        let s = [Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
        let pbox = PeriodicBox::new(10.0, 10.0).unwrap();
        let q0 = vec![Pose::new(3.0, 3.0, 0.0), Pose::new(4.15, 3.05, 0.3)];
        let (k, mu) = (1.0, 10.0);
        let net_at = |poses: &[Pose]| {
            System {
                shapes: &s,
                species: &[0, 1],
                poses: poses.to_vec(),
                pbox,
            }
            .network()
            .unwrap()
        };
        let net0 = net_at(&q0);
        assert!(!net0.is_empty());
        // springs at q0: a third of the cap, alternating in sign
        let springs0: Vec<Spring> = net0
            .iter()
            .enumerate()
            .map(|(m, c)| Spring {
                i: c.i,
                j: c.j,
                arm: [c.patch.point[0] - q0[0].x, c.patch.point[1] - q0[0].y],
                // a third of the cap μ F_n / k_t
                xi: if m % 2 == 0 { 1.0 } else { -1.0 }
                    * mu
                    * c.patch.force[0].hypot(c.patch.force[1])
                    / c.patch.stiffness
                    / 3.0,
                force: 0.0,
                sliding: false,
            })
            .collect();
        let at = |poses: &[Pose]| {
            let net = net_at(poses);
            let mut xi = carry(&springs0, &net, &q0, poses, &pbox, 0.1, 0.0);
            let mut f = elastic(&net, poses, k);
            let sp = coulomb(&net, &mut xi, poses, k, mu, &mut f);
            assert!(sp.iter().all(|s| !s.sliding));
            f
        };
        let f0 = at(&q0);
        let h = 1e-6;
        for body in 0..2 {
            for d in 0..3 {
                let shifted = |sign: f64| {
                    let mut q = q0.clone();
                    let p = &mut q[body];
                    match d {
                        0 => p.x += sign * h,
                        1 => p.y += sign * h,
                        _ => p.angle += sign * h,
                    }
                    at(&q).energy
                };
                let grad = (shifted(1.0) - shifted(-1.0)) / (2.0 * h);
                let force = match d {
                    0 => f0.force[body][0],
                    1 => f0.force[body][1],
                    _ => f0.torque[body],
                };
                let scale = f0.mean_force;
                assert!(
                    (grad + force).abs() < 1e-5 * scale,
                    "body {body} coordinate {d}: -dE/dq {} vs {force}",
                    -grad
                );
            }
        }
    }
}
