//! `near_segments` lists exactly the segment pairs a brute-force scan finds within its
//! margin, for concave, cusped, cornered and circular centre lines: the hierarchy's
//! capsule and arc bounds prune only pairs that are truly apart.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sesp_core::geometry::{near_segments, Pose, Shape};
use std::f64::consts::PI;
#[test]
fn near_segments_match_a_brute_force_scan() {
    let shapes = [
        Shape::sesp(2.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap(),
        Shape::sesp(0.5, 1.0, 0.1, None, 1.0, Some(1e-3)).unwrap(),
        Shape::sesp(8.0, 0.0, 0.1, None, 1.0, Some(1e-3)).unwrap(),
        Shape::sesp(2.0, 0.0, 0.05, None, 1.0, Some(1e-3)).unwrap(),
    ];
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut bad = 0;
    for k in 0..4000 {
        let (a, b) = (&shapes[k % 4], &shapes[(k / 4) % 4]);
        let o = Pose::default();
        let p = Pose::new(
            rng.random_range(-2.5..2.5),
            rng.random_range(-2.5..2.5),
            rng.random_range(0.0..6.3),
        );
        for gap in [0.0, 0.05] {
            let got: Vec<(u32, u32)> = near_segments(a, &o, b, &p, None, gap)
                .unwrap()
                .unwrap_or_default()
                .iter()
                .map(|q| (q.i, q.j))
                .collect();
            // brute
            let m = a.radius() + b.radius() + a.chord_error() + b.chord_error() + gap;
            let (s, c) = p.angle.sin_cos();
            let map = |v: [f64; 2]| [c * v[0] - s * v[1] + p.x, s * v[0] + c * v[1] + p.y];
            let mut want = vec![];
            for (i, sa) in a.segments().iter().enumerate() {
                for (j, sb) in b.segments().iter().enumerate() {
                    let d = seg(sa[0], sa[1], map(sb[0]), map(sb[1]));
                    if d < m {
                        want.push((i as u32, j as u32));
                    }
                }
            }
            let mut g2 = got.clone();
            g2.sort();
            if g2 != want {
                bad += 1;
                println!(
                    "k={k} gap={gap}: {} pairs, brute force {}",
                    g2.len(),
                    want.len()
                );
            }
        }
    }
    assert_eq!(bad, 0);
}
// The brute force repeats the crate's segment distance formula (private to it) on
// purpose: the listed pairs are compared with it bit for bit at the margin, which a
// different formula (parry's) could round to the other side.
fn psd(v: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
    let (wx, wy) = (v[0] - p[0], v[1] - p[1]);
    let l2 = ex * ex + ey * ey;
    let t = if l2 > 0.0 {
        ((wx * ex + wy * ey) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((wx - t * ex).powi(2) + (wy - t * ey).powi(2)).sqrt()
}
fn seg(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2]) -> f64 {
    let cr = |o: [f64; 2], u: [f64; 2], v: [f64; 2]| {
        (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])
    };
    let (d1, d2, d3, d4) = (
        cr(a0, a1, b0),
        cr(a0, a1, b1),
        cr(b0, b1, a0),
        cr(b0, b1, a1),
    );
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return 0.0;
    }
    psd(a0, b0, b1)
        .min(psd(a1, b0, b1))
        .min(psd(b0, a0, a1))
        .min(psd(b1, a0, a1))
}
