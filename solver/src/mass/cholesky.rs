//! The consistent mass matrix m_ij = Σ_k N_i(x_k) N_j(x_k) ρ_k V_k (eq. 30) assembled over the
//! fluid block and factorised, m = L Lᵀ, by faer's sparse Cholesky decomposition: the pattern
//! and its fill-reducing ordering when the neighbour rows are rebuilt, the values and the
//! numeric factor every step (the shape functions move with the particles). A solve is
//! accepted when its normwise backward error against the matrix-free product
//! ([`MassOperator::apply`], the same matrix summed in another order), ‖f − m a‖ / (‖m‖∞ ‖a‖ +
//! ‖f‖), is within [`CONSISTENT_TOLERANCE`], after up to [`MAX_REFINEMENTS`] steps of iterative
//! refinement. The backward error, not the relative residual ‖f − m a‖/‖f‖: on the nearly
//! singular m of nodal integration the accelerations of its particle-scale modes are large, and
//! no solve in floating point brings that residual below ε κ(m); the backward error is what a
//! correct factorisation of the right matrix guarantees, and an assembly that missed or
//! misplaced an entry fails it by orders of magnitude.
//!
//! Every column is summed in a fixed order (its row's quadrature points, then theirs), and the
//! factorisation and the triangular solves run on one thread, so the bits do not depend on the
//! thread count.

use super::cg::dot;
use super::MassOperator;
use crate::math::Vector;
use crate::par::ROW_BLOCK;
use faer::linalg::solvers::SolveCore;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Side};
use rayon::prelude::*;

type V2 = Vector<2>;

/// Normwise backward error a consistent solve must reach: ‖f − m a‖ ≤ CONSISTENT_TOLERANCE ·
/// (‖m‖∞ ‖a‖ + ‖f‖), with the matrix-free product for m a (2-norms over the fluid).
pub const CONSISTENT_TOLERANCE: f64 = 1e-12;
/// Iterative-refinement steps (solve m δ = f − m a, a += δ) before a solve is refused.
pub const MAX_REFINEMENTS: usize = 3;

/// The pattern, the values, the symbolic factor and the work arrays of the consistent solve.
#[derive(Clone, Debug, Default)]
pub struct ConsistentSolver {
    /// The neighbour rebuild the pattern was built at.
    built_at: Option<u64>,
    /// The lower triangle (rows j ≥ i of column i) over the fluid nodes, in compressed
    /// columns with sorted rows.
    pattern: Option<SymbolicSparseColMat<usize>>,
    symbolic: Option<SymbolicLlt<usize>>,
    values: Vec<f64>,
    /// Two right-hand sides (x and y), column-major.
    rhs: Vec<f64>,
    residual: Vec<V2>,
    product: Vec<V2>,
    node: Vec<V2>,
    partial: Vec<f64>,
}

/// What went wrong in a consistent solve.
#[derive(Clone, Debug, PartialEq)]
pub enum ConsistentFailure {
    /// The numeric factorisation found m not positive definite.
    NotPositiveDefinite,
    /// The backward error stayed above [`CONSISTENT_TOLERANCE`] (the one reached).
    Residual(f64),
}

impl ConsistentSolver {
    /// Heap bytes of the pattern, values and work arrays (the factor's own storage aside).
    pub fn heap_bytes(&self) -> usize {
        use crate::simulation::memory::vec_bytes;
        let pattern = self.pattern.as_ref().map_or(0, |p| {
            std::mem::size_of::<usize>() * (p.col_ptr().len() + p.row_idx().len())
        });
        pattern
            + vec_bytes(&self.values)
            + vec_bytes(&self.residual)
            + vec_bytes(&self.product)
            + vec_bytes(&self.node)
            + vec_bytes(&self.partial)
            + vec_bytes(&self.rhs)
    }

    /// Stored entries of the lower triangle of m (0 before the first solve).
    pub fn entries(&self) -> usize {
        self.values.len()
    }

    /// Solves m a = f for the fluid accelerations; `rebuild` counts the neighbour rebuilds (the
    /// pattern is rebuilt when it moves). Returns the refinement steps taken.
    pub fn solve(
        &mut self,
        op: &MassOperator,
        rebuild: u64,
        f: &[V2],
        a: &mut [V2],
    ) -> Result<usize, ConsistentFailure> {
        let nf = op.n_fluid;
        if self.built_at != Some(rebuild) || self.pattern.is_none() {
            let pattern = lower_pattern(op);
            self.symbolic = Some(
                SymbolicLlt::try_new(pattern.as_ref(), Side::Lower)
                    .expect("a symbolic Cholesky of a valid pattern"),
            );
            self.pattern = Some(pattern);
            self.built_at = Some(rebuild);
        }
        let pattern = self.pattern.as_ref().expect("built above");
        assemble(op, pattern, &mut self.values);
        let matrix = SparseColMatRef::new(pattern.as_ref(), &self.values);
        let symbolic = self.symbolic.clone().expect("built above");
        let llt = Llt::try_new_with_symbolic(symbolic, matrix, Side::Lower)
            .map_err(|_| ConsistentFailure::NotPositiveDefinite)?;

        let norm_f = dot(f, f, &mut self.partial).sqrt();
        if norm_f == 0.0 {
            a.iter_mut().for_each(|x| *x = V2::zeros());
            return Ok(0);
        }
        self.rhs.resize(2 * nf, 0.0);
        let solve = |rhs: &mut [f64], b: &[V2], out: &mut [V2], add: bool| {
            for (i, v) in b.iter().enumerate() {
                rhs[i] = v.x;
                rhs[nf + i] = v.y;
            }
            llt.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(rhs, nf, 2));
            for (i, o) in out.iter_mut().enumerate() {
                let d = V2::new(rhs[i], rhs[nf + i]);
                *o = if add { *o + d } else { d };
            }
        };
        solve(&mut self.rhs, f, a, false);
        self.residual.resize(nf, V2::zeros());
        self.product.resize(nf, V2::zeros());
        self.node.resize(op.neighbours.len(), V2::zeros());
        let norm_m = infinity_norm(pattern, &self.values);
        for refinement in 0..=MAX_REFINEMENTS {
            op.apply(a, &mut self.node, &mut self.product);
            for ((r, f), p) in self.residual.iter_mut().zip(f).zip(&self.product) {
                *r = f - p;
            }
            let norm_a = dot(a, a, &mut self.partial).sqrt();
            let res = dot(&self.residual, &self.residual, &mut self.partial).sqrt()
                / (norm_m * norm_a + norm_f);
            if res <= CONSISTENT_TOLERANCE {
                return Ok(refinement);
            }
            if refinement == MAX_REFINEMENTS {
                return Err(ConsistentFailure::Residual(res));
            }
            solve(&mut self.rhs, &self.residual, a, true);
        }
        unreachable!("the loop returns at its last pass")
    }
}

/// ‖m‖∞ = ‖m‖₁ (m symmetric) from its lower triangle.
fn infinity_norm(pattern: &SymbolicSparseColMat<usize>, values: &[f64]) -> f64 {
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    let mut sums = vec![0.0; col_ptr.len() - 1];
    for i in 0..sums.len() {
        for t in col_ptr[i]..col_ptr[i + 1] {
            let (j, v) = (row_idx[t], values[t].abs());
            sums[i] += v;
            if j != i {
                sums[j] += v;
            }
        }
    }
    sums.into_iter().fold(0.0, f64::max)
}

/// Rows j ≥ i of column i where m_ij can be nonzero: the fluid nodes j in the rows of the
/// quadrature points k in the row of i.
fn lower_pattern(op: &MassOperator) -> SymbolicSparseColMat<usize> {
    let (nbrs, nf) = (op.neighbours, op.n_fluid);
    let columns: Vec<Vec<usize>> = (0..nf)
        .into_par_iter()
        .map(|i| {
            let mut rows: Vec<usize> = nbrs.indices[nbrs.offsets[i]..nbrs.offsets[i + 1]]
                .iter()
                .flat_map(|&k| {
                    let k = k as usize;
                    nbrs.indices[nbrs.offsets[k]..nbrs.offsets[k + 1]].iter()
                })
                .map(|&j| j as usize)
                .filter(|&j| j >= i && j < nf)
                .collect();
            rows.sort_unstable();
            rows.dedup();
            rows
        })
        .collect();
    let mut col_ptr = Vec::with_capacity(nf + 1);
    col_ptr.push(0);
    let mut row_idx = Vec::with_capacity(columns.iter().map(Vec::len).sum());
    for c in &columns {
        row_idx.extend_from_slice(c);
        col_ptr.push(row_idx.len());
    }
    SymbolicSparseColMat::new_checked(nf, nf, col_ptr, None, row_idx)
}

/// The values of m_ij on `pattern`: column i is Σ_{k ∈ row i} N_i(x_k) ρ_k V_k Σ_{j ∈ row k}
/// N_j(x_k) e_j, summed into a dense scratch column of the thread and read off at the pattern.
fn assemble(op: &MassOperator, pattern: &SymbolicSparseColMat<usize>, values: &mut Vec<f64>) {
    let (nbrs, tr, n, qm, nf) = (
        op.neighbours,
        op.transpose,
        op.n,
        op.quadrature_mass,
        op.n_fluid,
    );
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    values.resize(row_idx.len(), 0.0);
    let mut columns: Vec<&mut [f64]> = Vec::with_capacity(nf);
    let mut rest = values.as_mut_slice();
    for i in 0..nf {
        let (c, r) = rest.split_at_mut(col_ptr[i + 1] - col_ptr[i]);
        columns.push(c);
        rest = r;
    }
    // at least a row block per task, so that the dense scratch column (nf values) is made a
    // bounded number of times per step
    columns
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each_init(
            || vec![0.0; nf],
            |dense, (i, column)| {
                for slot in nbrs.offsets[i]..nbrs.offsets[i + 1] {
                    let k = nbrs.indices[slot] as usize;
                    let w = n[tr[slot] as usize] * qm[k];
                    if w == 0.0 {
                        continue;
                    }
                    let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
                    for (&j, &nj) in nbrs.indices[row.clone()].iter().zip(&n[row]) {
                        let j = j as usize;
                        if j >= i && j < nf {
                            dense[j] += w * nj;
                        }
                    }
                }
                for (v, &j) in column.iter_mut().zip(&row_idx[col_ptr[i]..col_ptr[i + 1]]) {
                    *v = dense[j];
                    dense[j] = 0.0;
                }
            },
        );
}
