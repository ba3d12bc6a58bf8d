//! Criterion group `rsa`: attempts per second of random sequential addition (serial by
//! nature) from an empty box, n = 2, ψ = π and disks, 50 000 attempts per iteration.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sesp_core::geometry::{PeriodicBox, Shape};
use sesp_core::sampling::streams::Unwatched;
use sesp_core::sampling::{rsa, RsaSpec};
use std::f64::consts::PI;

fn bench_rsa(c: &mut Criterion) {
    let mut g = c.benchmark_group("rsa");
    g.sample_size(10);
    let bx = PeriodicBox::new(40.0, 40.0).unwrap();
    let spec = RsaSpec {
        target_fraction: None,
        max_failures: u64::MAX,
        max_attempts: Some(50_000),
        seed: 1,
        counts: None,
    };
    for (label, shape) in [
        (
            "n=2/psi=pi",
            Shape::sesp(2.0, PI, 0.1, None, 1.0, None).unwrap(),
        ),
        ("disk", Shape::disk(0.5).unwrap()),
    ] {
        g.throughput(Throughput::Elements(50_000));
        g.bench_with_input(BenchmarkId::new(label, "box=40"), &shape, |b, s| {
            b.iter(|| rsa(std::slice::from_ref(s), &bx, &spec, &mut Unwatched).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench_rsa);
criterion_main!(benches);
