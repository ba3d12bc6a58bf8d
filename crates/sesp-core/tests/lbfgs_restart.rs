//! An L-BFGS relaxation whose curvature history goes stale is restarted, not stalled.
//!
//! The state: 24 half-shapes of n = 50 (sharp corners, long straight sides) just past
//! their jamming onset, as `sesp.pack` (seed 1) had them after an affine compression
//! step (tests/data/lbfgs_restart_n50.txt). With the packing protocol's settings,
//! L-BFGS crept here: over a stall window its energy stayed flat and its residual did
//! not fall, and the state was reported stalled after 6000 steps, although a fresh
//! L-BFGS started from that stalled state reached rest in 172. The relaxer now meets a
//! stall by forgetting its history; the state must reach rest by the force criterion.

use sesp_core::dynamics::{relax, RelaxSpec, Relaxer, System};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};

/// Box and poses of the fixture.
fn state() -> (PeriodicBox, Vec<Pose>) {
    let text = include_str!("data/lbfgs_restart_n50.txt");
    let mut rows = text.lines().filter(|l| !l.starts_with('#')).map(|l| {
        l.split_whitespace()
            .map(|x| x.parse::<f64>().unwrap())
            .collect::<Vec<_>>()
    });
    let side = rows.next().unwrap();
    let pbox = PeriodicBox::new(side[0], side[1]).unwrap();
    let poses = rows.map(|v| Pose::new(v[0], v[1], v[2])).collect();
    (pbox, poses)
}

#[test]
fn a_stale_history_is_restarted_and_the_state_reaches_rest() {
    let thickness = 0.2;
    let shapes =
        [Shape::sesp(50.0, std::f64::consts::PI, thickness, None, 1.0, Some(1e-3)).unwrap()];
    let (pbox, poses) = state();
    assert_eq!(poses.len(), 24);
    let species = vec![0u32; poses.len()];
    // L-BFGS with masses starts from a better-scaled step and needs no restart here;
    // it must reach the same kind of rest
    for relaxer in [Relaxer::Lbfgs, Relaxer::LbfgsMass, Relaxer::LbfgsNetwork] {
        let mut sys = System {
            shapes: &shapes,
            species: &species,
            poses: poses.clone(),
            pbox,
        };
        // sesp.pack's settings for this shape: moves of 5 % of t, touching below
        // 1e-9 t, unjammed below 1 % of the onset pressure 1e-7
        let spec = RelaxSpec {
            stiffness: 1.0,
            tolerance: 1e-4,
            max_steps: 200_000,
            max_move: 0.05 * thickness,
            rest_depth: 1e-9 * thickness,
            rest_pressure: 1e-9,
            dt_factor: 1.0,
            stall_window: 2000,
            relaxer,
            friction: 0.0,
        };
        let out = relax(&mut sys, &spec).unwrap();
        assert!(
            out.converged && !out.stalled,
            "{relaxer:?}: steps {}, converged {}, stalled {}",
            out.steps,
            out.converged,
            out.stalled
        );
        // jammed, not a state that merely shed its overlaps
        assert!(out.contacts >= 24, "{relaxer:?}: contacts {}", out.contacts);
    }
}
