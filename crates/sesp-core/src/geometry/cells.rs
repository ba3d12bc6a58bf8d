//! A cell grid over a periodic box: the broad phase of every many-body method.
//!
//! Cells are at least `reach` wide (the largest sum of two bounding radii), so two
//! bodies that can touch sit in the same or adjacent cells and a query looks at 3 × 3
//! cells whatever N is. Boxes narrower than three cells fall back to every column (or
//! row) once, so no cell is visited twice through the periodic wrap.

use super::pose::PeriodicBox;

/// Most cells a grid holds (24 MB of empty cells): beyond it cells grow wider than
/// `reach`, which stays correct and only costs time in boxes of millions of cells.
const MAX_CELLS: usize = 1 << 20;

/// Body indices binned by the cell of their origin.
#[derive(Debug, Clone)]
pub struct CellGrid {
    nx: usize,
    ny: usize,
    lx: f64,
    ly: f64,
    cells: Vec<Vec<u32>>,
}

impl CellGrid {
    /// An empty grid over `pbox` with cells at least `reach` wide.
    pub fn new(pbox: &PeriodicBox, reach: f64) -> Self {
        let fit = |l: f64| (l / reach).floor().clamp(1.0, MAX_CELLS as f64);
        let (mut fx, mut fy) = (fit(pbox.lx), fit(pbox.ly));
        if fx * fy > MAX_CELLS as f64 {
            let shrink = (fx * fy / MAX_CELLS as f64).sqrt();
            fx = (fx / shrink).floor().max(1.0);
            fy = (fy / shrink).floor().max(1.0);
        }
        let (nx, ny) = (fx as usize, fy as usize);
        CellGrid {
            nx,
            ny,
            lx: pbox.lx,
            ly: pbox.ly,
            cells: vec![Vec::new(); nx * ny],
        }
    }

    #[inline]
    fn column(&self, x: f64) -> usize {
        let u = (x / self.lx).rem_euclid(1.0);
        ((u * self.nx as f64) as usize).min(self.nx - 1)
    }

    #[inline]
    fn row(&self, y: f64) -> usize {
        let v = (y / self.ly).rem_euclid(1.0);
        ((v * self.ny as f64) as usize).min(self.ny - 1)
    }

    /// Files body `index` under the cell holding (x, y) (any image of it).
    pub fn insert(&mut self, index: u32, x: f64, y: f64) {
        let k = self.row(y) * self.nx + self.column(x);
        self.cells[k].push(index);
    }

    /// Calls `visit(j)` for every body filed in the 3 × 3 cells around (x, y) until it
    /// returns true; returns whether it did.
    pub fn any_near(&self, x: f64, y: f64, mut visit: impl FnMut(u32) -> bool) -> bool {
        let (cx, cy) = (self.column(x), self.row(y));
        let around = |c: usize, n: usize| -> [Option<usize>; 3] {
            if n >= 3 {
                [Some((c + n - 1) % n), Some(c), Some((c + 1) % n)]
            } else {
                [Some(0), (n > 1).then_some(1), None]
            }
        };
        for row in around(cy, self.ny).into_iter().flatten() {
            for col in around(cx, self.nx).into_iter().flatten() {
                for &j in &self.cells[row * self.nx + col] {
                    if visit(j) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_box_gets_a_bounded_grid() {
        let bx = PeriodicBox::new(2000.0, 1000.0).unwrap();
        let g = CellGrid::new(&bx, 0.02);
        assert!(g.cells.len() <= MAX_CELLS && g.nx >= 3 && g.ny >= 3);
        assert!(bx.lx / g.nx as f64 >= 0.02 && bx.ly / g.ny as f64 >= 0.02);
    }

    #[test]
    fn finds_neighbours_across_the_wrap_and_nothing_twice() {
        let bx = PeriodicBox::new(10.0, 10.0).unwrap();
        let mut g = CellGrid::new(&bx, 2.0);
        g.insert(0, 0.1, 0.1);
        g.insert(1, 9.9, 9.9);
        g.insert(2, 5.0, 5.0);
        let mut seen = vec![];
        g.any_near(0.0, 0.0, |j| {
            seen.push(j);
            false
        });
        seen.sort();
        assert_eq!(seen, vec![0, 1]);
        // a box two cells wide: every body once
        let small = PeriodicBox::new(4.0, 4.0).unwrap();
        let mut g = CellGrid::new(&small, 2.0);
        for (i, p) in [[0.5, 0.5], [3.5, 0.5], [0.5, 3.5], [3.5, 3.5]]
            .iter()
            .enumerate()
        {
            g.insert(i as u32, p[0], p[1]);
        }
        let mut seen = vec![];
        g.any_near(1.0, 1.0, |j| {
            seen.push(j);
            false
        });
        seen.sort();
        assert_eq!(seen, vec![0, 1, 2, 3]);
    }
}
