//! The mass matrix of eq. 30, m_ij = Σ_k N_i(x_k) N_j(x_k) ρ_k V_k (nodal integration over the
//! quadrature points k: the fluid particles, and dummy wall particles where they extend the
//! domain), and its three treatments:
//!
//! - [`MassTreatment::Lumped`]: the physical particle masses M_i (the paper's choice);
//! - [`MassTreatment::RowSum`]: row-sum lumping, eq. 31, m_i = Σ_j m_ij over the fluid columns;
//! - [`MassTreatment::Consistent`]: the full matrix, solved for the accelerations by conjugate
//!   gradients warm-started from the previous step, preconditioned by the row sums.
//!
//! What the consistent treatment meets with nodal integration: m = Nᵀ Q N with N_kj = N_j(x_k)
//! the shape functions at the nodes, and N nearly annihilates particle-scale (checkerboard)
//! fields, so m is nearly singular. On a ±25 % jittered 14 × 14 patch (linear MLS, cubic
//! spline, h = 1.3 dx) its eigenvalues span 1.2e-4 … 11.7 (κ ≈ 1e5); in the elliptical drop (dx =
//! 0.05 m) CG stalls at a relative residual of 5e-2 after 200 iterations and 5e-3 after 3000,
//! and at step 2 after its 500 iterations for dx = 0.1 … 0.0125 m (1.2e-3 … 6.2e-2). Even a
//! solve that converged would give the nearly massless particle-scale modes accelerations
//! 1e5 times too large. So a scene asking for it is refused up front ([`CONSISTENT_REFUSAL`]);
//! the solver stays for code that builds a [`crate::simulation::Params`] itself and for the
//! measurement, and lumped and row-sum masses are the usable treatments.
//!
//! Wall nodes are not unknowns (their accelerations are prescribed, zero for fixed walls), so
//! only the fluid block of m_ij enters. The quadrature masses ρ_k V_k are the body-force weights
//! of the step, so that the body force of the same quadrature gives every particle exactly the
//! acceleration g when the forces are only gravity.
//!
//! Every pass is a per-node gather (rows of k, then through the transposed index for i), and the
//! CG dot products are summed block by block in a fixed order, so results do not depend on the
//! number of threads.

use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

type V2 = Vector<2>;

/// The mass matrix of a run (eq. 30–31).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassTreatment {
    /// Lumped, with the physical particle masses M_k (the paper's choice).
    #[default]
    Lumped,
    /// Row-sum lumping of m_ij (eq. 31).
    RowSum,
    /// The consistent m_ij, solved by conjugate gradients.
    Consistent,
}

impl MassTreatment {
    pub fn name(self) -> &'static str {
        match self {
            MassTreatment::Lumped => "lumped",
            MassTreatment::RowSum => "row_sum",
            MassTreatment::Consistent => "consistent",
        }
    }
}

/// Why a scene with `method.mass = "consistent"` is refused (measured; see the module text).
pub const CONSISTENT_REFUSAL: &str = "the consistent mass matrix of eq. 30 is nearly singular \
     with nodal integration (κ ≈ 1e5 on a jittered patch: the shape functions at the nodes \
     barely see particle-scale fields), and its CG solve stalls at a relative residual of 1e-3 \
     to 6e-2 in the elliptical drop; use \"lumped\" (the paper's) or \"row_sum\" (eq. 31)";

/// Relative residual at which CG stops: |f − m a| ≤ CG_TOLERANCE·|f|.
pub const CG_TOLERANCE: f64 = 1e-12;
/// Most CG iterations per step; a solve that needs more is reported.
pub const CG_MAX_ITERATIONS: usize = 500;

/// The shape functions and quadrature of one step, as the mass matrix reads them.
pub struct MassOperator<'a> {
    pub neighbours: &'a NeighbourList,
    /// `transpose[t]` for the entry t = (row i, neighbour k): the slot of i in row k.
    pub transpose: &'a [u32],
    /// N_j(x_k) per pair, aligned with `neighbours`.
    pub n: &'a [f64],
    /// Quadrature masses ρ_k V_k of every node (0 where a node is not a quadrature point).
    pub quadrature_mass: &'a [f64],
    pub n_fluid: usize,
}

impl MassOperator<'_> {
    /// u_k = Σ_{j fluid} N_j(x_k) a_j at every node k.
    fn interpolate(&self, a: &[V2], u: &mut [V2]) {
        let (nbrs, n, nf) = (self.neighbours, self.n, self.n_fluid);
        u.par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, uk)| {
                let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
                let mut s = V2::zeros();
                for (&j, &nj) in nbrs.indices[row.clone()].iter().zip(&n[row]) {
                    if (j as usize) < nf {
                        s += a[j as usize] * nj;
                    }
                }
                *uk = s;
            });
    }

    /// out_i = Σ_{k ∈ nbr(i)} N_i(x_k) ρ_k V_k u_k for the fluid particles i.
    fn project(&self, u: &[V2], out: &mut [V2]) {
        let (nbrs, tr, n, qm) = (
            self.neighbours,
            self.transpose,
            self.n,
            self.quadrature_mass,
        );
        out.par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, o)| {
                let mut s = V2::zeros();
                for slot in nbrs.offsets[i]..nbrs.offsets[i + 1] {
                    let k = nbrs.indices[slot] as usize;
                    s += u[k] * (n[tr[slot] as usize] * qm[k]);
                }
                *o = s;
            });
    }

    /// The row sums m_i = Σ_{j fluid} m_ij = Σ_k N_i(x_k) ρ_k V_k s_k with
    /// s_k = Σ_{j fluid} N_j(x_k) (eq. 31), for the fluid rows; `s` holds one value per node.
    pub fn row_sums(&self, s: &mut [f64], out: &mut [f64]) {
        let (nbrs, tr, n, qm, nf) = (
            self.neighbours,
            self.transpose,
            self.n,
            self.quadrature_mass,
            self.n_fluid,
        );
        s.par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, sk)| {
                *sk = (nbrs.offsets[k]..nbrs.offsets[k + 1])
                    .filter(|&slot| (nbrs.indices[slot] as usize) < nf)
                    .map(|slot| n[slot])
                    .sum();
            });
        out.par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, m)| {
                *m = (nbrs.offsets[i]..nbrs.offsets[i + 1])
                    .map(|slot| {
                        let k = nbrs.indices[slot] as usize;
                        n[tr[slot] as usize] * qm[k] * s[k]
                    })
                    .sum();
            });
    }

    /// m·a for the fluid accelerations a.
    fn apply(&self, a: &[V2], work: &mut [V2], out: &mut [V2]) {
        self.interpolate(a, work);
        self.project(work, out);
    }
}

/// Work buffers of the consistent solve, reused every step.
#[derive(Clone, Debug, Default)]
pub struct CgBuffers {
    r: Vec<V2>,
    p: Vec<V2>,
    q: Vec<V2>,
    z: Vec<V2>,
    node: Vec<V2>,
    /// Block partial sums of the dot products.
    partial: Vec<f64>,
}

impl CgBuffers {
    /// Heap bytes of the buffers.
    pub fn heap_bytes(&self) -> usize {
        use crate::simulation::memory::vec_bytes;
        [&self.r, &self.p, &self.q, &self.z, &self.node]
            .iter()
            .map(|v| vec_bytes(v))
            .sum::<usize>()
            + vec_bytes(&self.partial)
    }
}

/// Σ_i a_i·b_i summed per block of ROW_BLOCK in parallel and then over the blocks in order: the
/// same value for any thread count. `partial` is a work buffer.
fn dot(a: &[V2], b: &[V2], partial: &mut Vec<f64>) -> f64 {
    a.par_chunks(ROW_BLOCK)
        .zip(b.par_chunks(ROW_BLOCK))
        .map(|(x, y)| x.iter().zip(y).map(|(u, v)| u.dot(v)).sum::<f64>())
        .collect_into_vec(partial);
    partial.iter().sum()
}

/// Solves m a = f for the fluid accelerations by CG preconditioned with the row sums `diag`
/// (positive), starting from `a` (the previous step's solution). Returns the iterations taken,
/// or Err(relative residual) if it did not reach [`CG_TOLERANCE`].
pub fn solve_consistent(
    op: &MassOperator,
    f: &[V2],
    diag: &[f64],
    a: &mut [V2],
    buf: &mut CgBuffers,
) -> Result<usize, f64> {
    let nf = op.n_fluid;
    let nodes = op.neighbours.len();
    for v in [&mut buf.r, &mut buf.p, &mut buf.q, &mut buf.z] {
        v.resize(nf, V2::zeros());
    }
    buf.node.resize(nodes, V2::zeros());
    let CgBuffers {
        r,
        p,
        q,
        z,
        node,
        partial,
    } = buf;
    let norm_f = dot(f, f, partial).sqrt();
    if norm_f == 0.0 {
        a.iter_mut().for_each(|x| *x = V2::zeros());
        return Ok(0);
    }
    op.apply(a, node, q);
    r.par_iter_mut()
        .zip(f)
        .zip(q.par_iter())
        .for_each(|((r, f), q)| *r = f - q);
    let precondition = |r: &[V2], z: &mut [V2]| {
        z.par_iter_mut()
            .zip(r)
            .zip(diag)
            .for_each(|((z, r), d)| *z = r / *d);
    };
    precondition(r, z);
    p.copy_from_slice(z);
    let mut rz = dot(r, z, partial);
    for it in 0..CG_MAX_ITERATIONS {
        if dot(r, r, partial).sqrt() <= CG_TOLERANCE * norm_f {
            return Ok(it);
        }
        op.apply(p, node, q);
        let alpha = rz / dot(p, q, partial);
        a.par_iter_mut()
            .zip(r.par_iter_mut())
            .zip(p.par_iter().zip(q.par_iter()))
            .for_each(|((a, r), (p, q))| {
                *a += p * alpha;
                *r -= q * alpha;
            });
        precondition(r, z);
        let rz_new = dot(r, z, partial);
        let beta = rz_new / rz;
        rz = rz_new;
        p.par_iter_mut()
            .zip(z.par_iter())
            .for_each(|(p, z)| *p = z + *p * beta);
    }
    let res = dot(r, r, partial).sqrt() / norm_f;
    if res <= CG_TOLERANCE {
        Ok(CG_MAX_ITERATIONS)
    } else {
        Err(res)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::approx::{Cloud, Linear, Mls, ShapeFunctions, VolumeWeight};
    use crate::kernel::CubicSpline;
    use crate::neighbours::CellGrid;
    use rand::{Rng, SeedableRng};
    use rand_pcg::Pcg64;

    /// A jittered 14 × 14 patch with MLS linear shape functions and its transposed index.
    fn patch() -> (NeighbourList, Vec<u32>, ShapeFunctions<2>, Vec<f64>) {
        let (n, dx) = (14, 0.1);
        let mut rng = Pcg64::seed_from_u64(7);
        let pos: Vec<V2> = (0..n * n)
            .map(|k| {
                V2::new(
                    ((k % n) as f64 + 0.5 + rng.gen_range(-0.25..0.25)) * dx,
                    ((k / n) as f64 + 0.5 + rng.gen_range(-0.25..0.25)) * dx,
                )
            })
            .collect();
        let vol = vec![dx * dx; pos.len()];
        let h = 1.3 * dx;
        let grid = CellGrid::new(&pos, 2.0 * h);
        let nbrs = NeighbourList::query(&grid, &pos, 2.0 * h);
        let cloud = Cloud {
            positions: &pos,
            volumes: &vol,
            periodic: Default::default(),
        };
        let sf = ShapeFunctions::compute::<CubicSpline, Mls<Linear, VolumeWeight>>(
            h, &pos, &cloud, &nbrs,
        )
        .unwrap();
        let (mut rank, mut tr) = (Vec::new(), Vec::new());
        nbrs.transpose_into(&grid, &mut rank, &mut tr);
        let qm: Vec<f64> = (0..pos.len())
            .map(|k| 1000.0 * vol[k] * (1.0 + 0.01 * (k % 5) as f64))
            .collect();
        (nbrs, tr, sf, qm)
    }

    #[test]
    fn mass_matrix_is_symmetric_and_its_row_sums_are_m_times_one() {
        let (nbrs, tr, sf, qm) = patch();
        let nf = nbrs.len();
        let op = MassOperator {
            neighbours: &nbrs,
            transpose: &tr,
            n: &sf.n,
            quadrature_mass: &qm,
            n_fluid: nf,
        };
        let mut rng = Pcg64::seed_from_u64(3);
        let mut rand_field = || -> Vec<V2> {
            (0..nf)
                .map(|_| V2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
                .collect()
        };
        let (a, b) = (rand_field(), rand_field());
        let mut node = vec![V2::zeros(); nf];
        let (mut ma, mut mb) = (vec![V2::zeros(); nf], vec![V2::zeros(); nf]);
        op.apply(&a, &mut node, &mut ma);
        op.apply(&b, &mut node, &mut mb);
        let mut partial = Vec::new();
        let (bma, amb) = (dot(&b, &ma, &mut partial), dot(&a, &mb, &mut partial));
        let scale: f64 =
            ma.iter().map(|v| v.norm()).sum::<f64>() + mb.iter().map(|v| v.norm()).sum::<f64>();
        assert!(
            (bma - amb).abs() <= 64.0 * f64::EPSILON * scale,
            "{bma} vs {amb}"
        );

        // m·(1, 0) has the row sums in x; Σ_i m_i = Σ_k ρ_k V_k Σ_i N_i(x_k) = Σ_k ρ_k V_k
        let ones = vec![V2::new(1.0, 0.0); nf];
        op.apply(&ones, &mut node, &mut ma);
        let mut s = vec![0.0; nf];
        let mut rows = vec![0.0; nf];
        op.row_sums(&mut s, &mut rows);
        for (r, m) in rows.iter().zip(&ma) {
            assert!((r - m.x).abs() <= 64.0 * f64::EPSILON * r.abs() && m.y == 0.0);
        }
        let total: f64 = qm.iter().sum();
        let sum_rows: f64 = rows.iter().sum();
        assert!((sum_rows - total).abs() <= 1e3 * f64::EPSILON * total);
    }
}
