//! The bisection keeps a trial found crossing by an increment of at most 2 × precision;
//! when the probe half-way to it does not cross, that trial is the transition's state
//! (its row, its frame) instead of the same φ relaxed again from the probe, and a run
//! stopped while it is kept resumes to the uninterrupted run. Where the first jammed
//! trial is already past `rcp_overlap` (stiff contacts jam within one step), the onset
//! is bisected finer than `precision` and found at rest, at or below RCP.

mod common;

use common::timeless;
use sesp_core::dynamics::{resume, start, PackSpec, Packing, ONSET_REFINEMENT};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::Unwatched;

/// The shared settings with increments of 0.04 and no frames. (The relaxation's
/// unjammed early stop, 1 % of `onset_pressure`, the compression sets itself.)
fn spec() -> PackSpec {
    let mut s = common::spec();
    s.phi_step = 0.04;
    s.frame_every = 0.0;
    s
}

/// 30 bidisperse disks (1 : 1.4) dispersed at φ = 0.5.
fn system(seed: u64) -> (Vec<Shape>, Vec<u32>, Vec<Pose>, PeriodicBox) {
    common::disks(15, 0.5, seed)
}

/// The run, with the checkpoints at which a crossing trial was kept.
fn run(seed: u64) -> (Packing, Vec<Packing>) {
    let (shapes, species, poses, pbox) = system(seed);
    let spec = spec();
    let first = start(&shapes, &species, poses, pbox, &spec).unwrap();
    let mut kept = Vec::new();
    let full = resume(&shapes, &species, first, &spec, &mut Unwatched, &mut |p| {
        if p.top.is_some() {
            kept.push(p.clone());
        }
        true
    })
    .unwrap();
    (full, kept)
}

/// Seed 1 keeps one trial (the RLP and onset bracket of 30 disks); seeds 0, 2, 3 keep
/// none: their last probes crossed themselves.
const SEED: u64 = 1;

#[test]
fn a_kept_crossing_becomes_the_transitions_row_and_frame() {
    let (full, kept) = run(SEED);
    assert!(!kept.is_empty(), "no trial was kept");
    for k in kept {
        let top = k.top.as_ref().unwrap();
        let n = k.rows.len();
        match full.rows.get(n) {
            // the kept trial went too deep: RCP is the probe, the last accepted state
            None => assert_eq!(full.rcp.as_ref(), Some(&k.last)),
            Some(next) => {
                // the same relaxation, not the same φ relaxed again from the probe
                assert_eq!(next.phi, top.frame.phi);
                assert_eq!(next.steps, top.row.steps);
                assert_eq!(next.pressure.to_bits(), top.row.pressure.to_bits());
                let frames = [&full.onset, &full.rlp];
                assert!(frames.iter().any(|f| f.as_ref() == Some(&top.frame)));
            }
        }
    }
}

#[test]
fn a_run_stopped_while_a_crossing_is_kept_resumes_exactly() {
    let (full, kept) = run(SEED);
    let (shapes, species, poses, pbox) = system(SEED);
    let spec = spec();
    for k in kept {
        let stop = k.rows.len() as u64;
        let mut until = |done: u64, _: u64, _: f64| done < stop;
        let first = start(&shapes, &species, poses.clone(), pbox, &spec).unwrap();
        let part = resume(&shapes, &species, first, &spec, &mut until, &mut |_| true).unwrap();
        assert!(part.interrupted && part.top.is_some());
        let read = Packing::from_bytes(&part.to_bytes()).unwrap();
        assert_eq!(read, part);
        let done = resume(&shapes, &species, read, &spec, &mut Unwatched, &mut |_| {
            true
        })
        .unwrap();
        assert_eq!(timeless(done), timeless(full.clone()));
    }
}

/// Without the finer bisection this run loses its onset: its first jammed trial is
/// already deeper than the RCP overlap.
#[test]
fn an_onset_within_a_step_of_rcp_is_still_found() {
    // 30 bidisperse disks; an RCP overlap so small that a state one `precision` past
    // jamming (overlaps ~ 0.5 × 1e-3 / 0.84 of a diameter) is already too deep
    let (shapes, species, poses, pbox) = common::disks(15, 0.5, 1);
    let mut spec = common::spec();
    spec.phi_step = 0.04;
    spec.frame_every = 0.0;
    spec.rcp_overlap = 1e-4;
    let first = start(&shapes, &species, poses, pbox, &spec).unwrap();
    let run = resume(&shapes, &species, first, &spec, &mut Unwatched, &mut |_| {
        true
    })
    .unwrap();
    let onset = run.onset.as_ref().expect("the onset is found");
    let rcp = run.rcp.as_ref().expect("RCP is found");
    assert!(
        onset.phi <= rcp.phi,
        "onset {} above RCP {}",
        onset.phi,
        rcp.phi
    );
    let row = run.rows.iter().find(|r| r.phi == onset.phi).unwrap();
    assert!(row.converged && row.jammed && row.max_overlap <= spec.rcp_overlap);
    // found by a step finer than `precision` (and no finer than the refinement allows)
    let steps: Vec<f64> = run.rows.windows(2).map(|w| w[1].phi - w[0].phi).collect();
    let finest = steps.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(finest < spec.precision, "finest step {finest}");
    assert!(
        finest >= spec.precision / ONSET_REFINEMENT - 1e-12,
        "finest step {finest}"
    );
}

/// Past the onset the increment restarts from the bisection's last and doubles after
/// every accepted state: RCP is a few `precision` above the onset, and a jammed state
/// compressed by `phi_step` at once would relax only to be found too deep.
#[test]
fn past_the_onset_the_increment_gallops_up_from_the_last_bisection_step() {
    let (full, _) = run(SEED);
    let spec = spec();
    let onset = full.onset.as_ref().expect("the onset is found").phi;
    let past: Vec<f64> = full
        .rows
        .iter()
        .map(|r| r.phi)
        .filter(|&phi| phi >= onset)
        .collect();
    let steps: Vec<f64> = past.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(steps.len() >= 2, "steps past the onset: {steps:?}");
    assert!(
        steps[0] <= spec.precision + 1e-12,
        "first step past the onset {}",
        steps[0]
    );
    assert!(
        (steps[1] - 2.0 * steps[0]).abs() < 1e-12,
        "steps past the onset {steps:?}"
    );
}
