//! Conjugate gradients for the mixed mass M_α = (1 − α) diag(M_i) + α m_ij (α < 1), whose
//! smallest eigenvalue is at least (1 − α) min M_i: preconditioned by its row sums, CG reaches
//! [`CG_TOLERANCE`] in a few dozen iterations, warm-started from the previous step's
//! accelerations. (On the consistent matrix itself, α = 1, it stalls: see the module text of
//! [`crate::mass`].)

use super::MassOperator;
use crate::math::Vector;
use crate::par::ROW_BLOCK;
use rayon::prelude::*;

type V2 = Vector<2>;

/// Relative residual at which CG stops: |f − M_α a| ≤ CG_TOLERANCE·|f|.
pub const CG_TOLERANCE: f64 = 1e-12;
/// Most CG iterations per step; a solve that needs more is reported.
pub const CG_MAX_ITERATIONS: usize = 500;

/// Work buffers of the mixed solve, reused every step.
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
pub(crate) fn dot(a: &[V2], b: &[V2], partial: &mut Vec<f64>) -> f64 {
    a.par_chunks(ROW_BLOCK)
        .zip(b.par_chunks(ROW_BLOCK))
        .map(|(x, y)| x.iter().zip(y).map(|(u, v)| u.dot(v)).sum::<f64>())
        .collect_into_vec(partial);
    partial.iter().sum()
}

/// out = M_α a = α m a + (1 − α) M a.
pub(crate) fn apply_mixed(
    op: &MassOperator,
    alpha: f64,
    lumped: &[f64],
    a: &[V2],
    node: &mut [V2],
    out: &mut [V2],
) {
    op.apply(a, node, out);
    out.par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .zip(a)
        .zip(lumped)
        .for_each(|((o, a), m)| *o = *o * alpha + a * ((1.0 - alpha) * m));
}

/// Solves M_α a = f for the fluid accelerations by CG preconditioned with the row sums `diag`
/// of M_α (positive), starting from `a` (the previous step's solution); `lumped` holds the
/// physical masses M_i. Returns the iterations taken, or Err(relative residual) if it did not
/// reach [`CG_TOLERANCE`] in [`CG_MAX_ITERATIONS`].
pub fn solve_mixed(
    op: &MassOperator,
    alpha: f64,
    lumped: &[f64],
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
    apply_mixed(op, alpha, lumped, a, node, q);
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
        apply_mixed(op, alpha, lumped, p, node, q);
        let step = rz / dot(p, q, partial);
        a.par_iter_mut()
            .zip(r.par_iter_mut())
            .zip(p.par_iter().zip(q.par_iter()))
            .for_each(|((a, r), (p, q))| {
                *a += p * step;
                *r -= q * step;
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
