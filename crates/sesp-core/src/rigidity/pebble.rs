//! The (k, l) pebble game on multigraphs (Jacobs & Hendrickson 1997; Lee & Streinu 2008).
//!
//! Every vertex starts with k pebbles. An edge (u, v) is independent iff l + 1 pebbles
//! can be gathered on u and v together; it is then covered by one of them and directed
//! out of the vertex whose pebble covers it. Pebbles are gathered by searching the
//! directed graph for a free pebble and reversing the path to it. For 0 ≤ l < 2k the
//! independent edges form the bases of the (k, l)-sparsity matroid: (2, 3) is Laman's
//! count for generic bar-joint frameworks in the plane, (3, 3) Tay's for body-bar ones.
//!
//! Rigid clusters are the maximal tight subgraphs (|E| = k|V| − l with at least one
//! edge). With l pebbles pinned on the two ends of an independent edge (l + 1 cannot be
//! gathered when the edge lies in a tight set), a vertex belongs to the edge's cluster
//! iff no free pebble can be drawn to it (Jacobs & Hendrickson's test); the search grows
//! outward from the edge through vertices that pass it.
//!
//! For l = k (body-bar) a rigid cluster is itself a rigid body, and its vertices hold
//! exactly one vertex's k pebbles less the edges leaving it: so each cluster is
//! contracted to one vertex as soon as a redundant bar reveals it (Lee & Streinu's
//! component game, taken one step further). Bars inside a cluster are then rejected
//! without a search, and pebble searches cross it in one step instead of walking its
//! internal trees, which made the game superlinear in N before. For l ≠ k clusters are
//! found after the game (for l > k, bar-joint, they may share hinge vertices).

use crate::error::{Result, SespError};

const NONE: u32 = u32::MAX;

/// The outcome of a pebble game.
#[derive(Debug, Clone, PartialEq)]
pub struct PebbleGame {
    /// Per bar: independent (true) or redundant.
    pub independent: Vec<bool>,
    /// k·n − (independent bars): every zero mode, the l trivial motions included.
    pub floppy_modes: u64,
    /// Per bar: its rigid cluster, −1 for a bar in none (possible when a single bar is
    /// not rigid, e.g. between two bodies in (3, 3)). Clusters are numbered by size,
    /// 0 the largest (most vertices), ties by first bar.
    pub bar_cluster: Vec<i64>,
    /// Per vertex: the largest cluster it belongs to, −1 for none.
    pub body_cluster: Vec<i64>,
    /// Vertices in each cluster.
    pub cluster_sizes: Vec<u64>,
}

struct Game {
    /// Free pebbles per vertex (per cluster root once clusters are contracted).
    pebbles: Vec<u32>,
    /// Directed edges out of each vertex (edge ids).
    out: Vec<Vec<u32>>,
    /// Independent edges at each vertex, either direction (edge ids).
    adj: Vec<Vec<u32>>,
    /// Covering vertex (tail) and other end (head) of each independent edge.
    tail: Vec<u32>,
    head: Vec<u32>,
    /// Union-find parent: a contracted cluster's vertices point (eventually) at its root.
    parent: Vec<u32>,
    /// Search marks, valid when equal to `epoch`.
    seen: Vec<u32>,
    epoch: u32,
    /// Parent edge of each vertex in the current search (for path reversal).
    via: Vec<u32>,
    stack: Vec<u32>,
    /// Per vertex, scratch for `cluster_of` (0 unknown, 1 rigid, 2 floppy, 3 on
    /// search) and `contract` (4 inside); zero between calls.
    status: Vec<u8>,
    /// Pebbles per vertex at the start.
    k: u32,
}

impl Game {
    fn new(n: usize, edges: usize, k: u32) -> Self {
        Game {
            pebbles: vec![k; n],
            out: vec![Vec::new(); n],
            adj: vec![Vec::new(); n],
            tail: vec![NONE; edges],
            head: vec![NONE; edges],
            parent: (0..n as u32).collect(),
            seen: vec![0; n],
            epoch: 0,
            via: vec![NONE; n],
            stack: Vec::new(),
            status: vec![0; n],
            k,
        }
    }

    fn next_epoch(&mut self) {
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.epoch = 1;
        }
    }

    /// The root of `v`'s contracted cluster (`v` itself if in none), halving paths.
    fn find(&mut self, mut v: u32) -> u32 {
        while self.parent[v as usize] != v {
            let up = self.parent[self.parent[v as usize] as usize];
            self.parent[v as usize] = up;
            v = up;
        }
        v
    }

    /// Finds a free pebble reachable from `s` on a vertex other than `u`, `v` and
    /// moves it to `s` by reversing the path; false if there is none. With `fresh`
    /// false the marks of the previous, failed search stay: the vertices it visited
    /// reach no free pebble, so this search need not enter them again.
    fn fetch(&mut self, s: u32, u: u32, v: u32, fresh: bool) -> bool {
        if fresh {
            self.next_epoch();
        }
        let ep = self.epoch;
        self.seen[u as usize] = ep;
        self.seen[v as usize] = ep;
        self.stack.clear();
        self.stack.push(s);
        let mut found = NONE;
        'search: while let Some(x) = self.stack.pop() {
            for idx in 0..self.out[x as usize].len() {
                let e = self.out[x as usize][idx];
                let y = self.head[e as usize];
                if self.seen[y as usize] == ep {
                    continue;
                }
                self.seen[y as usize] = ep;
                self.via[y as usize] = e;
                if self.pebbles[y as usize] > 0 {
                    found = y;
                    break 'search;
                }
                self.stack.push(y);
            }
        }
        if found == NONE {
            return false;
        }
        // Reverse the path s → … → found: each edge becomes covered by its head.
        self.pebbles[found as usize] -= 1;
        let mut y = found;
        while y != s {
            let e = self.via[y as usize];
            let x = self.tail[e as usize];
            self.reverse(e, x, y);
            y = x;
        }
        self.pebbles[s as usize] += 1;
        true
    }

    fn reverse(&mut self, e: u32, from: u32, to: u32) {
        let list = &mut self.out[from as usize];
        let pos = list
            .iter()
            .position(|&f| f == e)
            .expect("edge is out of its tail");
        list.swap_remove(pos);
        self.out[to as usize].push(e);
        self.tail[e as usize] = to;
        self.head[e as usize] = from;
    }

    /// Gathers pebbles on u and v until they hold `need` together; false if impossible.
    fn gather(&mut self, u: u32, v: u32, need: u32) -> bool {
        while self.pebbles[u as usize] + self.pebbles[v as usize] < need {
            if !(self.fetch(u, u, v, true) || self.fetch(v, u, v, false)) {
                return false;
            }
        }
        true
    }

    fn cover(&mut self, e: u32, u: u32, v: u32) {
        let (t, h) = if self.pebbles[u as usize] > 0 {
            (u, v)
        } else {
            (v, u)
        };
        self.pebbles[t as usize] -= 1;
        self.tail[e as usize] = t;
        self.head[e as usize] = h;
        self.out[t as usize].push(e);
        self.adj[u as usize].push(e);
        self.adj[v as usize].push(e);
    }

    /// With at most l pebbles gatherable on (u, v) (now gathered there), the vertices
    /// rigidly attached to them: those from which no free pebble can be reached. The
    /// search grows outward from u and v along independent edges and tests each
    /// neighbour of the rigid set found so far.
    fn cluster_of(&mut self, u: u32, v: u32) -> Vec<u32> {
        let mut status = std::mem::take(&mut self.status);
        let mut members = vec![u, v];
        status[u as usize] = 1;
        status[v as usize] = 1;
        let mut queue = vec![u, v];
        let mut touched = vec![u, v];
        let mut visited: Vec<u32> = Vec::new();
        let mut stack: Vec<u32> = Vec::new();
        while let Some(x) = queue.pop() {
            for &e in &self.adj[x as usize] {
                let t = self.tail[e as usize];
                let w = if t == x { self.head[e as usize] } else { t };
                if status[w as usize] != 0 {
                    continue;
                }
                // DFS from w along directed edges for a free pebble or a floppy vertex.
                visited.clear();
                stack.clear();
                visited.push(w);
                stack.push(w);
                status[w as usize] = 3;
                let mut free = self.pebbles[w as usize] > 0;
                while !free {
                    let Some(y) = stack.pop() else { break };
                    for &f in &self.out[y as usize] {
                        let z = self.head[f as usize];
                        match status[z as usize] {
                            0 => {
                                if self.pebbles[z as usize] > 0 {
                                    free = true;
                                    break;
                                }
                                status[z as usize] = 3;
                                visited.push(z);
                                stack.push(z);
                            }
                            2 => {
                                free = true;
                                break;
                            }
                            _ => {}
                        }
                    }
                }
                if free {
                    // Only w is known to reach a pebble; the rest return to unknown.
                    for &z in &visited {
                        status[z as usize] = 0;
                    }
                    status[w as usize] = 2;
                    touched.push(w);
                } else {
                    for &z in &visited {
                        status[z as usize] = 1;
                        members.push(z);
                        queue.push(z);
                        touched.push(z);
                    }
                }
            }
        }
        for &z in &touched {
            status[z as usize] = 0;
        }
        self.status = status;
        members
    }

    /// Contracts a rigid cluster (roots `members`, found by `cluster_of` with l = k)
    /// into one vertex. A rigid cluster of bodies is a rigid body: with l = k its
    /// vertices hold k − (edges out of it) pebbles together, exactly a vertex's
    /// budget, so the game goes on on the contracted graph. Its internal edges leave
    /// the lists, and later searches cross the cluster in one step instead of walking
    /// its spanning trees.
    fn contract(&mut self, members: &[u32]) {
        let r = *members
            .iter()
            .max_by_key(|&&m| self.adj[m as usize].len())
            .expect("a cluster has vertices");
        for &m in members {
            self.status[m as usize] = 4;
        }
        let inside = |st: &[u8], x: u32| st[x as usize] == 4;
        let mut pebbles = 0;
        let mut out = Vec::new();
        for &m in members {
            pebbles += self.pebbles[m as usize];
            self.pebbles[m as usize] = 0;
            for e in std::mem::take(&mut self.out[m as usize]) {
                if !inside(&self.status, self.head[e as usize]) {
                    self.tail[e as usize] = r;
                    out.push(e);
                }
            }
        }
        debug_assert_eq!(
            pebbles as usize + out.len(),
            self.k as usize,
            "a contracted cluster holds a vertex's pebble budget"
        );
        self.pebbles[r as usize] = pebbles;
        self.out[r as usize] = out;
        let mut adj = std::mem::take(&mut self.adj[r as usize]);
        adj.retain(|&e| {
            !(inside(&self.status, self.tail[e as usize])
                && inside(&self.status, self.head[e as usize]))
        });
        for &m in members {
            if m == r {
                continue;
            }
            for e in std::mem::take(&mut self.adj[m as usize]) {
                let (t, h) = (self.tail[e as usize], self.head[e as usize]);
                match (inside(&self.status, t), inside(&self.status, h)) {
                    (true, true) => {}
                    (true, false) => {
                        self.tail[e as usize] = r;
                        adj.push(e);
                    }
                    _ => {
                        self.head[e as usize] = r;
                        adj.push(e);
                    }
                }
            }
            self.parent[m as usize] = r;
        }
        self.adj[r as usize] = adj;
        for &m in members {
            self.status[m as usize] = 0;
        }
    }
}

/// Bytes of the game's state per body, its results and the caller's copies.
const BODY_BYTES: usize = 160;

fn check(n: usize, bars: &[[u32; 2]], k: u32, l: u32) -> Result<()> {
    if k == 0 || k > 64 {
        return Err(SespError::invalid("k", k, "1 <= k <= 64"));
    }
    if l >= 2 * k {
        return Err(SespError::invalid(
            "l",
            l,
            format!("0 <= l < 2k = {}", 2 * k),
        ));
    }
    if n >= NONE as usize {
        return Err(SespError::invalid(
            "n_bodies",
            n,
            "fewer than 2^32 - 1 bodies",
        ));
    }
    // per body: pebbles, two edge lists, search marks, parent, labels and the caller's
    // copies of them (4e9 bodies are half a terabyte)
    crate::memory::check(
        "n_bodies",
        n,
        n as f64,
        BODY_BYTES as f64,
        "the game's state per body",
    )?;
    for (e, b) in bars.iter().enumerate() {
        if b[0] as usize >= n || b[1] as usize >= n || b[0] == b[1] {
            return Err(SespError::invalid(
                "bars",
                format!("row {e}: {:?}", b),
                format!("two different body indices in [0, {n})"),
            ));
        }
    }
    Ok(())
}

/// Plays the (k, l) pebble game on `n` vertices and `bars` (in order) and decomposes
/// the result into rigid clusters. The answer does not depend on the order of the bars
/// except for which of several dependent bars is called redundant.
pub fn pebble_game(n: usize, bars: &[[u32; 2]], k: u32, l: u32) -> Result<PebbleGame> {
    check(n, bars, k, l)?;
    let mut g = Game::new(n, bars.len(), k);
    let mut independent = vec![false; bars.len()];
    // Raw cluster label per bar.
    let mut raw = vec![NONE; bars.len()];
    let mut next_label = 0u32;
    if l == k {
        // A failed insertion proves its ends lie in a tight set: that cluster is found
        // there and then and contracted, so later bars inside it are redundant without
        // a search, and searches through it take one step.
        for (e, &[u, v]) in bars.iter().enumerate() {
            let (ru, rv) = (g.find(u), g.find(v));
            if ru == rv {
                continue;
            }
            if g.gather(ru, rv, l + 1) {
                independent[e] = true;
                g.cover(e as u32, ru, rv);
            } else {
                let members = g.cluster_of(ru, rv);
                g.contract(&members);
            }
        }
        // Tight sets that no redundant bar revealed.
        for (e, &[u, v]) in bars.iter().enumerate() {
            let (ru, rv) = (g.find(u), g.find(v));
            if independent[e] && ru != rv && !g.gather(ru, rv, l + 1) {
                let members = g.cluster_of(ru, rv);
                g.contract(&members);
            }
        }
        for (e, &[u, v]) in bars.iter().enumerate() {
            let ru = g.find(u);
            if ru == g.find(v) {
                raw[e] = ru;
            }
        }
        next_label = n as u32;
    } else {
        for (e, &[u, v]) in bars.iter().enumerate() {
            if g.gather(u, v, l + 1) {
                independent[e] = true;
                g.cover(e as u32, u, v);
            }
        }
        // Clusters after the game: for l > k (bar-joint) they may share hinge
        // vertices. Incidence lists of all bars, to label every bar inside one.
        let mut inc: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (e, &[u, v]) in bars.iter().enumerate() {
            inc[u as usize].push(e as u32);
            inc[v as usize].push(e as u32);
        }
        let mut inside = vec![false; n];
        for e in 0..bars.len() {
            if !independent[e] || raw[e] != NONE {
                continue;
            }
            let [u, v] = bars[e];
            if g.gather(u, v, l + 1) {
                continue; // in no tight set
            }
            let members = g.cluster_of(u, v);
            for &m in &members {
                inside[m as usize] = true;
            }
            for &m in &members {
                for &f in &inc[m as usize] {
                    let [a, b] = bars[f as usize];
                    if raw[f as usize] == NONE && inside[a as usize] && inside[b as usize] {
                        raw[f as usize] = next_label;
                    }
                }
            }
            for &m in &members {
                inside[m as usize] = false;
            }
            next_label += 1;
        }
    }
    let n_indep = independent.iter().filter(|&&b| b).count() as u64;
    let floppy_modes = k as u64 * n as u64 - n_indep;

    let (bar_cluster, body_cluster, cluster_sizes) =
        number_clusters(n, bars, &raw, next_label as usize);
    Ok(PebbleGame {
        independent,
        floppy_modes,
        bar_cluster,
        body_cluster,
        cluster_sizes,
    })
}

/// Cluster numbering shared by the pebble game and the matrix method: from raw labels
/// per bar (`NONE` for none, all below `n_labels`) to labels numbered by size (0 the
/// largest, ties by first bar), per bar and per vertex (the largest wins), and the
/// vertices in each.
pub(crate) fn number_clusters(
    n: usize,
    bars: &[[u32; 2]],
    raw: &[u32],
    n_labels: usize,
) -> (Vec<i64>, Vec<i64>, Vec<u64>) {
    let mut verts: Vec<Vec<u32>> = vec![Vec::new(); n_labels];
    let mut first_bar = vec![usize::MAX; n_labels];
    for (e, &c) in raw.iter().enumerate() {
        if c != NONE {
            let [u, v] = bars[e];
            verts[c as usize].push(u);
            verts[c as usize].push(v);
            first_bar[c as usize] = first_bar[c as usize].min(e);
        }
    }
    for vs in verts.iter_mut() {
        vs.sort_unstable();
        vs.dedup();
    }
    let mut order: Vec<usize> = (0..verts.len()).filter(|&c| !verts[c].is_empty()).collect();
    order.sort_by_key(|&c| (std::cmp::Reverse(verts[c].len()), first_bar[c]));
    let mut rename = vec![-1i64; verts.len()];
    for (new, &old) in order.iter().enumerate() {
        rename[old] = new as i64;
    }
    let bar_cluster: Vec<i64> = raw
        .iter()
        .map(|&c| if c == NONE { -1 } else { rename[c as usize] })
        .collect();
    let cluster_sizes: Vec<u64> = order.iter().map(|&c| verts[c].len() as u64).collect();
    let mut body_cluster = vec![-1i64; n];
    for (new, &old) in order.iter().enumerate().rev() {
        for &v in &verts[old] {
            body_cluster[v as usize] = new as i64; // reversed: the largest wins
        }
    }
    (bar_cluster, body_cluster, cluster_sizes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(r: &PebbleGame) -> usize {
        r.independent.iter().filter(|&&b| b).count()
    }

    #[test]
    fn two_bodies() {
        // body-bar (3,3): 2 bars floppy, 3 rigid, the 4th redundant
        for (bars, indep, floppy, cluster) in [(2, 2, 4, -1), (3, 3, 3, 0), (4, 3, 3, 0)] {
            let b = vec![[0, 1]; bars];
            let r = pebble_game(2, &b, 3, 3).unwrap();
            assert_eq!(count(&r), indep);
            assert_eq!(r.floppy_modes, floppy);
            assert!(r.bar_cluster.iter().all(|&c| c == cluster));
        }
    }

    #[test]
    fn laman_triangle_and_hinge() {
        // (2,3): a triangle is rigid; two triangles sharing a vertex are two clusters
        let tri = [[0, 1], [1, 2], [2, 0]];
        let r = pebble_game(3, &tri, 2, 3).unwrap();
        assert_eq!((count(&r), r.floppy_modes), (3, 3));
        assert_eq!(r.cluster_sizes, vec![3]);
        let bow = [[0, 1], [1, 2], [2, 0], [2, 3], [3, 4], [4, 2]];
        let r = pebble_game(5, &bow, 2, 3).unwrap();
        assert_eq!(r.cluster_sizes, vec![3, 3]);
        assert_eq!(r.bar_cluster, vec![0, 0, 0, 1, 1, 1]);
        // a square is floppy: every bar its own cluster; with a diagonal, rigid
        let sq = [[0, 1], [1, 2], [2, 3], [3, 0]];
        let r = pebble_game(4, &sq, 2, 3).unwrap();
        assert_eq!((count(&r), r.cluster_sizes.len()), (4, 4));
        let braced = [[0, 1], [1, 2], [2, 3], [3, 0], [0, 2], [1, 3]];
        let r = pebble_game(4, &braced, 2, 3).unwrap();
        assert_eq!(count(&r), 5);
        assert_eq!(r.cluster_sizes, vec![4]);
        assert!(r.bar_cluster.iter().all(|&c| c == 0));
    }

    #[test]
    fn bad_input() {
        assert!(pebble_game(2, &[[0, 0]], 3, 3).is_err());
        assert!(pebble_game(2, &[[0, 2]], 3, 3).is_err());
        assert!(pebble_game(2, &[[0, 1]], 2, 4).is_err());
        assert!(pebble_game(2, &[[0, 1]], 0, 0).is_err());
    }
}
