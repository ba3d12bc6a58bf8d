//! A compression stopped after any increment, written to bytes, read back and resumed
//! gives the uninterrupted run (wall times aside): the checkpoint holds all its state.

mod common;

use common::{spec, timeless};
use sesp_core::dynamics::{pack, resume, PackSpec, Packing, Until};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::Unwatched;

/// 24 bidisperse disks (1 : 1.4) dispersed at φ = 0.4.
fn start() -> (Vec<Shape>, Vec<u32>, Vec<Pose>, PeriodicBox) {
    common::disks(12, 0.4, 3)
}

#[test]
fn a_resumed_run_is_the_uninterrupted_run() {
    resumes_exactly(spec());
}

#[test]
fn a_resumed_frictional_run_is_the_uninterrupted_run() {
    // the tangential springs are part of the state a checkpoint must carry
    let mut spec = spec();
    spec.relax.friction = 0.5;
    resumes_exactly(spec);
}

fn resumes_exactly(spec: PackSpec) {
    let (shapes, species, poses, pbox) = start();
    let full = pack(
        &shapes,
        &species,
        poses.clone(),
        pbox,
        &spec,
        &mut Unwatched,
    )
    .unwrap();
    assert!(full.rcp.is_some() && full.onset.is_some() && !full.frames.is_empty());
    let springs = full.last.springs.len();
    assert_eq!(springs > 0, spec.relax.friction > 0.0, "{springs} springs");
    let n = full.rows.len();
    assert!(n > 8, "{n} rows");
    for stop in [2, 3, n / 2, n - 1] {
        let mut until = |done: u64, _: u64, _: f64| done < stop as u64;
        let part = pack(&shapes, &species, poses.clone(), pbox, &spec, &mut until).unwrap();
        assert!(part.interrupted && part.rows.len() == stop);
        let read = Packing::from_bytes(&part.to_bytes()).unwrap();
        assert_eq!(read, part);
        let mut seen = Vec::new();
        let done = resume(&shapes, &species, read, &spec, &mut Unwatched, &mut |p| {
            seen.push(p.rows.len());
            true
        })
        .unwrap();
        assert!(!done.interrupted);
        // one checkpoint per accepted increment, then the end
        let expect: Vec<usize> = (stop + 1..=n).chain([n]).collect();
        assert_eq!(seen, expect, "stopped after {stop}");
        assert_eq!(
            timeless(done),
            timeless(full.clone()),
            "stopped after {stop}"
        );
    }
}

#[test]
fn a_finished_run_resumes_to_itself() {
    let (shapes, species, poses, pbox) = start();
    let spec = spec();
    let full = pack(&shapes, &species, poses, pbox, &spec, &mut Unwatched).unwrap();
    let again = resume(
        &shapes,
        &species,
        full.clone(),
        &spec,
        &mut Unwatched,
        &mut |_| true,
    );
    assert_eq!(again.unwrap(), full);
}

#[test]
fn damaged_or_foreign_checkpoints_are_refused() {
    let (shapes, species, poses, pbox) = start();
    let mut until = |done: u64, _: u64, _: f64| done < 2;
    let part = pack(&shapes, &species, poses, pbox, &spec(), &mut until).unwrap();
    let bytes = part.to_bytes();
    for bad in [&b"not a checkpoint"[..], &bytes[..bytes.len() / 2]] {
        let e = Packing::from_bytes(bad).unwrap_err().to_string();
        assert!(e.contains("checkpoint"), "{e}");
    }
    // a checkpoint of other bodies is refused by resume, not run
    let e = resume(
        &shapes,
        &species[1..],
        part,
        &spec(),
        &mut Unwatched,
        &mut |_| true,
    );
    assert!(e.unwrap_err().to_string().contains("species"));
}

#[test]
fn a_run_until_a_transition_is_the_full_run_cut_there() {
    let (shapes, species, poses, pbox) = start();
    let full = timeless(
        pack(
            &shapes,
            &species,
            poses.clone(),
            pbox,
            &spec(),
            &mut Unwatched,
        )
        .unwrap(),
    );
    let onset = full.onset.clone().expect("24 disks jam");
    let rlp = full
        .rlp
        .clone()
        .expect("frictionless disks span at the onset");
    for (until, at) in [(Until::Onset, onset.phi), (Until::Rlp, rlp.phi)] {
        let cut = timeless(
            pack(
                &shapes,
                &species,
                poses.clone(),
                pbox,
                &PackSpec { until, ..spec() },
                &mut Unwatched,
            )
            .unwrap(),
        );
        // the rows up to the transition, bit for bit, and nothing after it
        let k = full.rows.iter().position(|r| r.phi == at).unwrap();
        assert_eq!(cut.rows, full.rows[..=k], "{until:?}");
        assert_eq!(cut.last.phi, at);
        assert!(
            cut.rcp.is_none() && cut.rows.len() < full.rows.len(),
            "{until:?}"
        );
    }
    // RLP needs the rigidity analysis
    let spec = PackSpec {
        until: Until::Rlp,
        rigidity: false,
        ..spec()
    };
    let e = pack(&shapes, &species, poses, pbox, &spec, &mut Unwatched).unwrap_err();
    assert!(e.to_string().contains("until"), "{e}");
}
