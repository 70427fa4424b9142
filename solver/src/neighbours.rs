//! Neighbour search by a cell-linked list.
//!
//! Particles are binned into square (cubic) cells of side ≥ the search radius and sorted by cell
//! (a counting sort), so that the particles of one cell are contiguous in memory. A query for a
//! point visits the 3^D cells around it. The result is a [`NeighbourList`] in compressed-row form:
//! for every query point k, the indices j of all particles with |x_k − x_j| < radius, in cell
//! order (deterministic, independent of the number of threads).
//!
//! On a periodic axis ([`CellGrid::periodic`]) the cells tile the period and wrap: a query near
//! one end visits the cells at the other, the distance is taken to the nearest image
//! ([`Periodicity`]), and the cells are still visited in increasing index order, so a row lists
//! its neighbours in the grid's cell order either way.

use crate::math::Vector;
use crate::par::ROW_BLOCK;
use crate::periodic::Periodicity;
use rayon::prelude::*;
use std::ops::Range;

/// Particles per task of the grid's parallel loops.
const BUILD_BLOCK: usize = 4096;

/// Particles binned into a uniform grid of cells, sorted by cell.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    origin: Vector<D>,
    /// The cells' side along each axis: the search radius (or a multiple) on an open axis, the
    /// period divided into whole cells on a periodic one.
    cell: [f64; D],
    dims: [usize; D],
    periodic: Periodicity<D>,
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
        Self::periodic(positions, radius, Periodicity::none())
    }

    /// As [`Self::new`], with the cells wrapping on the periodic axes of `periodic`. Every
    /// position must lie inside the period (as the drift keeps them).
    pub fn periodic(positions: &[Vector<D>], radius: f64, periodic: Periodicity<D>) -> Self {
        assert!(
            radius > 0.0 && radius.is_finite(),
            "search radius must be positive"
        );
        assert!(
            positions.len() < u32::MAX as usize,
            "too many particles for u32 indices"
        );
        // the bounding box: min and max are exact (and pass over NaN), so the box is the same
        // whatever order the reduction takes
        let (lo, hi) = positions
            .par_iter()
            .with_min_len(BUILD_BLOCK)
            .fold(
                || None,
                |acc: Option<(Vector<D>, Vector<D>)>, p| {
                    Some(acc.map_or((*p, *p), |(lo, hi)| (lo.inf(p), hi.sup(p))))
                },
            )
            .reduce(
                || None,
                |a, b| match (a, b) {
                    (Some((l1, h1)), Some((l2, h2))) => Some((l1.inf(&l2), h1.sup(&h2))),
                    (a, None) => a,
                    (None, b) => b,
                },
            )
            .unwrap_or((Vector::<D>::repeat(0.0), Vector::<D>::repeat(0.0)));
        let max_cells = 4 * positions.len() + 64;
        let mut lo = lo;
        let mut side = radius;
        let mut cell = [radius; D];
        let mut dims = [1usize; D];
        loop {
            let mut total = 1usize;
            for a in 0..D {
                if let Some((start, end)) = periodic.axis(a) {
                    // whole cells of side ≥ the radius across the period
                    dims[a] = (((end - start) / side).floor() as usize).max(1);
                    cell[a] = (end - start) / dims[a] as f64;
                    lo[a] = start;
                } else {
                    dims[a] = ((hi[a] - lo[a]) / side).floor() as usize + 1;
                    cell[a] = side;
                }
                total = total.saturating_mul(dims[a]);
            }
            if total <= max_cells {
                break;
            }
            side *= 2.0;
        }
        let ncells: usize = dims.iter().product();
        let mut grid = Self {
            origin: lo,
            cell,
            dims,
            periodic,
            starts: vec![0; ncells + 1],
            sorted: Vec::new(),
            sorted_pos: Vec::new(),
        };
        let cells: Vec<usize> = positions
            .par_iter()
            .with_min_len(BUILD_BLOCK)
            .map(|p| grid.cell_of(p))
            .collect();
        grid.sort_by_cell(positions, &cells);
        grid
    }

    /// The counting sort of the particles by cell (stable: by index within a cell) into
    /// `starts`, `sorted` and `sorted_pos`. The cells are split into one block per thread:
    /// each block counts its own cells, then, after the prefix sum, writes its own particles
    /// (a contiguous part of the sorted order; the blocks are cut so that the parts are about
    /// equal). The sort is unique, so the result is the same for any number of blocks.
    fn sort_by_cell(&mut self, positions: &[Vector<D>], cells: &[usize]) {
        let (n, ncells) = (positions.len(), self.starts.len() - 1);
        let blocks = rayon::current_num_threads().clamp(1, n.div_ceil(BUILD_BLOCK).max(1));
        // counts: starts[c + 1] = particles in cell c
        let per_block = ncells.div_ceil(blocks).max(1);
        self.starts[1..]
            .par_chunks_mut(per_block)
            .enumerate()
            .for_each(|(b, counts)| {
                let first = b * per_block;
                for &c in cells {
                    if let Some(k) = c.checked_sub(first).filter(|&k| k < counts.len()) {
                        counts[k] += 1;
                    }
                }
            });
        for c in 0..ncells {
            self.starts[c + 1] += self.starts[c];
        }
        // the blocks' cell ranges, cut where the sorted order passes b·n/blocks
        let starts = &self.starts;
        let bounds: Vec<usize> = (0..=blocks)
            .map(|b| {
                if b == blocks {
                    ncells
                } else {
                    starts[..ncells].partition_point(|&s| s < b * n / blocks)
                }
            })
            .collect();
        self.sorted = vec![0; n];
        self.sorted_pos = vec![Vector::<D>::repeat(0.0); n];
        let (mut ids, mut xs) = (&mut self.sorted[..], &mut self.sorted_pos[..]);
        let mut parts = Vec::with_capacity(blocks);
        for w in bounds.windows(2) {
            let len = starts[w[1]] - starts[w[0]];
            let (id, id_rest) = ids.split_at_mut(len);
            let (x, x_rest) = xs.split_at_mut(len);
            parts.push((w[0]..w[1], id, x));
            (ids, xs) = (id_rest, x_rest);
        }
        parts.into_par_iter().for_each(|(range, ids, xs)| {
            let base = starts[range.start];
            let mut next: Vec<usize> = starts[range.clone()].iter().map(|s| s - base).collect();
            for (i, &c) in cells.iter().enumerate() {
                if range.contains(&c) {
                    let slot = &mut next[c - range.start];
                    ids[*slot] = i as u32;
                    xs[*slot] = positions[i];
                    *slot += 1;
                }
            }
        });
    }

    /// Integer cell coordinates of a point, clamped into the grid.
    fn coords(&self, p: &Vector<D>) -> [usize; D] {
        let mut c = [0usize; D];
        for a in 0..D {
            // truncation is the floor for x > 0 (and a NaN goes to cell 0, as it would)
            let x = (p[a] - self.origin[a]) / self.cell[a];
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

    /// Calls `visit(j, x_j)` for every particle j with |x − x_j| < radius, x_j the image
    /// nearest x on a periodic axis. `radius` must not exceed the radius the grid was built
    /// for.
    #[inline]
    pub fn for_each_within(
        &self,
        x: &Vector<D>,
        radius: f64,
        mut visit: impl FnMut(u32, &Vector<D>),
    ) {
        let r2 = radius * radius;
        self.for_each_run(x, radius, |s| {
            for (&j, xj) in self.sorted[s.clone()].iter().zip(&self.sorted_pos[s]) {
                let xj = self.periodic.near(*xj, *x);
                if (x - xj).norm_squared() < r2 {
                    visit(j, &xj);
                }
            }
        });
    }

    /// Appends to `out` every particle j with |x − x_j| < radius, in the order of
    /// [`Self::for_each_within`]. Branch-free: each candidate is written and the length moves
    /// on only for those within reach (about a third of the candidates of the 3^D cells, whose
    /// taken-or-not branch the processor cannot predict).
    #[inline]
    pub fn collect_within(&self, x: &Vector<D>, radius: f64, out: &mut Vec<u32>) {
        let r2 = radius * radius;
        let mut candidates = 0;
        self.for_each_run(x, radius, |s| candidates += s.len());
        let mut len = out.len();
        out.resize(len + candidates, 0);
        let buf = &mut out[..];
        self.for_each_run(x, radius, |s| {
            for (&j, xj) in self.sorted[s.clone()].iter().zip(&self.sorted_pos[s]) {
                buf[len] = j;
                len += usize::from((x - self.periodic.near(*xj, *x)).norm_squared() < r2);
            }
        });
        out.truncate(len);
    }

    /// Calls `run(s)` for every run of `sorted` indices s holding the particles of the cells
    /// that overlap the box [x − r, x + r] along axis 0, in cell order; a point outside the
    /// grid still finds the particles of the border cells within reach.
    #[inline]
    fn for_each_run(&self, x: &Vector<D>, radius: f64, mut run: impl FnMut(Range<usize>)) {
        if self.sorted.is_empty() {
            return;
        }
        if self.periodic.any() {
            return self.for_each_wrapped_run(x, radius, run);
        }
        let lo = self.coords(&x.add_scalar(-radius));
        let hi = self.coords(&x.add_scalar(radius));
        let mut c = lo;
        loop {
            // the run of cells along axis 0 is one contiguous slice
            let mut base = 0;
            for a in (1..D).rev() {
                base = base * self.dims[a] + c[a];
            }
            base *= self.dims[0];
            run(self.starts[base + lo[0]]..self.starts[base + hi[0] + 1]);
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

impl<const D: usize> CellGrid<D> {
    /// [`Self::for_each_run`] on a grid with a periodic axis: the cell coordinates along each
    /// axis that the box [x − r, x + r] overlaps, wrapped on a periodic axis, sorted and
    /// without repeats (a period of one or two cells), then visited in increasing cell index,
    /// axis 0 in runs of consecutive cells.
    fn for_each_wrapped_run(&self, x: &Vector<D>, radius: f64, mut run: impl FnMut(Range<usize>)) {
        let (lo, hi) = (
            self.coords(&x.add_scalar(-radius)),
            self.coords(&x.add_scalar(radius)),
        );
        // at most three cells per axis: the radius is at most a cell's side
        let mut axes = [([0usize; 3], 0usize); D];
        for a in 0..D {
            let (list, n) = &mut axes[a];
            if self.periodic.axis(a).is_some() {
                let dims = self.dims[a] as i64;
                let c = ((x[a] - self.origin[a]) / self.cell[a]).floor() as i64;
                let span = (radius / self.cell[a]).ceil() as i64;
                for k in (c - span)..=(c + span) {
                    let w = k.rem_euclid(dims) as usize;
                    if !list[..*n].contains(&w) {
                        list[*n] = w;
                        *n += 1;
                    }
                }
                list[..*n].sort_unstable();
            } else {
                for c in lo[a]..=hi[a] {
                    list[*n] = c;
                    *n += 1;
                }
            }
        }
        let mut at = [0usize; D];
        loop {
            let mut base = 0;
            for a in (1..D).rev() {
                base = base * self.dims[a] + axes[a].0[at[a]];
            }
            base *= self.dims[0];
            // axis 0 in runs of consecutive cells
            let (cells, n) = &axes[0];
            let mut k = 0;
            while k < *n {
                let first = cells[k];
                while k + 1 < *n && cells[k + 1] == cells[k] + 1 {
                    k += 1;
                }
                run(self.starts[base + first]..self.starts[base + cells[k] + 1]);
                k += 1;
            }
            let mut a = 1;
            loop {
                if a == D {
                    return;
                }
                if at[a] + 1 < axes[a].1 {
                    at[a] += 1;
                    break;
                }
                at[a] = 0;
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
            grid.cell.iter().all(|&c| radius <= c),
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
                    grid.collect_within(&points[b * ROW_BLOCK + r], radius, buf);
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
