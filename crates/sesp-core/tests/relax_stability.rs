//! Stability of a relaxation step by step, on the hard shapes of issue #5: n = 0.5
//! stars (cusps) and n = 50 near-squares (corners) piled into deep overlaps. The
//! relaxation is deterministic, so the state after k steps is `relax` with
//! `max_steps = k`; consecutive states show every step. Asserted: nothing goes
//! non-finite, the overdamped energy never rises, no point of any body moves more
//! than `max_move` in one step (FIRE too), and nobody is thrown.
//!
//! What it also shows: under the elastic-foundation law a crossing of two thick centre
//! lines costs an energy that depends on the crossing angle, not on where the crossing
//! sits, so the pile's crossings push against each other along flat directions. FIRE
//! and L-BFGS reach rest there (energy 0.0287 → 0.0154 in 246–320 steps); the
//! overdamped relaxer and FIRE with masses stall (energy ≈ 0.018), and a stalled
//! relaxation is reported as not at rest. The packing protocol starts from a dispersion
//! with no overlap for this reason.

mod common;

use sesp_core::dynamics::{relax, RelaxSpec, Relaxer, System};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};

fn spec(relaxer: Relaxer, max_steps: u64) -> RelaxSpec {
    RelaxSpec {
        max_steps,
        max_move: 0.01,
        rest_depth: 1e-9,
        stall_window: 40,
        relaxer,
        ..common::spec().relax
    }
}

/// Four bodies of each shape crowded around one point, turned every which way.
fn pile() -> Vec<Pose> {
    (0..8)
        .map(|k| {
            let a = k as f64 * 2.399_963; // golden angle: no two alike
            let r = 0.15 + 0.05 * (k % 4) as f64;
            Pose::new(4.0 + r * a.cos(), 4.0 + r * a.sin(), 0.7 * k as f64)
        })
        .collect()
}

fn largest_point_move(a: &[Pose], b: &[Pose], shapes: &[Shape], species: &[u32]) -> f64 {
    a.iter()
        .zip(b)
        .zip(species)
        .map(|((p, q), &s)| {
            let turn = (q.angle - p.angle).abs() * shapes[s as usize].bounding_radius();
            (q.x - p.x).hypot(q.y - p.y) + turn
        })
        .fold(0.0, f64::max)
}

#[test]
fn cusps_and_corners_in_deep_contact_relax_step_by_step() {
    let shapes = [
        Shape::sesp(0.5, 0.0, 0.1, None, 1.0, Some(1e-3)).unwrap(),
        Shape::sesp(50.0, 0.0, 0.1, None, 1.0, Some(1e-3)).unwrap(),
    ];
    let species: Vec<u32> = (0..8).map(|k| k % 2).collect();
    let pbox = PeriodicBox::new(8.0, 8.0).unwrap();
    for relaxer in [
        Relaxer::Overdamped,
        Relaxer::Fire,
        Relaxer::FireMass,
        Relaxer::Lbfgs,
        Relaxer::LbfgsMass,
    ] {
        let run = |steps: u64| {
            let mut sys = System {
                shapes: &shapes,
                species: &species,
                poses: pile(),
                pbox,
            };
            let out = relax(&mut sys, &spec(relaxer, steps)).unwrap();
            (sys.poses, out)
        };
        let mut before = (pile(), f64::INFINITY);
        for steps in 1..=10u64 {
            let (poses, out) = run(steps);
            let e = out.forces.energy;
            assert!(e.is_finite(), "{relaxer:?} step {steps}");
            assert!(poses
                .iter()
                .all(|p| p.x.is_finite() && p.y.is_finite() && p.angle.is_finite()));
            let moved = largest_point_move(&before.0, &poses, &shapes, &species);
            // the cap bounds the exact displacement of the centre-line points; the
            // bound used here (|Δx| + |Δθ| R) is looser, so allow its slack
            assert!(
                moved <= 0.01 * 1.5 + 1e-12,
                "{relaxer:?} step {steps}: moved {moved}"
            );
            if relaxer == Relaxer::Overdamped {
                assert!(
                    e <= before.1 * (1.0 + 1e-12),
                    "step {steps}: energy {e} after {}",
                    before.1
                );
            }
            before = (poses, e);
        }
        // The end: at rest by the force criterion or stalled (the pile may stay
        // crossed, see above), never both; finite, lower in energy than the start,
        // and nobody thrown.
        let (_, first) = run(1);
        let (poses, out) = run(400);
        eprintln!(
            "{relaxer:?}: {} steps, stalled {}, converged {}, energy {} from {}",
            out.steps, out.stalled, out.converged, out.forces.energy, first.forces.energy
        );
        assert!(out.converged != out.stalled, "{relaxer:?}");
        assert!(out.forces.energy.is_finite(), "{relaxer:?}");
        assert!(out.forces.energy <= first.forces.energy, "{relaxer:?}");
        assert!(
            poses.iter().all(|p| (p.x - 4.0).hypot(p.y - 4.0) < 1.0),
            "{relaxer:?}: a body was thrown"
        );
    }
}
