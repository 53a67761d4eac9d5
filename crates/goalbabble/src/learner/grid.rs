//! A uniform hash grid over the task space: the neighbour search that keeps an LLM step cheap when
//! there are thousands of prototypes. Cells have the size of the query radius, so every point
//! within that radius of `x` lies in the `3^n` cells around `x`'s cell. The memory's k-nearest
//! search ([`crate::learner::Memory`]) walks it ring by ring ([`Grid::for_each_in_ring`]).

use rustc_hash::FxHashMap;

/// Prototype ids bucketed by grid cell.
#[derive(Debug, Clone)]
pub struct Grid {
    cell: f64,
    cells: FxHashMap<Box<[i64]>, Vec<u32>>,
    key: Vec<i64>,
}

/// Reusable buffers for one query of a [`Grid`], so that queries need only `&Grid`.
#[derive(Debug, Clone, Default)]
pub struct GridCursor {
    key: Vec<i64>,
    base: Vec<i64>,
    offset: Vec<i64>,
}

impl Grid {
    /// An empty grid over `n` dimensions with cells of edge `cell` (> 0).
    pub fn new(n: usize, cell: f64) -> Self {
        Self {
            cell,
            cells: FxHashMap::default(),
            key: vec![0; n],
        }
    }

    /// The cell edge length (the query radius it serves).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn cell_of(cell: f64, x: &[f64], out: &mut [i64]) {
        for (o, v) in out.iter_mut().zip(x) {
            // Saturating float→int cast: far-away points share the outermost cells, still correct.
            *o = (v / cell).floor() as i64;
        }
    }

    /// Adds prototype `id` at position `c`.
    pub fn insert(&mut self, id: u32, c: &[f64]) {
        Self::cell_of(self.cell, c, &mut self.key);
        if let Some(bucket) = self.cells.get_mut(&self.key[..]) {
            bucket.push(id);
        } else {
            self.cells.insert(self.key.clone().into_boxed_slice(), vec![id]);
        }
    }

    /// Number of occupied cells.
    pub fn occupied(&self) -> usize {
        self.cells.len()
    }

    /// Calls `f` with every id in the cells at Chebyshev distance exactly `r` (in cells) from `x`'s
    /// cell: `(2r+1)^n − (2r−1)^n` cells. Every point in a ring beyond `r` lies farther than
    /// `r · cell` from `x`. Allocation-free.
    pub fn for_each_in_ring(&self, x: &[f64], r: i64, c: &mut GridCursor, mut f: impl FnMut(u32)) {
        let n = self.key.len();
        c.key.resize(n, 0);
        c.base.resize(n, 0);
        c.offset.resize(n, 0);
        Self::cell_of(self.cell, x, &mut c.base);
        c.offset.iter_mut().for_each(|o| *o = -r);
        loop {
            if c.offset.iter().any(|o| o.abs() == r) {
                for i in 0..n {
                    c.key[i] = c.base[i].saturating_add(c.offset[i]);
                }
                if let Some(bucket) = self.cells.get(&c.key[..]) {
                    bucket.iter().for_each(|&id| f(id));
                }
            }
            // Odometer over {-r, …, r}^n; the first coordinate skips the interior (−r → r) when
            // no other coordinate is on the ring, so that only ring cells are visited.
            let mut i = 0;
            loop {
                if i == n {
                    return;
                }
                if c.offset[i] < r {
                    let others_inside = i == 0 && r > 0 && c.offset[1..].iter().all(|o| o.abs() < r);
                    c.offset[i] = if others_inside && c.offset[0] == -r {
                        r
                    } else {
                        c.offset[i] + 1
                    };
                    break;
                }
                c.offset[i] = -r;
                i += 1;
            }
        }
    }

    /// The distance from `x` to the outside of the box of cells within `r` of `x`'s cell: every
    /// point of a ring beyond `r` is at least this far from `x`.
    pub fn ring_clearance(&self, x: &[f64], r: i64) -> f64 {
        x.iter()
            .map(|&v| {
                let base = (v / self.cell).floor();
                let lo = v - (base - r as f64) * self.cell;
                let hi = (base + r as f64 + 1.0) * self.cell - v;
                lo.min(hi)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Calls `f` with every id in the `3^n` cells around `x` (a superset of those within one cell
    /// edge of `x`). Allocation-free.
    pub fn for_each_candidate(&self, x: &[f64], c: &mut GridCursor, mut f: impl FnMut(u32)) {
        let n = self.key.len();
        c.key.resize(n, 0);
        c.base.resize(n, 0);
        c.offset.resize(n, 0);
        Self::cell_of(self.cell, x, &mut c.base);
        c.offset.iter_mut().for_each(|o| *o = -1);
        loop {
            for i in 0..n {
                c.key[i] = c.base[i].saturating_add(c.offset[i]);
            }
            if let Some(bucket) = self.cells.get(&c.key[..]) {
                bucket.iter().for_each(|&id| f(id));
            }
            // Odometer over {-1, 0, 1}^n.
            let mut i = 0;
            loop {
                if i == n {
                    return;
                }
                if c.offset[i] < 1 {
                    c.offset[i] += 1;
                    break;
                }
                c.offset[i] = -1;
                i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_partition_the_cells_around_a_point() {
        let mut g = Grid::new(2, 0.1);
        let pts: Vec<[f64; 2]> = (0..300)
            .map(|i| [((i * 37) % 101) as f64 / 100.0, ((i * 61) % 97) as f64 / 96.0])
            .collect();
        for (i, p) in pts.iter().enumerate() {
            g.insert(i as u32, p);
        }
        let x = [0.43, 0.57];
        let mut seen = vec![0; pts.len()];
        let mut c = GridCursor::default();
        for r in 0..12 {
            let mut ring = vec![];
            g.for_each_in_ring(&x, r, &mut c, |id| ring.push(id));
            for &id in &ring {
                seen[id as usize] += 1;
                let p = pts[id as usize];
                let d = ((p[0] - x[0]).powi(2) + (p[1] - x[1]).powi(2)).sqrt();
                if r > 0 {
                    assert!(d > (r - 1) as f64 * 0.1, "point {id} at {d} in ring {r}");
                }
            }
        }
        assert!(seen.iter().all(|&s| s == 1), "every point in exactly one ring");
    }

    #[test]
    fn finds_every_point_within_the_cell_edge() {
        let mut g = Grid::new(2, 0.3);
        let pts: Vec<[f64; 2]> = (0..400)
            .map(|i| {
                [
                    ((i * 37) % 101) as f64 / 50.0 - 1.0,
                    ((i * 61) % 97) as f64 / 48.0 - 1.0,
                ]
            })
            .collect();
        for (i, p) in pts.iter().enumerate() {
            g.insert(i as u32, p);
        }
        for q in [[0.0, 0.0], [0.29, -0.61], [-1.0, 1.0], [0.95, 0.05]] {
            let mut found = vec![];
            g.for_each_candidate(&q, &mut GridCursor::default(), |id| found.push(id));
            found.sort();
            let before = found.len();
            found.dedup();
            assert_eq!(before, found.len(), "no duplicates");
            for (i, p) in pts.iter().enumerate() {
                let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
                if d <= 0.3 {
                    assert!(found.contains(&(i as u32)), "point {i} at {d} missed");
                }
            }
        }
    }
}
