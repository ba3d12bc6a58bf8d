//! Contacts of SeSPs are placed on the exact curves: their depth and normal do not
//! depend on the sampling tolerance, match closed forms for circular arcs, and vary
//! smoothly as one body slides over the other's polyline kinks.

use sesp_core::geometry::{contacts, Pose, Shape};
use std::f64::consts::PI;

fn semicircle(tol: f64) -> Shape {
    Shape::sesp(2.0, PI, 0.2, None, 1.0, Some(tol)).unwrap()
}

#[test]
fn depth_matches_the_circle_closed_form_at_any_tolerance() {
    // Two semicircles (opening to +x, centre line on the unit circle's left half), the
    // second turned by π so their convex sides face each other, centres 2.15 apart
    // along x: the arcs' closest points are on the x axis, 0.15 apart, depth 0.05.
    // The second one is also slid along y so the closest points sit between vertices.
    for tol in [1e-2, 1e-3, 1e-5] {
        let s = semicircle(tol);
        for dy in [0.0, 0.013, 0.1] {
            let pa = Pose::new(0.0, 0.0, 0.0);
            let pb = Pose::new(-2.15, dy, PI);
            let c = contacts(&s, &pa, &s, &pb, None).unwrap();
            assert_eq!(c.len(), 1, "tol {tol} dy {dy}");
            let d = 2.15f64.hypot(dy) - 2.0;
            assert!(
                (c[0].depth - (0.2 - d)).abs() < 1e-10,
                "tol {tol} dy {dy}: depth {} want {}",
                c[0].depth,
                0.2 - d
            );
            // normal along the line of centres, from a to b
            let l = 2.15f64.hypot(dy);
            assert!((c[0].normal[0] + 2.15 / l).abs() < 1e-9);
            assert!((c[0].normal[1] - dy / l).abs() < 1e-9);
        }
    }
}

#[test]
fn a_tip_slides_smoothly_inside_an_arc() {
    // b's tip (a cap) rests on the concave side of a: as b slides along the arc the
    // contact normal must turn smoothly (a polyline would jump at every kink, by the
    // turning angle ≈ 0.09 rad at tolerance 1e-3).
    let a = semicircle(1e-3);
    let b = Shape::rod(0.6, 0.2).unwrap();
    let mut normals = Vec::new();
    for k in 0..200 {
        let phi = 2.6 + 0.004 * k as f64; // polar angle along a's left half
                                          // rod pointing radially, its outer tip at radius 1 - 0.15 (overlap 0.05)
        let tip = 0.85;
        let c = [(tip - 0.3) * phi.cos(), (tip - 0.3) * phi.sin()];
        let pb = Pose::new(c[0], c[1], phi);
        let cs = contacts(&a, &Pose::new(0.0, 0.0, 0.0), &b, &pb, None).unwrap();
        assert_eq!(cs.len(), 1, "k {k}");
        assert!((cs[0].depth - 0.05).abs() < 1e-9, "k {k}: {}", cs[0].depth);
        normals.push(cs[0].normal[1].atan2(cs[0].normal[0]));
    }
    // the normal points from a's curve inwards (towards the centre): angle φ + π
    for (k, w) in normals.windows(2).enumerate() {
        let turn = (w[1] - w[0]).rem_euclid(2.0 * PI);
        assert!((turn - 0.004).abs() < 1e-7, "step {k}: turned {turn}");
    }
}

/// Asserts that the (depth, normal) of one contact found at several sampling
/// tolerances agree with the first to `depth` and `normal`.
fn assert_same_contact(got: &[(f64, [f64; 2])], depth: f64, normal: f64) {
    for g in &got[1..] {
        assert!((g.0 - got[0].0).abs() < depth, "{got:?}");
        assert!(
            (g.1[0] - got[0].1[0]).abs() < normal && (g.1[1] - got[0].1[1]).abs() < normal,
            "{got:?}"
        );
    }
}

#[test]
fn a_disk_on_a_superellipse_is_tolerance_independent() {
    // n = 4 has no closed form, but the answer must not depend on the sampling.
    let disk = Shape::disk(0.3).unwrap();
    let pd = Pose::new(-1.2, 0.4, 0.0);
    let mut got = Vec::new();
    for tol in [1e-2, 1e-3, 1e-4, 1e-6] {
        let s = Shape::sesp(4.0, PI / 2.0, 0.1, None, 1.0, Some(tol)).unwrap();
        let c = contacts(&s, &Pose::new(0.0, 0.0, 0.3), &disk, &pd, None).unwrap();
        assert_eq!(c.len(), 1);
        got.push((c[0].depth, c[0].normal));
    }
    assert_same_contact(&got, 1e-10, 1e-9);
}

#[test]
fn a_near_conforming_stretch_is_one_contact_at_any_tolerance() {
    // Two n = 4 rings pressed flank to flank over a long stretch. Sampled finely, the
    // flanks' closest partners jump by more than the neighbour window, the stretch's
    // segment pairs fall into five groups, and each was one contact (four of them the
    // polyline's pairs, on the slope down to the fifth's minimum): five forces for one
    // touch. The exact search now follows each part down to its minimum.
    let pb = Pose::new(1.6589814044952864, 1.6616245183790928, 2.423591015664601);
    let mut got = Vec::new();
    for tol in [1e-2, 1e-3, 1e-5] {
        let s = Shape::sesp(4.0, 0.0, 0.2, None, 1.0, Some(tol)).unwrap();
        let c = contacts(&s, &Pose::new(0.0, 0.0, 0.0), &s, &pb, None).unwrap();
        assert_eq!(c.len(), 1, "tolerance {tol}: {c:?}");
        got.push((c[0].depth, c[0].normal));
    }
    assert_same_contact(&got, 1e-9, 1e-8);
}

#[test]
fn contact_counts_do_not_depend_on_the_sampling_of_cornered_arcs() {
    // n = 8 half rings (t = 0.2) at random poses overlapping by less than 0.05: the
    // number of contacts at tolerance 1e-3 must be the number at 1e-5. With split
    // stretches it differed on 51 of 712 such pairs (the finer sampling split more).
    use rand::{Rng, SeedableRng};
    let coarse = Shape::sesp(8.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let fine = Shape::sesp(8.0, PI, 0.2, None, 1.0, Some(1e-5)).unwrap();
    let r = fine.bounding_radius();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut pairs, mut differ) = (0, Vec::new());
    let origin = Pose::new(0.0, 0.0, 0.0);
    while pairs < 400 {
        let pb = Pose::new(
            rng.random_range(-2.0 * r..2.0 * r),
            rng.random_range(-2.0 * r..2.0 * r),
            rng.random_range(0.0..2.0 * PI),
        );
        let d = sesp_core::geometry::distance(&fine, &origin, &fine, &pb, None).unwrap();
        if !(-0.05..0.0).contains(&d) {
            continue;
        }
        pairs += 1;
        let (a, b) = (
            contacts(&coarse, &origin, &coarse, &pb, None).unwrap(),
            contacts(&fine, &origin, &fine, &pb, None).unwrap(),
        );
        if a.len() != b.len() {
            differ.push((pb, a.len(), b.len()));
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {pairs} differ: {differ:?}",
        differ.len()
    );
}

#[test]
fn a_nested_pair_touches_at_both_tips_at_any_tolerance() {
    // Two semicircles, the same way round, b shifted by d along the axis of symmetry
    // into a's opening: the whole crescent between them overlaps (one group of segment
    // pairs), but the centre lines' distance is smallest at a's two tips, each a touch
    // of its own. Closed form: a's tip (0, ±1) against b's unit circle about (d, 0),
    // depth t − (√(1 + d²) − 1), normal from a to b along −(tip − (d, 0)) / √(1 + d²).
    // One group gave one contact: a one-sided force on a symmetric pair.
    for tol in [1e-2, 1e-3, 1e-5] {
        let s = semicircle(tol);
        for d in [0.1, 0.2, 0.3] {
            let c = contacts(
                &s,
                &Pose::new(0.0, 0.0, 0.0),
                &s,
                &Pose::new(d, 0.0, 0.0),
                None,
            )
            .unwrap();
            assert_eq!(c.len(), 2, "tol {tol} d {d}: {c:?}");
            let l = (1.0f64 + d * d).sqrt();
            let want = 0.2 - (l - 1.0);
            let mut ys: Vec<f64> = c.iter().map(|k| k.normal[1]).collect();
            ys.sort_by(f64::total_cmp);
            for k in &c {
                assert!((k.depth - want).abs() < 1e-10, "tol {tol} d {d}: {k:?}");
                assert!((k.normal[0] - d / l).abs() < 1e-9, "tol {tol} d {d}: {k:?}");
            }
            assert!((ys[0] + 1.0 / l).abs() < 1e-9 && (ys[1] - 1.0 / l).abs() < 1e-9);
        }
    }
}

#[test]
fn a_convex_pair_has_one_contact_at_its_flat_points() {
    // Two n = 4 rings (convex: one touch) meeting near a ring's zero-curvature point
    // (polar angle 0, the sampling's seam). A further depth peak there seeded a search
    // that ran out of representable decrease on the nearly flat stretch and stopped
    // 0.056 from the minimum: a second, false contact. Such a seed's stop must be a
    // stationary point.
    let pb = Pose::new(2.3078, -0.3814, 5.0896);
    for tol in [1e-2, 1e-3, 1e-5] {
        let s = Shape::sesp(4.0, 0.0, 0.2, None, 1.0, Some(tol)).unwrap();
        let c = contacts(&s, &Pose::new(0.0, 0.0, 0.0), &s, &pb, None).unwrap();
        assert_eq!(c.len(), 1, "tolerance {tol}: {c:?}");
        assert!(
            (c[0].depth - 0.018164).abs() < 1e-5,
            "tolerance {tol}: {c:?}"
        );
    }
}
