//! Criterion group `rigidity`: the (3, 3) pebble game with cluster decomposition on
//! random geometric contact graphs (bodies at unit density in a periodic square, mean
//! degree 9, 1–3 bars per contact, bars in random order), N ∈ {1000, 5000}; and the
//! rigidity-matrix method (dense SVD) on the same kind of graph with random contact
//! lines, N ∈ {100, 300, 600}.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use sesp_core::rigidity::{matrix_rigidity, pebble_game, FrameworkBar};

fn contact_graph(n: usize, degree: f64, seed: u64) -> Vec<[u32; 2]> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let side = (n as f64).sqrt();
    let pts: Vec<[f64; 2]> = (0..n)
        .map(|_| [rng.random::<f64>() * side, rng.random::<f64>() * side])
        .collect();
    let r2 = degree / std::f64::consts::PI;
    let mut bars = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let fold = |d: f64| if d > side / 2.0 { side - d } else { d };
            let dx = fold((pts[i][0] - pts[j][0]).abs());
            let dy = fold((pts[i][1] - pts[j][1]).abs());
            if dx * dx + dy * dy < r2 {
                for _ in 0..rng.random_range(1..=3) {
                    bars.push([i as u32, j as u32]);
                }
            }
        }
    }
    for i in (1..bars.len()).rev() {
        bars.swap(i, rng.random_range(0..=i));
    }
    bars
}

fn bench_rigidity(c: &mut Criterion) {
    let mut g = c.benchmark_group("rigidity");
    g.sample_size(10);
    for n in [1000usize, 5000] {
        let bars = contact_graph(n, 9.0, 1);
        g.throughput(Throughput::Elements(bars.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("pebble_3_3", format!("n={n}/bars={}", bars.len())),
            &bars,
            |b, bars| b.iter(|| pebble_game(n, bars, 3, 3).unwrap()),
        );
    }
    for n in [100usize, 300, 600] {
        let mut rng = Pcg64::seed_from_u64(2);
        let bars: Vec<FrameworkBar> = contact_graph(n, 7.0, 2)
            .into_iter()
            .map(|[i, j]| {
                let a: f64 = rng.random::<f64>() * std::f64::consts::TAU;
                FrameworkBar {
                    i,
                    j,
                    normal: [a.cos(), a.sin()],
                    arm: [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5],
                    branch: [rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5],
                }
            })
            .collect();
        g.throughput(Throughput::Elements(bars.len() as u64));
        g.bench_with_input(
            BenchmarkId::new("matrix_3dof", format!("n={n}/bars={}", bars.len())),
            &bars,
            |b, bars| b.iter(|| matrix_rigidity(n, false, bars, 1e-8).unwrap()),
        );
    }
    g.finish();
}

criterion_group!(benches, bench_rigidity);
criterion_main!(benches);
