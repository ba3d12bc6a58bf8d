//! Whether a rigid cluster spans a periodic box: it does along an axis iff it *wraps*
//! the torus that way. Walking the cluster's bars and carrying each body's unwrapped
//! position (sum of the bars' minimum-image branch vectors), a body reached twice at
//! positions differing by a non-zero multiple of the box side closes a loop around
//! the torus.

use crate::error::{Result, SespError};
use crate::geometry::PeriodicBox;

/// For every cluster label 0..k, whether its bars wrap the box along x and along y.
/// `labels[e]` is bar e's cluster (−1 for none); `branch[e]` is x_j − x_i of bar
/// e = (i, j) at the minimum image.
pub fn wrapping(
    n: usize,
    bars: &[[u32; 2]],
    branch: &[[f64; 2]],
    labels: &[i64],
    pbox: &PeriodicBox,
) -> Result<Vec<[bool; 2]>> {
    if branch.len() != bars.len() || labels.len() != bars.len() {
        return Err(SespError::invalid(
            "branch",
            format!("{} / {} rows", branch.len(), labels.len()),
            format!("one branch vector and one label per bar ({})", bars.len()),
        ));
    }
    if bars
        .iter()
        .any(|b| b[0] as usize >= n || b[1] as usize >= n)
    {
        return Err(SespError::invalid(
            "bars",
            "index",
            format!("body indices in [0, {n})"),
        ));
    }
    let k = labels.iter().copied().max().unwrap_or(-1) + 1;
    let mut by_label: Vec<Vec<u32>> = vec![Vec::new(); k.max(0) as usize];
    for (e, &c) in labels.iter().enumerate() {
        if c >= 0 {
            by_label[c as usize].push(e as u32);
        }
    }
    let mut adj: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n];
    let mut pos: Vec<Option<[f64; 2]>> = vec![None; n];
    let mut out = Vec::with_capacity(by_label.len());
    for edges in &by_label {
        let mut touched = Vec::new();
        for &e in edges {
            let [i, j] = bars[e as usize];
            adj[i as usize].push((j, e));
            adj[j as usize].push((i, e));
            touched.push(i);
            touched.push(j);
        }
        let mut wraps = [false; 2];
        for &start in &touched {
            if pos[start as usize].is_some() {
                continue;
            }
            pos[start as usize] = Some([0.0, 0.0]);
            let mut stack = vec![start];
            while let Some(x) = stack.pop() {
                let px = pos[x as usize].expect("visited");
                for &(y, e) in &adj[x as usize] {
                    let b = branch[e as usize];
                    let sign = if bars[e as usize][0] == x { 1.0 } else { -1.0 };
                    let py = [px[0] + sign * b[0], px[1] + sign * b[1]];
                    match pos[y as usize] {
                        None => {
                            pos[y as usize] = Some(py);
                            stack.push(y);
                        }
                        Some(q) => {
                            for (a, l) in [(0, pbox.lx), (1, pbox.ly)] {
                                if ((py[a] - q[a]) / l).round() != 0.0 {
                                    wraps[a] = true;
                                }
                            }
                        }
                    }
                }
            }
        }
        for &v in &touched {
            adj[v as usize].clear();
            pos[v as usize] = None;
        }
        out.push(wraps);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_around_the_box_wraps_a_local_one_does_not() {
        let bx = PeriodicBox::new(3.0, 3.0).unwrap();
        // three bodies in a row along x, each joined to the next through the wrap
        let bars = [[0, 1], [1, 2], [2, 0]];
        let around = [[1.0, 0.0], [1.0, 0.0], [1.0, 0.0]];
        let w = wrapping(3, &bars, &around, &[0, 0, 0], &bx).unwrap();
        assert_eq!(w, vec![[true, false]]);
        // a triangle inside the box closes without wrapping
        let local = [[1.0, 0.0], [-0.5, 0.8], [-0.5, -0.8]];
        let w = wrapping(3, &bars, &local, &[0, 0, 0], &bx).unwrap();
        assert_eq!(w, vec![[false, false]]);
    }
}
