//! g(r) histograms, SODA tables and the per-pixel sums of the SODA maps.

use super::neighbours::{rows, CHUNK as CHUNK_ROWS};
use crate::error::{Result, SespError};
use crate::geometry::{PeriodicBox, Pose};
use rayon::prelude::*;
use std::f64::consts::TAU;

/// Counts of ordered pairs (i, j ≠ i) by origin distance, `bins` equal bins over
/// [0, r_max): the numerator of g(r).
pub fn distance_histogram(
    poses: &[Pose],
    pbox: &PeriodicBox,
    r_max: f64,
    bins: usize,
) -> Result<Vec<u64>> {
    if bins == 0 {
        return Err(SespError::invalid("bins", 0, "an integer >= 1"));
    }
    let scale = bins as f64 / r_max;
    let rows = rows(poses, pbox, r_max, |h: &mut Vec<u64>, _, _, dx, dy| {
        if h.is_empty() {
            h.resize(bins, 0);
        }
        h[(((dx * dx + dy * dy).sqrt() * scale) as usize).min(bins - 1)] += 1;
    })?;
    let mut total = vec![0u64; bins];
    for h in rows {
        for (t, c) in total.iter_mut().zip(h) {
            *t += c;
        }
    }
    Ok(total)
}

/// A SODA table: for every ordered pair within r_max, j's origin in i's body frame and
/// Δθ = θ_j − θ_i in [0, 2π).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Soda {
    /// Reference particle.
    pub i: Vec<u32>,
    /// Neighbour.
    pub j: Vec<u32>,
    /// j's origin in i's frame.
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// Relative orientation in [0, 2π).
    pub dtheta: Vec<f64>,
}

/// The SODA table of a configuration (pairs grouped by i, in order).
pub fn soda(poses: &[Pose], pbox: &PeriodicBox, r_max: f64) -> Result<Soda> {
    let turn: Vec<(f64, f64)> = poses.iter().map(|p| p.angle.sin_cos()).collect();
    // Angles folded into [0, 2π) once, so Δθ needs one compare per pair.
    let angle: Vec<f64> = poses
        .iter()
        .map(|p| {
            let a = p.angle.rem_euclid(TAU);
            if a < TAU {
                a
            } else {
                0.0
            }
        })
        .collect();
    // Rows per chunk of particles expected at this density, +25 %: reserved up front,
    // the five columns do not regrow (measured 4.2 -> 2.2 ms at r_max = 5, N = 3000).
    let expect = (CHUNK_ROWS as f64 * poses.len() as f64 / (pbox.lx * pbox.ly)
        * std::f64::consts::PI
        * r_max
        * r_max
        * 1.25) as usize;
    let rows = rows(poses, pbox, r_max, |s: &mut Soda, i, j, dx, dy| {
        if s.i.capacity() == 0 {
            s.i.reserve(expect);
            s.j.reserve(expect);
            s.x.reserve(expect);
            s.y.reserve(expect);
            s.dtheta.reserve(expect);
        }
        let (sn, c) = turn[i as usize];
        s.i.push(i);
        s.j.push(j);
        s.x.push(c * dx + sn * dy);
        s.y.push(-sn * dx + c * dy);
        let d = angle[j as usize] - angle[i as usize];
        s.dtheta.push(if d < 0.0 { d + TAU } else { d });
    })?;
    let total: usize = rows.iter().map(|r| r.i.len()).sum();
    let mut out = Soda {
        i: Vec::with_capacity(total),
        j: Vec::with_capacity(total),
        x: Vec::with_capacity(total),
        y: Vec::with_capacity(total),
        dtheta: Vec::with_capacity(total),
    };
    for r in rows {
        out.i.extend(r.i);
        out.j.extend(r.j);
        out.x.extend(r.x);
        out.y.extend(r.y);
        out.dtheta.extend(r.dtheta);
    }
    Ok(out)
}

/// Per-pixel sums over the SODA points within `radius` of each pixel centre: how many,
/// and the sums of cos Δθ and sin Δθ (circular mean and spread follow from these).
#[derive(Debug, Clone, PartialEq)]
pub struct MapSums {
    /// Pixels along x and y; arrays are row-major, row = y index.
    pub shape: (usize, usize),
    /// Points within the radius.
    pub count: Vec<u32>,
    /// Σ cos Δθ of those points.
    pub cos: Vec<f64>,
    /// Σ sin Δθ of those points.
    pub sin: Vec<f64>,
}

/// Sums for an `nx` × `ny` map over `extent` = [x0, x1, y0, y1] (pixel centres at the
/// middle of each pixel) from SODA points (x, y, Δθ).
pub fn soda_maps(
    x: &[f64],
    y: &[f64],
    dtheta: &[f64],
    extent: [f64; 4],
    nx: usize,
    ny: usize,
    radius: f64,
) -> Result<MapSums> {
    if x.len() != y.len() || x.len() != dtheta.len() {
        return Err(SespError::invalid(
            "soda",
            format!("{} / {} / {} values", x.len(), y.len(), dtheta.len()),
            "x, y and dtheta of equal length",
        ));
    }
    let [x0, x1, y0, y1] = extent;
    if !(x1 > x0 && y1 > y0 && extent.iter().all(|v| v.is_finite())) {
        return Err(SespError::invalid(
            "extent",
            format!("{extent:?}"),
            "finite [x0, x1, y0, y1] with x1 > x0 and y1 > y0",
        ));
    }
    if nx == 0 || ny == 0 || nx * ny > 1 << 24 {
        return Err(SespError::invalid(
            "pixels",
            format!("{nx} x {ny}"),
            "at least 1 and at most 2^24 pixels",
        ));
    }
    if !(radius.is_finite() && radius > 0.0) {
        return Err(SespError::invalid("radius", radius, "finite and > 0"));
    }
    // Row sweep: sort the points by y once; a pixel row takes the points within a
    // radius of its centre line, and each point adds to the run of pixels its disk
    // covers on that row (a difference array, summed along the row at the end). The
    // work is points × rows-per-disk instead of pixels × points-per-disk.
    let mut order: Vec<u32> = (0..x.len() as u32).collect();
    order.sort_by(|&a, &b| y[a as usize].total_cmp(&y[b as usize]));
    let ys: Vec<f64> = order.iter().map(|&k| y[k as usize]).collect();
    let (dx, dy) = ((x1 - x0) / nx as f64, (y1 - y0) / ny as f64);
    let r2 = radius * radius;
    let rows: Vec<(Vec<u32>, Vec<f64>, Vec<f64>)> = (0..ny)
        .into_par_iter()
        .map(|iy| {
            let py = y0 + (iy as f64 + 0.5) * dy;
            let lo = ys.partition_point(|&v| v <= py - radius);
            let hi = ys.partition_point(|&v| v < py + radius);
            let mut dn = vec![0i64; nx + 1];
            let mut dc = vec![0.0; nx + 1];
            let mut ds = vec![0.0; nx + 1];
            for &k in &order[lo..hi] {
                let k = k as usize;
                let h2 = r2 - (y[k] - py) * (y[k] - py);
                if h2 <= 0.0 {
                    continue;
                }
                let w = h2.sqrt();
                // pixels whose centre x0 + (ix + ½)·dx lies strictly within w of x[k]
                let a = ((x[k] - w - x0) / dx - 0.5).floor() + 1.0;
                let b = ((x[k] + w - x0) / dx - 0.5).ceil() - 1.0;
                let (a, b) = (a.max(0.0), b.min(nx as f64 - 1.0));
                if a > b {
                    continue;
                }
                let (a, b) = (a as usize, b as usize + 1);
                let (sn, cs) = dtheta[k].sin_cos();
                dn[a] += 1;
                dn[b] -= 1;
                dc[a] += cs;
                dc[b] -= cs;
                ds[a] += sn;
                ds[b] -= sn;
            }
            let mut row = (vec![0u32; nx], vec![0.0; nx], vec![0.0; nx]);
            let (mut n, mut c, mut s) = (0i64, 0.0, 0.0);
            for ix in 0..nx {
                n += dn[ix];
                c += dc[ix];
                s += ds[ix];
                row.0[ix] = n as u32;
                row.1[ix] = c;
                row.2[ix] = s;
            }
            row
        })
        .collect();
    let mut out = MapSums {
        shape: (nx, ny),
        count: Vec::with_capacity(nx * ny),
        cos: Vec::with_capacity(nx * ny),
        sin: Vec::with_capacity(nx * ny),
    };
    for (n, c, s) in rows {
        out.count.extend(n);
        out.cos.extend(c);
        out.sin.extend(s);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soda_of_two_particles() {
        let bx = PeriodicBox::new(10.0, 10.0).unwrap();
        let p = [
            Pose::new(1.0, 1.0, 0.5 * std::f64::consts::PI),
            Pose::new(9.5, 1.0, 0.0),
        ];
        let s = soda(&p, &bx, 3.0).unwrap();
        // j sits at -1.5 along lab x from i (through the wrap); i's frame is turned by
        // 90°, so that is +1.5 along i's y axis
        assert_eq!(s.i, vec![0, 1]);
        assert!((s.x[0] - 0.0).abs() < 1e-12 && (s.y[0] - 1.5).abs() < 1e-12);
        assert!((s.dtheta[0] - 1.5 * std::f64::consts::PI).abs() < 1e-12);
        assert!((s.x[1] - 1.5).abs() < 1e-12 && s.y[1].abs() < 1e-12);
    }

    #[test]
    fn maps_count_points_near_each_pixel() {
        let x = [0.0, 0.05, 0.9];
        let y = [0.0, 0.0, 0.9];
        let t = [0.0, 0.0, 1.0];
        let m = soda_maps(&x, &y, &t, [-1.0, 1.0, -1.0, 1.0], 2, 2, 0.8).unwrap();
        // pixel centres (±0.5, ±0.5): the two points at the origin are 0.707 from all
        // four; the third is 0.566 from (0.5, 0.5) only
        assert_eq!(m.count, vec![2, 2, 2, 3]);
        assert!((m.cos[3] - (2.0 + 1f64.cos())).abs() < 1e-12);
    }
}
