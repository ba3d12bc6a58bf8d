//! What the compression tests share: settings, a disk dispersion, and runs compared
//! without their wall times. Each test crate uses a part of it.
#![allow(dead_code)]

use sesp_core::dynamics::{PackSpec, Packing, RelaxSpec, Relaxer, Until};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::Unwatched;
use sesp_core::sampling::{rsa, RsaSpec};

/// Compression settings of the tests: frictionless FIRE, increments of 0.05 bisected
/// to 2e-3, rigidity on, a frame every 0.1.
pub fn spec() -> PackSpec {
    PackSpec {
        relax: RelaxSpec {
            stiffness: 1.0,
            tolerance: 1e-4,
            max_steps: 200_000,
            max_move: 0.025,
            rest_depth: 5e-10,
            rest_pressure: 0.0,
            dt_factor: 1.0,
            stall_window: 2000,
            relaxer: Relaxer::Fire,
            friction: 0.0,
        },
        phi_step: 0.05,
        precision: 2e-3,
        onset_pressure: 1e-7,
        rcp_overlap: 0.05,
        phi_max: 0.95,
        search_tolerance: 1e-3,
        rigidity: true,
        matrix_tol: None,
        frame_every: 0.1,
        until: Until::Rcp,
        early_verdict: false,
    }
}

/// `each` disks of radius 0.5 and `each` of 0.7 (1 : 1.4) dispersed at `phi`.
pub fn disks(each: u64, phi: f64, seed: u64) -> (Vec<Shape>, Vec<u32>, Vec<Pose>, PeriodicBox) {
    let shapes = vec![Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
    let area = each as f64 * (shapes[0].area() + shapes[1].area());
    let side = (area / phi).sqrt();
    let pbox = PeriodicBox::new(side, side).unwrap();
    let r = rsa(
        &shapes,
        &pbox,
        &RsaSpec {
            target_fraction: None,
            max_failures: 1_000_000,
            max_attempts: None,
            seed,
            counts: Some(vec![each, each]),
        },
        &mut Unwatched,
    )
    .unwrap();
    (shapes, r.species, r.poses, pbox)
}

/// The run without its wall times (its rows' and its kept trial's).
pub fn timeless(mut p: Packing) -> Packing {
    for r in &mut p.rows {
        r.seconds = 0.0;
    }
    if let Some(t) = &mut p.top {
        t.row.seconds = 0.0;
    }
    p
}
