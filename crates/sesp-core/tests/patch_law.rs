//! The elastic-foundation contact law (`geometry::patch`): forces are −∇U, U is smooth
//! where faces turn parallel, curved contacts follow the Hertz exponent, and the answer
//! does not depend on how finely the polyline that finds the contacts is sampled.

use rand::{Rng, SeedableRng};
use sesp_core::geometry::{patches, Patch, Pose, Shape};
use std::f64::consts::PI;

/// Energy, force on b and torques (on a, on b) summed over every patch of the pair.
fn totals(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose) -> (f64, [f64; 2], [f64; 2]) {
    let ps: Vec<Patch> = patches(a, pa, b, pb, None).unwrap();
    let mut e = 0.0;
    let mut f = [0.0; 2];
    let mut t = [0.0; 2];
    for p in ps {
        e += p.energy;
        f[0] += p.force[0];
        f[1] += p.force[1];
        t[0] += p.torque[0];
        t[1] += p.torque[1];
    }
    (e, f, t)
}

/// −∂U/∂(x_b, y_b, θ_b) by central differences.
fn gradient(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose, h: f64) -> [f64; 3] {
    let u = |dx: f64, dy: f64, dt: f64| {
        totals(a, pa, b, &Pose::new(pb.x + dx, pb.y + dy, pb.angle + dt)).0
    };
    [
        -(u(h, 0.0, 0.0) - u(-h, 0.0, 0.0)) / (2.0 * h),
        -(u(0.0, h, 0.0) - u(0.0, -h, 0.0)) / (2.0 * h),
        -(u(0.0, 0.0, h) - u(0.0, 0.0, -h)) / (2.0 * h),
    ]
}

/// Asserts force and torque on b equal −∇U to `rel` of the force scale, and that the
/// torques on a and b with the force balance about a common point (no net torque).
fn check(name: &str, a: &Shape, pa: &Pose, b: &Shape, pb: &Pose, rel: f64) {
    let (e, f, t) = totals(a, pa, b, pb);
    assert!(e > 0.0, "{name}: no overlap");
    let g = gradient(a, pa, b, pb, 1e-6);
    let scale = f[0].hypot(f[1]).max(t[1].abs() / b.bounding_radius());
    for (k, (got, want)) in [f[0], f[1], t[1]].iter().zip(g).enumerate() {
        let unit = if k == 2 { b.bounding_radius() } else { 1.0 };
        assert!(
            (got - want).abs() / unit <= rel * scale,
            "{name} at {pb:?}: component {k}: {got} against −∇U {want} (scale {scale})"
        );
    }
    // τ_a + τ_b + (x_b − x_a) × F_b = 0: the forces on a and b share one line of action
    let (bx, by) = (pb.x - pa.x, pb.y - pa.y);
    let net = t[0] + t[1] + bx * f[1] - by * f[0];
    assert!(
        net.abs() <= 1e-9 * scale * (1.0 + bx.hypot(by)),
        "{name}: net torque {net}"
    );
}

fn sesp(n: f64, psi: f64, t: f64) -> Shape {
    Shape::sesp(n, psi, t, None, 1.0, Some(1e-3)).unwrap()
}

/// Pairs of every kind the package makes, each pressed by a few per cent of the
/// thickness, jittered at random orientations around a named configuration.
fn cases() -> Vec<(&'static str, Shape, Pose, Shape, Pose)> {
    let t = 0.1;
    let diamond = sesp(1.0, 0.0, t);
    let squircle = sesp(8.0, 0.0, t);
    let rod = Shape::rod(2.0, t).unwrap();
    let astroid = sesp(0.5, 0.0, t);
    let semi = sesp(2.0, PI, t);
    let chevron = sesp(1.0, PI, t);
    // b's face at x + y = 2c − 1, 0.09 from a's x + y = 1, outside or inside it
    let (out, inside) = (1.0 + 0.045 * 2f64.sqrt(), 1.0 - 0.045 * 2f64.sqrt());
    vec![
        // n = 1 faces parallel, 0.01 deep, slid along each other
        (
            "diamond faces",
            diamond.clone(),
            Pose::new(0.0, 0.0, 0.0),
            diamond.clone(),
            Pose::new(out - 0.3, out + 0.3, 0.0),
        ),
        // the same faces 0.09 apart the other way round: b's next faces cross a's
        (
            "diamond faces, crossing",
            diamond.clone(),
            Pose::new(0.0, 0.0, 0.0),
            diamond.clone(),
            Pose::new(inside - 0.3, inside + 0.3, 0.0),
        ),
        // n = 8 flanks side by side
        (
            "squircle flanks",
            squircle.clone(),
            Pose::new(0.0, 0.0, 0.0),
            squircle.clone(),
            Pose::new(2.09, 0.3, 0.0),
        ),
        // rods side by side
        (
            "parallel rods",
            rod.clone(),
            Pose::new(0.0, 0.0, 0.0),
            rod.clone(),
            Pose::new(0.4, 0.09, 0.0),
        ),
        // the cusp of an n = 0.5 ring against a rod's side
        (
            "cusp on face",
            astroid.clone(),
            Pose::new(0.0, 0.0, 0.0),
            rod.clone(),
            Pose::new(1.09, 0.2, PI / 2.0),
        ),
        // a diamond's corner against a squircle's flank
        (
            "corner on face",
            diamond.clone(),
            Pose::new(0.0, 0.0, 0.0),
            squircle.clone(),
            Pose::new(2.09, 0.1, 0.0),
        ),
        // a semicircle nested in another, touching its tips 0.005 deep (s²/2 = m − δ)
        (
            "nested arcs",
            semi.clone(),
            Pose::new(0.0, 0.0, 0.0),
            semi.clone(),
            Pose::new(0.4359, 0.0, 0.0),
        ),
        // crossing centre lines
        (
            "crossing arcs",
            semi.clone(),
            Pose::new(0.0, 0.0, 0.0),
            semi.clone(),
            Pose::new(-1.0, 0.05, PI),
        ),
        // nested chevrons: an outer corner in an inner corner, arms 0.095 apart
        (
            "nested chevrons",
            chevron.clone(),
            Pose::new(0.0, 0.0, 0.0),
            chevron.clone(),
            Pose::new(0.134, 0.0, 0.0),
        ),
        // a disk on an arc
        (
            "disk on arc",
            semi.clone(),
            Pose::new(0.0, 0.0, 0.0),
            Shape::disk(0.3).unwrap(),
            Pose::new(-1.33, 0.1, 0.0),
        ),
    ]
}

#[test]
fn forces_and_torques_are_minus_the_energy_gradient() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    for (name, a, pa, b, pb) in cases() {
        // the named configuration itself (exactly parallel faces among them) ...
        check(name, &a, &pa, &b, &pb, 1e-5);
        // ... and turned and shifted at random around it
        for _ in 0..25 {
            let q = Pose::new(
                pb.x + rng.random_range(-0.01..0.01),
                pb.y + rng.random_range(-0.01..0.01),
                pb.angle + rng.random_range(-0.02..0.02),
            );
            if totals(&a, &pa, &b, &q).0 > 0.0 {
                check(name, &a, &pa, &b, &q, 1e-5);
            }
        }
    }
}

#[test]
fn parallel_faces_turned_by_a_hair_change_by_a_hair() {
    // At exactly parallel faces the deepest point of a point contact jumps from one end
    // of the face to the other; the foundation's force and torque change smoothly.
    for (name, a, pa, b, pb) in cases().into_iter().take(3) {
        let (_, f0, t0) = totals(&a, &pa, &b, &pb);
        let scale = f0[0].hypot(f0[1]);
        for h in [1e-7, -1e-7] {
            let q = Pose::new(pb.x, pb.y, pb.angle + h);
            let (_, f, t) = totals(&a, &pa, &b, &q);
            let df = (f[0] - f0[0]).hypot(f[1] - f0[1]) / scale;
            let dt = (t[1] - t0[1]).abs() / (scale * b.bounding_radius());
            assert!(df < 1e-4 && dt < 1e-4, "{name} {h}: {df} {dt}");
        }
    }
}

#[test]
fn curved_contacts_follow_the_hertz_exponent() {
    // Two rings of unit radius outside each other: the distance to b's centre line has
    // level sets of radius 1 + m, so the reduced radius is R = 1 / (1 + 1 / 1.1) and
    // F = k √R δ^{3/2} to leading order; the log-slope of F(δ) tends to 3/2.
    let ring = sesp(2.0, 0.0, 0.1);
    let force = |delta: f64| {
        let (_, f, _) = totals(
            &ring,
            &Pose::new(0.0, 0.0, 0.0),
            &ring,
            &Pose::new(2.1 - delta, 0.0, 0.3),
        );
        f[0].hypot(f[1])
    };
    for delta in [1e-5, 1e-4, 1e-3] {
        let f = force(delta);
        let want = (1.1f64 / 2.1).sqrt() * delta.powf(1.5);
        // the next order is δ / R relative
        assert!(
            (f / want - 1.0).abs() < 2.0 * delta,
            "{delta}: {f} against {want}"
        );
        let slope = (force(1.01 * delta) / f).ln() / 1.01f64.ln();
        assert!((slope - 1.5).abs() < 0.02, "{delta}: slope {slope}");
    }
}

#[test]
fn forces_do_not_depend_on_the_search_sampling() {
    // The polyline only finds the overlaps; the integrals run on the exact curves.
    for (name, a, pa, b, pb) in cases() {
        let coarse = totals(&a, &pa, &b, &pb);
        let fine_a = a.with_tolerance(1e-5).unwrap_or(a.clone());
        let fine_b = b.with_tolerance(1e-5).unwrap_or(b.clone());
        let fine = totals(&fine_a, &pa, &fine_b, &pb);
        let scale = coarse.1[0].hypot(coarse.1[1]);
        let df = (coarse.1[0] - fine.1[0]).hypot(coarse.1[1] - fine.1[1]) / scale;
        let dt = (coarse.2[1] - fine.2[1]).abs() / (scale * b.bounding_radius());
        assert!(df < 1e-6 && dt < 1e-6, "{name}: {df} {dt}");
    }
}

#[test]
fn an_overlap_where_the_nearest_cusp_arm_changes_is_integrated_whole() {
    // Two thick n = 0.5 halves (t = 0.2) of a packing that stalled past jamming: along
    // one segment of b's coarse polyline (tolerance 1e-3), near its cusp, a's nearest
    // arm gives way to the other and the depth falls nearly to zero and rises again.
    // Taken as one span with one extremum, the root search stopped at the dip and lost
    // the hump beyond it: the energy dropped by 8 % as the overlap split in two, the
    // relaxation chattered across the jump and never reached rest. Along the path
    // through the split, the coarse search now gives the fine one's energy and force.
    let coarse = Shape::sesp(0.5, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let fine = coarse.with_tolerance(1e-5).unwrap();
    let from = (
        Pose::new(0.0, 0.0, 0.320_127_445_651_660_4),
        Pose::new(0.319_835_328, 0.755_733_420, 2.559_309_977_577_844),
    );
    let to = (
        Pose::new(0.0, 0.0, 0.320_126_973_445_244_77),
        Pose::new(0.319_836_651, 0.755_732_827, 2.559_311_689_750_777_5),
    );
    let mid = |s: f64, p: &Pose, q: &Pose| {
        Pose::new(
            p.x + s * (q.x - p.x),
            p.y + s * (q.y - p.y),
            p.angle + s * (q.angle - p.angle),
        )
    };
    let mut split = false;
    for k in 0..=20 {
        let s = k as f64 / 20.0;
        let (pa, pb) = (mid(s, &from.0, &to.0), mid(s, &from.1, &to.1));
        split |= patches(&coarse, &pa, &coarse, &pb, None).unwrap().len() == 2;
        let (ec, fc, _) = totals(&coarse, &pa, &coarse, &pb);
        let (ef, ff, _) = totals(&fine, &pa, &fine, &pb);
        let df = (fc[0] - ff[0]).hypot(fc[1] - ff[1]) / ff[0].hypot(ff[1]);
        assert!(
            (ec - ef).abs() < 1e-6 * ef && df < 1e-6,
            "{s}: {ec} {ef} {df}"
        );
    }
    assert!(split, "the path no longer crosses the split");
}

#[test]
fn an_overlap_near_both_sides_of_a_sharp_corner_is_found_from_each() {
    // Two n = 50 halves (t = 0.2) of a packing that stalled past jamming: b's end lies
    // about as near to a's line on either side of a's corner. The search kept one
    // candidate segment of a's one smooth piece, the nearer by the polyline; a 1e-9
    // move swapped it, the projection from it stopped on its own side of the corner,
    // and the energy jumped by 46 % (a patch grew from length 0.047 to 0.085). Every
    // basin of a bent piece is now searched: the energy is continuous and equals that of
    // the fine sampling, and forces are −∇U.
    let coarse = Shape::sesp(50.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let fine = coarse.with_tolerance(1e-5).unwrap();
    let pb = Pose::new(
        3.162_475_679_411_893_6,
        1.982_637_620_266_264,
        4.139_117_061_618_291,
    );
    let at = |dy: f64| {
        Pose::new(
            3.735_887_580_827_231_6,
            1.375_386_167_742_887_4 + dy,
            -0.562_952_775_001_855_1,
        )
    };
    let (e0, _, _) = totals(&coarse, &at(0.0), &coarse, &pb);
    let (e1, _, _) = totals(&coarse, &at(1e-9), &coarse, &pb);
    let (ef, _, _) = totals(&fine, &at(0.0), &fine, &pb);
    assert!((e1 - e0).abs() < 1e-4 * e0, "jump {e0} → {e1}");
    assert!((e0 - ef).abs() < 1e-3 * ef, "coarse {e0} against fine {ef}");
    check("n = 50 corner", &coarse, &at(0.0), &coarse, &pb, 1e-4);
}

#[test]
fn a_foot_that_jumps_across_a_bent_piece_splits_the_integral() {
    // Two n = 50 halves (t = 0.2) of a 64-body packing at φ = 0.43. Along a's line near
    // its end, b's nearest point jumps from one side of b's corner to the other within
    // one Gauss interval: both sides are one smooth piece, so the feature did not
    // change, the interval was not split, and the force's integrand (depth × the unit
    // vector to the foot) jumped between nodes. The energy was right, its gradient was
    // not (F_y 8 % and τ_b 2 % off −∇U), and L-BFGS's line search failed on the
    // mismatch. A jump of the foot between basins of one piece now splits the interval
    // as a change of feature does.
    let coarse = Shape::sesp(50.0, PI, 0.2, None, 1.0, Some(1e-5))
        .unwrap()
        .with_tolerance(1e-3)
        .unwrap();
    let fine = Shape::sesp(50.0, PI, 0.2, None, 1.0, Some(1e-5)).unwrap();
    let pa = Pose::new(
        5.163_384_789_205_669,
        3.913_771_889_661_918,
        0.322_195_828_694_143_87,
    );
    let pb = Pose::new(
        3.733_527_032_837_778_8,
        5.137_222_815_835_384_5,
        3.680_954_933_638_607_6,
    );
    let (e, _, _) = totals(&coarse, &pa, &coarse, &pb);
    let (ef, _, _) = totals(&fine, &pa, &fine, &pb);
    assert!((e - ef).abs() < 1e-6 * ef, "coarse {e} against fine {ef}");
    check("n = 50 foot jump", &coarse, &pa, &coarse, &pb, 1e-5);
    check("n = 50 foot jump, fine", &fine, &pa, &fine, &pb, 1e-5);
}

#[test]
fn a_tip_near_a_corners_axis_sees_both_sides_of_the_corner() {
    // Two n = 8 halves (t = 0.2) of a 64-body packing that stalled at φ = 0.44 (after a
    // change in the last bits of the curve's powers). a's tip lies near the axis of b's
    // corner, where the distance to b has two equal minima three segments apart. One
    // candidate per eight segments of b kept only the nearer hit's side; the Gauss nodes
    // along a's tip segment, warm-started there, stayed on it after the other side had
    // become nearer, and where the nearest hit changed sides (a 2e-8 move of b) the
    // energy jumped by 0.3 % (the force 10x off −∇U by central differences). Every local
    // minimum of the polyline distance is now a candidate.
    let shape = Shape::sesp(8.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let pa = Pose::new(
        8.735_655_487_757_555,
        1.449_951_633_000_523_8,
        2.863_715_602_254_195,
    );
    let at = |dx: f64| {
        Pose::new(
            9.418_190_621_265_794 + dx,
            1.026_955_225_911_036_8,
            6.010_506_401_617_358,
        )
    };
    let (e0, f0, _) = totals(&shape, &pa, &shape, &at(0.0));
    for dx in [-2e-8, 2e-8] {
        // the energy changes by the force's work, not by a jump
        let (e1, _, _) = totals(&shape, &pa, &shape, &at(dx));
        let work = -f0[0] * dx;
        assert!(
            (e1 - e0 - work).abs() < 1e-6 * e0,
            "E {e0} → {e1} at dx = {dx}, work {work}"
        );
    }
    check(
        "n = 8 tip near a corner's axis",
        &shape,
        &pa,
        &shape,
        &at(0.0),
        1e-5,
    );
}

#[test]
fn a_squircle_side_against_a_corner_is_integrated_without_false_splits() {
    // Two n = 8 halves (t = 0.2) of a 64-body packing that stalled at φ = 0.441. Along
    // a's side the nearest point of b's corner slides over many short segments of b's
    // polyline. Taking a slide of more than a few segments for a change of basin split
    // the span there, a 2.5e-10 move changed the splits, the energy jumped by 0.27 %
    // and no relaxer reached rest. Spans are split only where the nearest feature
    // changes: the energy is continuous and equals that of the fine sampling.
    let coarse = Shape::sesp(8.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let fine = coarse.with_tolerance(1e-5).unwrap();
    let pb = Pose::new(
        -0.188_980_349_648_332,
        0.418_703_118_367_362_35,
        2.465_773_577_085_969,
    );
    let at = |dx: f64| {
        Pose::new(
            0.558_441_419_329_248_8 + dx,
            0.109_410_087_338_789_01,
            5.607_379_024_178_542,
        )
    };
    let (e0, _, _) = totals(&coarse, &at(0.0), &coarse, &pb);
    let (ef, _, _) = totals(&fine, &at(0.0), &fine, &pb);
    for dx in [-2.5e-10, 2.5e-10, 1e-9] {
        let (e1, _, _) = totals(&coarse, &at(dx), &coarse, &pb);
        assert!((e1 - e0).abs() < 1e-5 * e0, "jump {e0} → {e1} at dx = {dx}");
    }
    assert!((e0 - ef).abs() < 1e-3 * ef, "coarse {e0} against fine {ef}");
    check(
        "n = 8 side on corner",
        &coarse,
        &at(0.0),
        &coarse,
        &pb,
        1e-4,
    );
}

#[test]
fn a_force_across_a_change_of_nearest_feature_has_no_sawtooth() {
    // Two n = 50 half-shapes (t = 0.2) whose centre lines cross: along each line the
    // nearest feature of the other changes side at the crossing, where the depth's
    // slope and the force's integrand flip. The bracket around the change was bisected
    // 24 times and its gap integrated by the trapezoid rule: as b slid by 5e-9 the
    // bisection's grid slid past the change and the net force on b wobbled by 2e-4 of
    // itself, a sawtooth of period ~1e-8 (the noise floor of stalled n = 50 packings).
    // Along 3e-7 of sliding the force must now follow a straight line to 1e-8 of itself.
    let shape = sesp(50.0, PI, 0.2);
    let pa = Pose::new(2.0, 2.0, 0.0);
    let at = |dx: f64| Pose::new(2.3 + dx, 3.12, 0.4);
    let fx: Vec<f64> = (0..60)
        .map(|k| totals(&shape, &pa, &shape, &at(5e-9 * k as f64)).1[0])
        .collect();
    let slope = (fx[59] - fx[0]) / 59.0;
    let wobble = fx
        .iter()
        .enumerate()
        .map(|(k, f)| (f - fx[0] - slope * k as f64).abs())
        .fold(0.0, f64::max);
    assert!(fx[0].abs() > 1e-7, "no force: {}", fx[0]);
    assert!(
        wobble <= 1e-8 * fx[0].abs(),
        "force wobbles by {wobble:.3e} of {:.3e}",
        fx[0]
    );
    check(
        "n = 50 corner across arms",
        &shape,
        &pa,
        &shape,
        &at(0.0),
        1e-5,
    );
}

#[test]
fn a_steep_fall_into_a_flat_tail_is_integrated_to_its_gradient() {
    // Two n = 50 half-shapes (t = 0.2) of a 64-body packing that stalled at φ = 0.43:
    // along b's first segment the depth falls from 4.2e-3 at b's tip with slope −1
    // into a tail within ±1e-5 of zero (a's face lying almost flat beyond the tip), and
    // the root the span ends at wanders along the tail as b moves. One Gauss interval
    // over tip and tail had the energy 3 % low, with an error that moved with the
    // poses: −∂U/∂y_b was −6.3e-4 against the law's −1.1e-5, every L-BFGS step uphill.
    // Split at the linear model's root from the tip, the force is −∇U again and the
    // energy moves smoothly as b slides along the tail.
    let shape = sesp(50.0, PI, 0.2);
    let pa = Pose::new(
        7.813_211_559_744_805,
        6.352_893_879_789_486_5,
        -0.087_462_069_238_002_05,
    );
    let at = |dy: f64| {
        Pose::new(
            7.029_349_895_980_935,
            6.622_385_623_750_493 + dy,
            3.054_323_887_997_771,
        )
    };
    check(
        "n = 50 tip on a flat tail",
        &shape,
        &pa,
        &shape,
        &at(0.0),
        1e-5,
    );
    let energy: Vec<f64> = (-6..=6)
        .map(|k| totals(&shape, &pa, &shape, &at(2e-6 * k as f64)).0)
        .collect();
    let steps = (energy.len() - 1) as f64;
    let (first, last) = (energy[0], energy[energy.len() - 1]);
    for (k, e) in energy.iter().enumerate() {
        let line = first + (last - first) * k as f64 / steps;
        assert!(
            (e - line).abs() < 1e-4 * e,
            "step {k}: {e} off the line {line}"
        );
    }
}
