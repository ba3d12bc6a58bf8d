//! A bisection trial that will be reverted is judged before rest
//! ([`PackSpec::early_verdict`]) and a Ctrl-C is heard inside a relaxation
//! ([`Monitor::keep_going`]). On these systems early verdicts change no result: the
//! rows, the transitions and their frames are those of the run that relaxes every trial
//! to rest (only `rejected_steps` shrink). That is not so everywhere (64 n = 1
//! half-shapes take another path), so they are off by default. A run stopped inside a
//! relaxation keeps its last accepted increment and resumes to the uninterrupted run.

mod common;

use common::timeless;
use sesp_core::dynamics::{pack, resume, PackSpec, Packing, Relaxer, POLL_STEPS};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::{Monitor, Unwatched};
use sesp_core::sampling::{rsa, RsaSpec};

type System = (Vec<Shape>, Vec<u32>, Vec<Pose>, PeriodicBox);

/// `count` bodies of `shape` dispersed at φ = `phi`.
fn dispersed(shape: Shape, count: u64, phi: f64, seed: u64) -> System {
    let side = (count as f64 * shape.area() / phi).sqrt();
    let pbox = PeriodicBox::new(side, side).unwrap();
    let shapes = vec![shape];
    let spec = RsaSpec {
        target_fraction: None,
        max_failures: 1_000_000,
        max_attempts: None,
        seed,
        counts: Some(vec![count]),
    };
    let r = rsa(&shapes, &pbox, &spec, &mut Unwatched).unwrap();
    (shapes, r.species, r.poses, pbox)
}

/// Bidisperse disks (FIRE) and half-shapes of n = 2 and n = 8 (L-BFGS, the default).
fn systems() -> Vec<(&'static str, System, PackSpec)> {
    let pi = std::f64::consts::PI;
    let mut lbfgs = common::spec();
    lbfgs.relax.relaxer = Relaxer::Lbfgs;
    lbfgs.relax.max_move = 0.01;
    lbfgs.frame_every = 0.0;
    let half = |n: f64| Shape::sesp(n, pi, 0.2, None, 1.0, Some(1e-3)).unwrap();
    vec![
        ("disks", common::disks(15, 0.5, 1), common::spec()),
        ("n = 2", dispersed(half(2.0), 16, 0.15, 1), lbfgs),
        ("n = 8", dispersed(half(8.0), 32, 0.15, 1), lbfgs),
    ]
}

/// The run without its rejected steps (and wall times): what an early verdict may change.
fn results(p: Packing) -> Packing {
    let mut p = timeless(p);
    for r in &mut p.rows {
        r.rejected_steps = 0;
    }
    if let Some(t) = &mut p.top {
        t.row.rejected_steps = 0;
    }
    p.rejected_steps = 0;
    p
}

fn rejected(p: &Packing) -> u64 {
    p.rows.iter().map(|r| r.rejected_steps).sum::<u64>() + p.rejected_steps
}

#[test]
fn early_verdicts_change_no_row_and_save_steps() {
    let mut saved = 0;
    for (name, (shapes, species, poses, pbox), spec) in systems() {
        let run = |early: bool| {
            let spec = PackSpec {
                early_verdict: early,
                ..spec
            };
            pack(
                &shapes,
                &species,
                poses.clone(),
                pbox,
                &spec,
                &mut Unwatched,
            )
            .unwrap()
        };
        let (full, early) = (run(false), run(true));
        assert!(full.onset.is_some() && full.rcp.is_some(), "{name}");
        let (all, fewer) = (rejected(&full), rejected(&early));
        assert!(fewer <= all, "{name}: {fewer} rejected steps > {all}");
        saved += all - fewer;
        let (early, full) = (results(early), results(full));
        let phis = |p: &Packing| p.rows.iter().map(|r| r.phi).collect::<Vec<_>>();
        assert_eq!(phis(&early), phis(&full), "{name}: the trials differ");
        assert!(early == full, "{name}: a row or frame differs");
    }
    assert!(saved > 0, "no early verdict was reached");
}

/// Says go on at every report and stops at its `stop`-th poll inside a relaxation.
struct CtrlC {
    polls: u64,
    stop: u64,
}

impl Monitor for CtrlC {
    fn update(&mut self, _: u64, _: u64, _: f64) -> bool {
        true
    }

    fn keep_going(&mut self) -> bool {
        self.polls += 1;
        self.polls < self.stop
    }
}

#[test]
fn a_stop_inside_a_relaxation_keeps_the_last_increment_and_resumes() {
    let (_, (shapes, species, poses, pbox), spec) = systems().remove(0);
    let full = pack(
        &shapes,
        &species,
        poses.clone(),
        pbox,
        &spec,
        &mut Unwatched,
    )
    .unwrap();
    let steps: u64 = full.rows.iter().map(|r| r.steps + r.rejected_steps).sum();
    let polls = steps / POLL_STEPS;
    assert!(polls > 10, "{steps} steps");
    for stop in [1, polls / 3, polls / 2] {
        let mut monitor = CtrlC { polls: 0, stop };
        let part = pack(&shapes, &species, poses.clone(), pbox, &spec, &mut monitor).unwrap();
        assert!(part.interrupted && part.rcp.is_none(), "stop {stop}");
        assert_eq!(monitor.polls, stop, "polled after the stop");
        let n = part.rows.len();
        assert_eq!(
            timeless(part.clone()).rows,
            timeless(full.clone()).rows[..n]
        );
        let read = Packing::from_bytes(&part.to_bytes()).unwrap();
        let done = resume(&shapes, &species, read, &spec, &mut Unwatched, &mut |_| {
            true
        })
        .unwrap();
        assert_eq!(timeless(done), timeless(full.clone()), "stop {stop}");
    }
}
