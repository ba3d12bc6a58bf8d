//! Rods pressed side by side and end to end reach rest. Under point contacts a rod
//! pressed along another rod's side had no single deepest point, the energy was kinked
//! at its minimum and no state balanced its torques; the elastic-foundation law
//! integrates the overlap along the whole side, so a compressed crystal of rods is a
//! smooth minimum that FIRE and L-BFGS both reach.
//!
//! The crystal: staggered rows of horizontal rods in a periodic box smaller than the
//! touching crystal, so that every side contact is 2 % of t deep and every end contact
//! 1 %. Each rod then touches its two end neighbours and two rods above and two below
//! (three patches per rod). The bodies start turned and shifted a little, so the
//! relaxers have work to do. (A crystal with gaps between the rods' ends is unjammed:
//! it sheds its last overlaps only algebraically and is no test of rest. Rods of
//! spine 0.6 buckle under the end compression: their crystal is a saddle, and the
//! relaxers leave it for a rest state with turned rods and fewer contacts.)

mod common;

use sesp_core::dynamics::{relax, RelaxSpec, Relaxer, System};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};

const SPINE: f64 = 1.5;
const THICKNESS: f64 = 0.4;
const ROWS: usize = 10;
const PER_ROW: usize = 4;
const SIDE_DEPTH: f64 = 0.02 * THICKNESS;
const END_DEPTH: f64 = 0.01 * THICKNESS;

fn spec(relaxer: Relaxer) -> RelaxSpec {
    RelaxSpec {
        max_steps: 50_000,
        rest_depth: 1e-12,
        relaxer,
        ..common::spec().relax
    }
}

/// The staggered crystal, every body nudged by up to 1e-3 in position and angle.
fn crystal() -> (Vec<Pose>, PeriodicBox) {
    let pitch = SPINE + THICKNESS - END_DEPTH;
    let rise = THICKNESS - SIDE_DEPTH;
    let pbox = PeriodicBox::new(PER_ROW as f64 * pitch, ROWS as f64 * rise).unwrap();
    let poses = (0..ROWS * PER_ROW)
        .map(|k| {
            let (row, col) = (k / PER_ROW, k % PER_ROW);
            let stagger = if row % 2 == 1 { 0.5 * pitch } else { 0.0 };
            let nudge = (k as f64 * 2.399_963).sin(); // golden angle: no two alike
            Pose::new(
                (col as f64 + 0.5) * pitch + stagger + 1e-3 * nudge,
                (row as f64 + 0.5) * rise - 1e-3 * nudge,
                1e-3 * (k as f64 * 1.3).cos(),
            )
        })
        .collect();
    (poses, pbox)
}

#[test]
fn parallel_rods_pressed_together_relax_to_rest() {
    let shapes = [Shape::rod(SPINE, THICKNESS).unwrap()];
    let species = vec![0u32; ROWS * PER_ROW];
    for relaxer in [Relaxer::Fire, Relaxer::Lbfgs] {
        let (poses, pbox) = crystal();
        let mut sys = System {
            shapes: &shapes,
            species: &species,
            poses,
            pbox,
        };
        let out = relax(&mut sys, &spec(relaxer)).unwrap();
        let turn = sys.poses.iter().map(|p| p.angle.abs()).fold(0.0, f64::max);
        eprintln!(
            "{relaxer:?}: {} steps, {} patches, largest turn {turn:.2e}, energy {:.3e}",
            out.steps, out.contacts, out.forces.energy
        );
        assert!(out.converged && !out.stalled, "{relaxer:?}: {out:?}");
        // two end neighbours and four side neighbours per rod, each pair counted once
        assert_eq!(out.contacts, 3 * ROWS * PER_ROW, "{relaxer:?}");
        // the compressed crystal is the minimum: the rods take back (at least 90 % of)
        // their 1e-3 turn
        assert!(turn < 1e-4, "{relaxer:?}: largest turn {turn}");
    }
}
