//! Fuzzing the shape constructor and the pair queries (issue #9): no panic, whatever the
//! input, in a large budget. Outside CI (`#[ignore]`); run with
//!
//! ```text
//! SESP_FUZZ_CASES=1000000 cargo test --release -p sesp-core --test fuzz -- --ignored --nocapture
//! ```
//!
//! Inputs mix the valid ranges with their edges and with anything an f64 can hold
//! (NaN, ±∞, subnormals, ±1e300): a constructor must answer `Ok` or `Err`, a query on
//! valid shapes a finite answer for finite poses and no panic for any pose.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use sesp_core::geometry::{contacts, distance, overlaps, PeriodicBox, Pose, Shape};
use std::cell::Cell;
use std::f64::consts::TAU;

fn cases() -> u32 {
    std::env::var("SESP_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000)
}

/// A real drawn mostly from `lo..hi`, sometimes from its edges or anything at all.
fn real(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => lo..hi,
        1 => prop_oneof![Just(lo), Just(hi), Just(0.0), Just(-0.0), Just(f64::MIN_POSITIVE)],
        1 => proptest::num::f64::ANY,
    ]
}

fn runner() -> TestRunner {
    TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    })
}

#[test]
#[ignore = "fuzzing budget: run by hand, see the module docs"]
fn constructor_never_panics() {
    let strategy = (
        real(0.0, 200.0),
        real(0.0, TAU),
        real(0.0, 2.5),
        real(0.0, 20.0),
        // valid tolerances below 1e-3 only cost time (the union is ~ t·V²): drawn from
        // the cheap range, with anything outside the valid one
        prop_oneof![
            Just(None),
            real(1e-3, 1e-1)
                .prop_filter("cheap", |t| !(1e-7..1e-3).contains(t))
                .prop_map(Some)
        ],
    );
    let (ok, err) = (Cell::new(0u64), Cell::new(0u64));
    runner()
        .run(&strategy, |(n, psi, t, aspect, tol)| {
            match Shape::sesp(n, psi, t, None, aspect, tol.or(Some(1e-2))) {
                Ok(s) => {
                    ok.set(ok.get() + 1);
                    prop_assert!(s.area().is_finite() && s.area() > 0.0, "{n} {psi} {t}");
                }
                Err(_) => err.set(err.get() + 1),
            }
            Ok(())
        })
        .unwrap();
    let (ok, err) = (ok.get(), err.get());
    println!("constructor: {} cases, {ok} shapes, {err} errors", ok + err);
}

#[test]
#[ignore = "fuzzing budget: run by hand, see the module docs"]
fn pair_queries_never_panic() {
    // a pool of valid shapes, extremes included, so each case is a query, not a build
    let mut pool = vec![Shape::disk(0.5).unwrap(), Shape::rod(1.0, 0.1).unwrap()];
    for n in [0.3, 0.5, 1.0, 2.0, 8.0, 60.0] {
        for psi in [0.0, 1e-9, 1.0, std::f64::consts::PI, 6.0, TAU - 1e-6] {
            for t in [1e-4, 0.1, 0.9] {
                pool.push(Shape::sesp(n, psi, t, None, 1.0, Some(1e-3)).unwrap());
            }
        }
    }
    let pose = || {
        (real(-3.0, 3.0), real(-3.0, 3.0), real(-10.0, 10.0))
            .prop_map(|(x, y, a)| Pose::new(x, y, a))
    };
    let far = (-1e7f64..1e7, -1e7f64..1e7, 0.0f64..TAU).prop_map(|(x, y, a)| Pose::new(x, y, a));
    let strategy = (
        0..pool.len(),
        0..pool.len(),
        prop_oneof![4 => pose(), 1 => far],
        pose(),
        any::<bool>(),
    );
    let pbox = PeriodicBox::new(13.0, 11.0).unwrap();
    let (n, hits) = (Cell::new(0u64), Cell::new(0u64));
    runner()
        .run(&strategy, |(i, j, pa, pb, periodic)| {
            n.set(n.get() + 1);
            let (a, b) = (&pool[i], &pool[j]);
            let bx = periodic.then_some(&pbox);
            let finite = [pa.x, pa.y, pa.angle, pb.x, pb.y, pb.angle]
                .iter()
                .all(|v| v.is_finite());
            let d = distance(a, &pa, b, &pb, bx);
            let o = overlaps(a, &pa, b, &pb, bx);
            let c = contacts(a, &pa, b, &pb, bx);
            if finite && (periodic || (pa.x - pb.x).abs() + (pa.y - pb.y).abs() < 1e6) {
                let d = d.unwrap();
                prop_assert!(d.is_finite(), "{i} {j} {pa:?} {pb:?}");
                if o.unwrap() {
                    hits.set(hits.get() + 1);
                }
                for k in c.unwrap() {
                    prop_assert!(k.depth.is_finite() && k.normal[0].is_finite());
                }
            }
            Ok(())
        })
        .unwrap();
    println!(
        "pair queries: {} cases, {} overlapping",
        n.get(),
        hits.get()
    );
}
