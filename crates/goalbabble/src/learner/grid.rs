//! A uniform hash grid over the task space: the neighbour search that keeps an LLM step cheap when
//! there are thousands of prototypes. Cells have the size of the query radius, so every point
//! within that radius of `x` lies in the `3^n` cells around `x`'s cell. The memory's k-nearest
//! search ([`crate::learner::Memory`]) walks it ring by ring ([`Grid::for_each_in_ring`]).

use rustc_hash::FxHashMap;

/// The most coordinates a cell key holds. A task space with more is bucketed by its first
/// `KEY_DIMS` coordinates: distances in them bound the full distances from below, so every search
/// stays exact, only less selective.
const KEY_DIMS: usize = 4;

/// A cell's integer coordinates, unused ones 0: a fixed-size key hashes and compares without
/// allocating or following a pointer.
type Key = [i64; KEY_DIMS];

/// Prototype ids bucketed by grid cell.
#[derive(Debug, Clone)]
pub struct Grid {
    cell: f64,
    /// Coordinates in the key: `min(n, KEY_DIMS)`.
    dims: usize,
    cells: FxHashMap<Key, Vec<u32>>,
}

impl Grid {
    /// An empty grid over `n` dimensions with cells of edge `cell` (> 0).
    pub fn new(n: usize, cell: f64) -> Self {
        Self {
            cell,
            dims: n.min(KEY_DIMS),
            cells: FxHashMap::default(),
        }
    }

    /// The cell edge length (the query radius it serves).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn cell_of(&self, x: &[f64]) -> Key {
        let mut key = [0; KEY_DIMS];
        for (o, v) in key.iter_mut().zip(x).take(self.dims) {
            // Saturating float→int cast: far-away points share the outermost cells, still correct.
            *o = (v / self.cell).floor() as i64;
        }
        key
    }

    /// Adds prototype `id` at position `c`.
    pub fn insert(&mut self, id: u32, c: &[f64]) {
        let key = self.cell_of(c);
        self.cells.entry(key).or_default().push(id);
    }

    /// The coordinates the cells are keyed by: the first `min(n, 4)`.
    pub fn key_dims(&self) -> usize {
        self.dims
    }

    /// Number of occupied cells.
    pub fn occupied(&self) -> usize {
        self.cells.len()
    }

    /// Calls `f` with the ids of the cell `base + offset` (first `dims` coordinates), if occupied.
    fn visit(&self, base: &Key, offset: &Key, f: &mut impl FnMut(u32)) {
        let mut key = [0; KEY_DIMS];
        for i in 0..self.dims {
            key[i] = base[i].saturating_add(offset[i]);
        }
        if let Some(bucket) = self.cells.get(&key) {
            bucket.iter().for_each(|&id| f(id));
        }
    }

    /// Calls `f` with every id in the cells at Chebyshev distance exactly `r` (in cells) from `x`'s
    /// cell: `(2r+1)^d − (2r−1)^d` cells (`d` = [`Grid::key_dims`]), in odometer order (first
    /// coordinate fastest). Every point in a ring beyond `r` lies farther than `r · cell` from `x`.
    /// Allocation-free.
    pub fn for_each_in_ring(&self, x: &[f64], r: i64, mut f: impl FnMut(u32)) {
        let d = self.dims;
        let base = self.cell_of(x);
        if r == 0 || d == 0 {
            self.visit(&base, &[0; KEY_DIMS], &mut f);
            return;
        }
        let mut offset = [0; KEY_DIMS];
        offset[..d].iter_mut().for_each(|o| *o = -r);
        // How many of the coordinates 1.. lie on the ring (|offset| = r).
        let mut on_ring = d - 1;
        loop {
            if on_ring > 0 {
                // Some other coordinate is on the ring: the whole row of the first coordinate.
                for o0 in -r..=r {
                    offset[0] = o0;
                    self.visit(&base, &offset, &mut f);
                }
            } else {
                // No other coordinate is: only the row's two ends are ring cells.
                offset[0] = -r;
                self.visit(&base, &offset, &mut f);
                offset[0] = r;
                self.visit(&base, &offset, &mut f);
            }
            // Odometer over coordinates 1..d of {-r, …, r}.
            let mut i = 1;
            loop {
                if i >= d {
                    return;
                }
                if offset[i] < r {
                    if offset[i] == -r {
                        on_ring -= 1;
                    }
                    offset[i] += 1;
                    if offset[i] == r {
                        on_ring += 1;
                    }
                    break;
                }
                offset[i] = -r;
                i += 1;
            }
        }
    }

    /// The distance from `x` to the outside of the box of cells within `r` of `x`'s cell: every
    /// point of a ring beyond `r` is at least this far from `x`.
    pub fn ring_clearance(&self, x: &[f64], r: i64) -> f64 {
        x.iter()
            .take(self.dims)
            .map(|&v| {
                let base = (v / self.cell).floor();
                let lo = v - (base - r as f64) * self.cell;
                let hi = (base + r as f64 + 1.0) * self.cell - v;
                lo.min(hi)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Calls `f` with every id in the `3^n` cells around `x` (a superset of those within one cell
    /// edge of `x`), in odometer order (first coordinate fastest). Allocation-free.
    pub fn for_each_candidate(&self, x: &[f64], mut f: impl FnMut(u32)) {
        let d = self.dims;
        let base = self.cell_of(x);
        let mut offset = [0; KEY_DIMS];
        offset[..d].iter_mut().for_each(|o| *o = -1);
        loop {
            self.visit(&base, &offset, &mut f);
            // Odometer over {-1, 0, 1}^d.
            let mut i = 0;
            loop {
                if i >= d {
                    return;
                }
                if offset[i] < 1 {
                    offset[i] += 1;
                    break;
                }
                offset[i] = -1;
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
        for r in 0..12 {
            let mut ring = vec![];
            g.for_each_in_ring(&x, r, |id| ring.push(id));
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
            g.for_each_candidate(&q, |id| found.push(id));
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
