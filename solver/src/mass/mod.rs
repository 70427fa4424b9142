//! The mass matrix of eq. 30, m_ij = Σ_k N_i(x_k) N_j(x_k) ρ_k V_k (nodal integration over the
//! quadrature points k: the fluid particles, and dummy wall particles where they extend the
//! domain), and its treatments ([`MassTreatment`]):
//!
//! - lumped: the physical particle masses M_i (the paper's choice);
//! - row-sum lumping, eq. 31, m_i = Σ_j m_ij over the fluid columns;
//! - consistent: the full matrix, factorised by a sparse Cholesky decomposition every step
//!   ([`cholesky`]) and its solution checked against the matrix-free product to
//!   [`CONSISTENT_TOLERANCE`];
//! - mixed: M_α = (1 − α) diag(M_i) + α m_ij (Krieg & Key 1973), solved by conjugate gradients
//!   preconditioned by its row sums ([`cg`]).
//!
//! What the consistent treatment meets with nodal integration: m = Nᵀ Q N with N_kj = N_j(x_k)
//! the shape functions at the nodes, and N nearly annihilates particle-scale (checkerboard)
//! fields, so m is nearly singular. On a ±25 % jittered 14 × 14 patch (linear MLS, cubic
//! spline, h = 1.3 dx) its eigenvalues span 1.2e-4 … 11.7 (κ ≈ 1e5); in the elliptical drop (dx =
//! 0.05 m) CG preconditioned by the row sums stalls at a relative residual of 5e-2 after 200
//! iterations and 5e-3 after 3000. A direct factorisation does not care: its residual is
//! round-off times ‖m‖‖a‖ whatever κ is, which is why the consistent treatment is factorised.
//! Whether the flow then lives with the particle-scale modes' small masses is what the
//! `mass_matrix` study and the variant rows of the other studies measure. Any α < 1 bounds the
//! mixed matrix's smallest eigenvalue by (1 − α) min M_i, so CG converges on it in a few dozen
//! iterations.
//!
//! Wall nodes are not unknowns (their accelerations are prescribed, zero for fixed walls), so
//! only the fluid block of m_ij enters. The quadrature masses ρ_k V_k are the body-force weights
//! of the step, so that the body force of the same quadrature gives every particle exactly the
//! acceleration g when the forces are only gravity.
//!
//! Every pass is a per-node gather (rows of k, then through the transposed index for i), the
//! CG dot products are summed block by block in a fixed order, and the factorisation runs on
//! one thread, so results do not depend on the number of threads.

pub mod cg;
pub mod cholesky;

pub use cg::{solve_mixed, CgBuffers, CG_MAX_ITERATIONS, CG_TOLERANCE};
pub use cholesky::{ConsistentSolver, CONSISTENT_TOLERANCE};

use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::ROW_BLOCK;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

type V2 = Vector<2>;

/// α of the mixed mass when a scene or the command line gives none.
pub const DEFAULT_MASS_MIX: f64 = 0.5;

/// The mass matrix of a run (eq. 30–31).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MassTreatment {
    /// Lumped, with the physical particle masses M_k (the paper's choice).
    #[default]
    Lumped,
    /// Row-sum lumping of m_ij (eq. 31).
    RowSum,
    /// The consistent m_ij (eq. 30), factorised every step.
    Consistent,
    /// M_α = (1 − α) diag(M_i) + α m_ij with α in (0, 1), solved by CG.
    Mixed(f64),
}

impl MassTreatment {
    /// The scene key's value: "lumped", "row_sum", "consistent" or "mixed".
    pub fn key(self) -> &'static str {
        match self {
            MassTreatment::Lumped => "lumped",
            MassTreatment::RowSum => "row_sum",
            MassTreatment::Consistent => "consistent",
            MassTreatment::Mixed(_) => "mixed",
        }
    }

    /// A label for tables: the key, with α for the mixed mass ("mixed α = 0.5").
    pub fn name(self) -> String {
        match self {
            MassTreatment::Mixed(alpha) => format!("mixed α = {alpha}"),
            m => m.key().into(),
        }
    }

    /// Parses "lumped", "row_sum", "consistent", "mixed" (α = 0.5) or "mixed:α" (α in (0, 1)).
    pub fn parse(text: &str) -> Result<Self, String> {
        let text = text.trim();
        match text {
            "lumped" => Ok(MassTreatment::Lumped),
            "row_sum" => Ok(MassTreatment::RowSum),
            "consistent" => Ok(MassTreatment::Consistent),
            "mixed" => Ok(MassTreatment::Mixed(DEFAULT_MASS_MIX)),
            _ => match text.strip_prefix("mixed:").map(str::parse::<f64>) {
                Some(Ok(alpha)) if alpha > 0.0 && alpha < 1.0 => Ok(MassTreatment::Mixed(alpha)),
                Some(_) => Err(format!(
                    "`{text}`: the α of mixed:α must be a number strictly between 0 and 1"
                )),
                None => Err(format!(
                    "`{text}` is not a mass matrix: lumped, row_sum, consistent, mixed or mixed:α"
                )),
            },
        }
    }

    /// The weight α of the consistent matrix: 0 for the lumped and row-sum treatments (which
    /// need no solve), 1 for the consistent one.
    pub fn alpha(self) -> f64 {
        match self {
            MassTreatment::Lumped | MassTreatment::RowSum => 0.0,
            MassTreatment::Consistent => 1.0,
            MassTreatment::Mixed(alpha) => alpha,
        }
    }
}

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
    pub(crate) fn interpolate(&self, a: &[V2], u: &mut [V2]) {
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
    pub(crate) fn project(&self, u: &[V2], out: &mut [V2]) {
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
    pub(crate) fn apply(&self, a: &[V2], work: &mut [V2], out: &mut [V2]) {
        self.interpolate(a, work);
        self.project(work, out);
    }

    /// The fluid block of m_ij, dense, column by column from [`MassOperator::apply`] (for
    /// diagnostics and tests on small clouds).
    pub fn dense(&self) -> nalgebra::DMatrix<f64> {
        let nf = self.n_fluid;
        let mut m = nalgebra::DMatrix::zeros(nf, nf);
        let (mut e, mut node, mut out) = (
            vec![V2::zeros(); nf],
            vec![V2::zeros(); self.neighbours.len()],
            vec![V2::zeros(); nf],
        );
        for j in 0..nf {
            e[j] = V2::new(1.0, 0.0);
            self.apply(&e, &mut node, &mut out);
            for i in 0..nf {
                m[(i, j)] = out[i].x;
            }
            e[j] = V2::zeros();
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::cg::dot;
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

    /// The mass operator of the patch: every node fluid.
    fn operator(p: &(NeighbourList, Vec<u32>, ShapeFunctions<2>, Vec<f64>)) -> MassOperator<'_> {
        MassOperator {
            neighbours: &p.0,
            transpose: &p.1,
            n: &p.2.n,
            quadrature_mass: &p.3,
            n_fluid: p.0.len(),
        }
    }

    #[test]
    fn mass_matrix_is_symmetric_and_its_row_sums_are_m_times_one() {
        let p = patch();
        let (op, nf) = (operator(&p), p.0.len());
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
        let total: f64 = p.3.iter().sum();
        let sum_rows: f64 = rows.iter().sum();
        assert!((sum_rows - total).abs() <= 1e3 * f64::EPSILON * total);
    }

    /// The factorised consistent solve and the mixed CG solve agree with a dense LU solve of
    /// the same matrices on the jittered patch, to round-off times the condition number.
    #[test]
    fn consistent_and_mixed_solves_match_a_dense_solve() {
        let p = patch();
        let (op, nf) = (operator(&p), p.0.len());
        let m = op.dense();
        let mut rng = Pcg64::seed_from_u64(11);
        let f: Vec<V2> = (0..nf)
            .map(|_| V2::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
            .collect();
        let lumped: Vec<f64> = p.3.clone();
        let check = |matrix: &nalgebra::DMatrix<f64>, a: &[V2]| {
            let svd = matrix.clone().svd(false, false);
            let kappa = svd.singular_values.max() / svd.singular_values.min();
            let lu = matrix.clone().lu();
            for (c, pick) in [|v: &V2| v.x, |v: &V2| v.y].iter().enumerate() {
                let b = nalgebra::DVector::from_iterator(nf, f.iter().map(pick));
                let exact = lu.solve(&b).expect("a regular matrix");
                let err = (0..nf)
                    .map(|i| (if c == 0 { a[i].x } else { a[i].y } - exact[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    err <= 1e3 * kappa * f64::EPSILON * exact.norm(),
                    "component {c}: error {err:e}, |a| {:e}, κ {kappa:e}",
                    exact.norm()
                );
            }
            kappa
        };

        let mut solver = ConsistentSolver::default();
        let mut a = vec![V2::zeros(); nf];
        solver
            .solve(&op, 0, &f, &mut a)
            .expect("the patch's m is SPD");
        let kappa = check(&m, &a);
        assert!(
            kappa > 1e3,
            "the patch's m is ill-conditioned (κ = {kappa:e})"
        );

        let alpha = 0.5;
        let mut mixed = m.clone() * alpha;
        for i in 0..nf {
            mixed[(i, i)] += (1.0 - alpha) * lumped[i];
        }
        let mut s = vec![0.0; nf];
        let mut diag = vec![0.0; nf];
        op.row_sums(&mut s, &mut diag);
        for (d, l) in diag.iter_mut().zip(&lumped) {
            *d = alpha * *d + (1.0 - alpha) * l;
        }
        let mut a = vec![V2::zeros(); nf];
        let it = solve_mixed(
            &op,
            alpha,
            &lumped,
            &f,
            &diag,
            &mut a,
            &mut CgBuffers::default(),
        )
        .expect("CG converges on the mixed mass");
        assert!(it < 100, "{it} iterations");
        check(&mixed, &a);
    }

    /// A second solve on the same pattern reuses the symbolic factor and gives the same bits.
    #[test]
    fn consistent_solve_is_repeatable() {
        let p = patch();
        let (op, nf) = (operator(&p), p.0.len());
        let f: Vec<V2> = (0..nf).map(|i| V2::new((i as f64).sin(), 1.0)).collect();
        let mut solver = ConsistentSolver::default();
        let (mut a, mut b) = (vec![V2::zeros(); nf], vec![V2::zeros(); nf]);
        solver.solve(&op, 0, &f, &mut a).unwrap();
        let entries = solver.entries();
        solver.solve(&op, 0, &f, &mut b).unwrap();
        assert_eq!(a, b);
        assert_eq!(entries, solver.entries());
        let mut fresh = ConsistentSolver::default();
        fresh.solve(&op, 5, &f, &mut b).unwrap();
        assert_eq!(a, b);
    }
}
