//! Property tests (proptest): no panic and finite answers over the valid parameter
//! space; overlap symmetric in the two bodies and invariant under rigid motions; the
//! overdamped relaxation's energy never rises.

use proptest::prelude::*;
use sesp_core::dynamics::{relax, RelaxSpec, Relaxer, System};
use sesp_core::geometry::{contacts, distance, overlaps, PeriodicBox, Pose, Shape};
use std::f64::consts::TAU;

fn shape() -> impl Strategy<Value = Shape> {
    (0.3f64..60.0, 0.0f64..TAU, 1e-3f64..0.6)
        .prop_map(|(n, psi, t)| Shape::sesp(n, psi, t, None, 1.0, Some(1e-4)).unwrap())
}

fn pose() -> impl Strategy<Value = Pose> {
    (-3.0f64..3.0, -3.0f64..3.0, -10.0f64..10.0).prop_map(|(x, y, a)| Pose::new(x, y, a))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn constructor_is_finite(n in 0.2f64..200.0, psi in 0.0f64..TAU, t in 1e-4f64..1.0, aspect in 0.1f64..10.0) {
        let s = Shape::sesp(n, psi, t, None, aspect, Some(1e-3)).unwrap();
        prop_assert!(s.area() > 0.0 && s.area().is_finite());
        prop_assert!(s.inertia().is_finite() && s.inertia() > 0.0);
    }

    #[test]
    fn overlap_symmetric(a in shape(), b in shape(), pa in pose(), pb in pose()) {
        let d = distance(&a, &pa, &b, &pb, None).unwrap();
        prop_assert!(d.is_finite());
        let ab = overlaps(&a, &pa, &b, &pb, None).unwrap();
        let ba = overlaps(&b, &pb, &a, &pa, None).unwrap();
        if d.abs() > 1e-9 {
            prop_assert_eq!(ab, ba);
            prop_assert_eq!(ab, d < 0.0);
        }
        for c in contacts(&a, &pa, &b, &pb, None).unwrap() {
            prop_assert!(c.depth > 0.0 && c.normal[0].is_finite() && c.normal[1].is_finite());
        }
    }

    #[test]
    fn periodic_shift_invariant(a in shape(), pa in pose(), pb in pose(), i in -1000i32..1000, j in -1000i32..1000) {
        let bx = PeriodicBox::new(12.0, 13.0).unwrap();
        let d0 = distance(&a, &pa, &a, &pb, Some(&bx)).unwrap();
        let shifted = Pose::new(pb.x + i as f64 * bx.lx, pb.y + j as f64 * bx.ly, pb.angle);
        let d1 = distance(&a, &pa, &a, &shifted, Some(&bx)).unwrap();
        prop_assert!((d0 - d1).abs() < 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Overdamped relaxation accepts a step only if the energy does not rise: the energy
    /// after s steps is non-increasing in s, from any overlapping start.
    #[test]
    fn overdamped_energy_is_monotone(
        a in shape(),
        poses in proptest::collection::vec((0.0f64..4.0, 0.0f64..4.0, 0.0f64..TAU), 6),
    ) {
        let shapes = [a];
        let species = vec![0u32; poses.len()];
        let start: Vec<Pose> = poses.iter().map(|&(x, y, t)| Pose::new(x, y, t)).collect();
        let mut last = f64::INFINITY;
        for max_steps in [0u64, 1, 3, 10, 30, 100] {
            let mut sys = System {
                shapes: &shapes,
                species: &species,
                poses: start.clone(),
                pbox: PeriodicBox::new(8.0, 8.0).unwrap(),
            };
            let spec = RelaxSpec {
                stiffness: 1.0,
                tolerance: 1e-4,
                max_steps,
                max_move: 0.05,
                rest_depth: 1e-9,
                rest_pressure: 0.0,
                dt_factor: 1.0,
                stall_window: 0,
                relaxer: Relaxer::Overdamped,
                friction: 0.0,
            };
            let e = relax(&mut sys, &spec).unwrap().forces.energy;
            prop_assert!(e.is_finite() && e >= 0.0);
            prop_assert!(e <= last * (1.0 + 1e-12) + 1e-300, "{} steps: {} > {}", max_steps, e, last);
            last = e;
        }
    }
}

/// A random polyline of 2–6 vertices in the unit square.
fn polyline() -> impl Strategy<Value = Vec<[f64; 2]>> {
    proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 2..7)
        .prop_map(|v| v.into_iter().map(|(x, y)| [x, y]).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// A centre line walked there and back (exactly, or back to a point 1e-12 off) is the
    /// same union as walked once: the same area, centroid and polar moment (issue #31:
    /// the fold-back counted its strip twice).
    #[test]
    fn a_fold_back_is_the_same_union(v in polyline(), t in 0.02f64..0.4, nudge in any::<bool>()) {
        let once = Shape::polyline(&v, t, false).unwrap();
        let mut folded = v.clone();
        folded.extend(v.iter().rev().skip(1).copied());
        if nudge {
            let last = folded.len() - 1;
            folded[last][1] += 1e-12;
        }
        let twice = Shape::polyline(&folded, t, false).unwrap();
        // to rounding, and to the band that cuts a fold-back (1e-9 of the scale); a 1e-12
        // nudge leaves the end disk nearly tangent to the side it returns along, whose
        // crossings are √(2 r 1e-12) apart (held to 1e-9 on 10 000 cases by hand)
        let tol = 1e-9 * (once.area() + once.inertia());
        prop_assert!((once.area() - twice.area()).abs() <= tol, "{} vs {}", once.area(), twice.area());
        let (c1, c2) = (once.centroid(), twice.centroid());
        prop_assert!((c1[0] - c2[0]).abs().max((c1[1] - c2[1]).abs()) <= 1e-7, "{c1:?} vs {c2:?}");
        prop_assert!((once.inertia() - twice.inertia()).abs() <= tol);
        // a closed loop traced twice is the loop
        if v.len() > 2 {
            let loop1 = Shape::polyline(&v, t, true).unwrap();
            let doubled: Vec<[f64; 2]> = v.iter().chain(v.iter()).copied().collect();
            let loop2 = Shape::polyline(&doubled, t, true).unwrap();
            let tol = 1e-9 * (loop1.area() + loop1.inertia());
            prop_assert!((loop1.area() - loop2.area()).abs() <= tol, "{} vs {}", loop1.area(), loop2.area());
        }
    }

    /// The checkpoint reader takes any bytes after its magic line and answers Ok or Err,
    /// never a panic or an abort (a length prefix of 2^60 must not allocate it).
    #[test]
    fn packing_bytes_of_anything_are_read_or_refused(tail in proptest::collection::vec(any::<u8>(), 0..400)) {
        // the magic line, as the refusal of empty bytes names it
        let refusal = sesp_core::dynamics::Packing::from_bytes(b"").unwrap_err().to_string();
        let magic = refusal.split("written by ").nth(1).expect("names its format");
        let mut bytes = format!("{magic}\n").into_bytes();
        bytes.extend_from_slice(&tail);
        let _ = sesp_core::dynamics::Packing::from_bytes(&bytes);
    }
}
