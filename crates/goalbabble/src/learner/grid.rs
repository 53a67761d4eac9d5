//! A uniform hash grid over the task space: the neighbour search that keeps an LLM step cheap when
//! there are thousands of prototypes. Cells have the size of the query radius, so every point
//! within that radius of `x` lies in the `3^n` cells around `x`'s cell.

use std::collections::HashMap;

/// Prototype ids bucketed by grid cell.
#[derive(Debug, Clone)]
pub struct Grid {
    cell: f64,
    cells: HashMap<Box<[i64]>, Vec<u32>>,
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
            cells: HashMap::new(),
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
