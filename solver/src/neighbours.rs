//! Neighbour search by a cell-linked list.
//!
//! Particles are binned into square (cubic) cells of side ≥ the search radius and sorted by cell
//! (a counting sort), so that the particles of one cell are contiguous in memory. A query for a
//! point visits the 3^D cells around it. The result is a [`NeighbourList`] in compressed-row form:
//! for every query point k, the indices j of all particles with |x_k − x_j| < radius, in cell
//! order (deterministic, independent of the number of threads).

use crate::math::Vector;
use crate::par::ROW_BLOCK;
use rayon::prelude::*;

/// Particles binned into a uniform grid of cells, sorted by cell.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    cell: f64,
    dims: [usize; D],
    /// `starts[c]..starts[c + 1]` is the range of `sorted` holding the particles of cell c.
    starts: Vec<usize>,
    /// particle indices sorted by cell
    sorted: Vec<u32>,
    /// positions in `sorted` order, for locality during queries
    sorted_pos: Vec<Vector<D>>,
}

impl<const D: usize> CellGrid<D> {
    /// Bins `positions` into cells of side at least `radius` (m). The cell side grows beyond the
    /// radius only when a sparse, spread-out cloud would otherwise need more than about 4 cells
    /// per particle; queries stay exact either way.
    pub fn new(positions: &[Vector<D>], radius: f64) -> Self {
        assert!(
            radius > 0.0 && radius.is_finite(),
            "search radius must be positive"
        );
        assert!(
            positions.len() < u32::MAX as usize,
            "too many particles for u32 indices"
        );
        let (mut lo, mut hi) = (Vector::<D>::repeat(0.0), Vector::<D>::repeat(0.0));
        if let Some(first) = positions.first() {
            lo = *first;
            hi = *first;
            for p in positions {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        }
        let max_cells = 4 * positions.len() + 64;
        let mut cell = radius;
        let mut dims = [1usize; D];
        loop {
            let mut total = 1usize;
            for a in 0..D {
                dims[a] = ((hi[a] - lo[a]) / cell).floor() as usize + 1;
                total = total.saturating_mul(dims[a]);
            }
            if total <= max_cells {
                break;
            }
            cell *= 2.0;
        }
        let ncells: usize = dims.iter().product();
        let mut grid = Self {
            origin: lo,
            cell,
            dims,
            starts: vec![0; ncells + 1],
            sorted: Vec::with_capacity(positions.len()),
            sorted_pos: Vec::with_capacity(positions.len()),
        };
        let cells: Vec<usize> = positions.iter().map(|p| grid.cell_of(p)).collect();
        for &c in &cells {
            grid.starts[c + 1] += 1;
        }
        for c in 0..ncells {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut next = grid.starts.clone();
        grid.sorted.resize(positions.len(), 0);
        for (i, &c) in cells.iter().enumerate() {
            grid.sorted[next[c]] = i as u32;
            next[c] += 1;
        }
        grid.sorted_pos = grid.sorted.iter().map(|&i| positions[i as usize]).collect();
        grid
    }

    /// Integer cell coordinates of a point, clamped into the grid.
    fn coords(&self, p: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            let x = ((p[a] - self.origin[a]) / self.cell).floor();
            c[a] = if x <= 0.0 {
                0
            } else {
                (x as usize).min(self.dims[a] - 1)
            };
        }
        c
    }

    fn cell_of(&self, p: &Vector<D>) -> usize {
        let c = self.coords(p);
        let mut idx = 0;
        for a in (0..D).rev() {
            idx = idx * self.dims[a] + c[a];
        }
        idx
    }

    /// Particle indices in cell order: the order that keeps neighbours close in memory.
    pub fn sorted_indices(&self) -> &[u32] {
        &self.sorted
    }

    /// Calls `visit(j, x_j)` for every particle j with |x − x_j| < radius. `radius` must not
    /// exceed the radius the grid was built for.
    #[inline]
    pub fn for_each_within(
        &self,
        x: &Vector<D>,
        radius: f64,
        mut visit: impl FnMut(u32, &Vector<D>),
    ) {
        if self.sorted.is_empty() {
            return;
        }
        let r2 = radius * radius;
        // Cells overlapping the box [x − r, x + r]; a query point outside the grid still finds
        // the particles of the border cells within reach.
        let lo = self.coords(&x.add_scalar(-radius));
        let hi = self.coords(&x.add_scalar(radius));
        let mut c = lo;
        loop {
            // visit the run of cells along axis 0 in one contiguous slice
            let mut base = 0;
            for a in (1..D).rev() {
                base = base * self.dims[a] + c[a];
            }
            base *= self.dims[0];
            let start = self.starts[base + lo[0]];
            let end = self.starts[base + hi[0] + 1];
            for s in start..end {
                let xj = &self.sorted_pos[s];
                if (x - xj).norm_squared() < r2 {
                    visit(self.sorted[s], xj);
                }
            }
            // advance the odometer over axes 1..D
            let mut a = 1;
            loop {
                if a == D {
                    return;
                }
                if c[a] < hi[a] {
                    c[a] += 1;
                    break;
                }
                c[a] = lo[a];
                a += 1;
            }
        }
    }
}

/// For every query point k, the particles j with |x_k − x_j| < radius, in compressed rows.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Row k is `indices[offsets[k]..offsets[k + 1]]`.
    pub offsets: Vec<usize>,
    /// Neighbour particle indices.
    pub indices: Vec<u32>,
    /// Work buffers of [`NeighbourList::rebuild`]: the rows of each block of [`ROW_BLOCK`]
    /// points, kept between rebuilds.
    blocks: Vec<Vec<u32>>,
}

impl PartialEq for NeighbourList {
    fn eq(&self, other: &Self) -> bool {
        self.offsets == other.offsets && self.indices == other.indices
    }
}

impl NeighbourList {
    /// Neighbours of every point of `points` among the particles binned in `grid`.
    pub fn query<const D: usize>(grid: &CellGrid<D>, points: &[Vector<D>], radius: f64) -> Self {
        let mut list = Self::default();
        list.rebuild(grid, points, radius);
        list
    }

    /// Neighbours of every particle among the particles themselves (each particle is its own
    /// neighbour).
    pub fn of_particles<const D: usize>(positions: &[Vector<D>], radius: f64) -> Self {
        let grid = CellGrid::new(positions, radius);
        Self::query(&grid, positions, radius)
    }

    /// Recomputes the list in place, reusing its allocations.
    pub fn rebuild<const D: usize>(
        &mut self,
        grid: &CellGrid<D>,
        points: &[Vector<D>],
        radius: f64,
    ) {
        assert!(
            radius <= grid.cell,
            "query radius exceeds the grid's cell size"
        );
        // one query per point: each block of rows collects its neighbours in its own buffer
        // and its row lengths in `offsets`, then the buffers are laid end to end
        let n = points.len();
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        self.blocks.resize_with(n.div_ceil(ROW_BLOCK), Vec::new);
        self.blocks
            .par_iter_mut()
            .zip(self.offsets[1..].par_chunks_mut(ROW_BLOCK))
            .enumerate()
            .for_each(|(b, (buf, counts))| {
                buf.clear();
                for (r, count) in counts.iter_mut().enumerate() {
                    let before = buf.len();
                    grid.for_each_within(&points[b * ROW_BLOCK + r], radius, |j, _| buf.push(j));
                    *count = buf.len() - before;
                }
            });
        for k in 0..n {
            self.offsets[k + 1] += self.offsets[k];
        }
        self.indices.clear();
        crate::par::resize_exact(&mut self.indices, self.offsets[n], 0);
        let mut rest = &mut self.indices[..];
        let mut parts = Vec::with_capacity(self.blocks.len());
        for buf in &self.blocks {
            let (part, tail) = rest.split_at_mut(buf.len());
            parts.push(part);
            rest = tail;
        }
        parts
            .into_par_iter()
            .zip(&self.blocks)
            .for_each(|(part, buf)| part.copy_from_slice(buf));
    }

    /// Number of rows (query points).
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// True when there are no query points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of (point, neighbour) pairs.
    pub fn pairs(&self) -> usize {
        self.indices.len()
    }

    /// Heap bytes of the per-row arrays (the offsets).
    pub fn row_bytes(&self) -> usize {
        self.offsets.capacity() * std::mem::size_of::<usize>()
    }

    /// Heap bytes of the per-pair arrays: the indices and the rebuild's block buffers.
    pub fn pair_bytes(&self) -> usize {
        let blocks: usize = self.blocks.iter().map(|b| b.capacity() * 4).sum();
        self.indices.capacity() * 4
            + blocks
            + self.blocks.capacity() * std::mem::size_of::<Vec<u32>>()
    }

    /// The neighbours of point k.
    #[inline]
    pub fn row(&self, k: usize) -> &[u32] {
        &self.indices[self.offsets[k]..self.offsets[k + 1]]
    }

    /// The transposed index of a symmetric list (the particles' neighbours among themselves,
    /// built from `grid`): `out[t]` for the entry t = (row i, neighbour k) is the slot of i in
    /// row k. Every row lists its neighbours in the grid's cell order, which a single sweep
    /// over the rows in that order exploits; `rank` is a work buffer (one cursor per row).
    /// Sequential, O(pairs). Panics if the row lengths are not those of a symmetric list.
    pub fn transpose_into<const D: usize>(
        &self,
        grid: &CellGrid<D>,
        rank: &mut Vec<u32>,
        out: &mut Vec<u32>,
    ) {
        // Visiting the rows i in the grid's cell order, the m-th visit to a neighbour k comes
        // from the m-th entry of row k (its entries are in that order too, and the list is
        // symmetric): a cursor per row hands out the slots in one sweep over the pairs.
        let cursor = rank;
        cursor.clear();
        cursor.extend(self.offsets[..self.len()].iter().map(|&o| o as u32));
        crate::par::resize_exact(out, self.pairs(), 0);
        assert!(
            self.pairs() < u32::MAX as usize,
            "too many pairs for u32 slots"
        );
        for &i in grid.sorted_indices() {
            let i = i as usize;
            let row = self.offsets[i]..self.offsets[i + 1];
            for (slot, &k) in out[row.clone()].iter_mut().zip(&self.indices[row]) {
                *slot = cursor[k as usize];
                cursor[k as usize] += 1;
            }
        }
        // every row handed out exactly its own slots
        let symmetric = (0..self.len()).all(|k| cursor[k] as usize == self.offsets[k + 1]);
        assert!(symmetric, "neighbour rows are not symmetric");
    }
}

#[cfg(test)]
mod tests;
