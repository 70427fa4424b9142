//! Corrected SPH: Shepard-normalised kernel with the Bonet & Lok (1999) gradient correction
//! (Bonet, J. & Lok, T.-S. L., CMAME 180:97–115, 1999, §3 "mixed kernel and gradient correction").
//!
//! N_j = V_j W_j / S with S = Σ_k V_k W_k, so Σ_j N_j = 1 and Σ_j ∇N_j = 0 by construction;
//! ∇̃N_j = C ∇N_j with C = A⁻ᵀ, A = Σ_j (x_j − x) ⊗ ∇N_j, so that Σ_j x_j ⊗ ∇̃N_j = I: gradients
//! of linear fields are exact while the values reproduce only constants.

use super::{Approximation, Cloud, ShapeError};
use crate::kernel::{Kernel, ScaledKernel};
use crate::math::{Tensor, Vector};

/// Shepard values with Bonet–Lok corrected gradients.
#[derive(Clone, Copy, Debug, Default)]
pub struct CorrectedSph;

/// Fills the Shepard values and their exact gradients; returns A = Σ_j (x_j − x) ⊗ ∇N_j, or None
/// when the Shepard sum vanishes (no neighbour within the support).
pub(crate) fn shepard<K: Kernel, const D: usize>(
    kernel: &ScaledKernel<K, D>,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<D>],
) -> Option<Tensor<D>> {
    super::classic_sph::kernel_estimate(kernel, x, cloud, nbrs, n, grad);
    let mut sum = 0.0;
    let mut dsum = Vector::<D>::zeros();
    for (&ns, gs) in n.iter().zip(grad.iter()) {
        sum += ns;
        dsum += gs;
    }
    if sum <= 0.0 {
        return None;
    }
    let inv = 1.0 / sum;
    let mut a = Tensor::<D>::zeros();
    for (s, &j) in nbrs.iter().enumerate() {
        n[s] *= inv;
        grad[s] = (grad[s] - dsum * n[s]) * inv;
        a += (cloud.at(j as usize, x) - x) * grad[s].transpose();
    }
    Some(a)
}

impl<const D: usize> Approximation<D> for CorrectedSph {
    const NAME: &'static str = "corrected_sph";
    const MIN_NEIGHBOURS: usize = D + 1;

    #[inline]
    fn row<K: Kernel>(
        kernel: &ScaledKernel<K, D>,
        _h: f64,
        x: &Vector<D>,
        cloud: &Cloud<D>,
        nbrs: &[u32],
        n: &mut [f64],
        grad: &mut [Vector<D>],
        point: usize,
    ) -> Result<f64, ShapeError> {
        let singular = ShapeError::Singular {
            point,
            neighbours: nbrs.len(),
        };
        let a = shepard(kernel, x, cloud, nbrs, n, grad).ok_or(singular)?;
        let (a_inv, kappa) = invert_checked(&a).ok_or(singular)?;
        let c = a_inv.transpose();
        for g in grad.iter_mut() {
            *g = c * *g;
        }
        Ok(kappa)
    }

    fn condition<K: Kernel>(
        kernel: &ScaledKernel<K, D>,
        _h: f64,
        x: &Vector<D>,
        cloud: &Cloud<D>,
        nbrs: &[u32],
    ) -> f64 {
        let mut n = vec![0.0; nbrs.len()];
        let mut g = vec![Vector::<D>::zeros(); nbrs.len()];
        match shepard(kernel, x, cloud, nbrs, &mut n, &mut g) {
            Some(a) => {
                let sv = nalgebra::DMatrix::from_column_slice(D, D, a.as_slice()).singular_values();
                sv.max() / sv.min()
            }
            None => f64::INFINITY,
        }
    }
}

/// A⁻¹ and the Frobenius-norm condition estimate ‖A‖‖A⁻¹‖ when A is non-singular to working
/// precision (the reciprocal estimate exceeds 1e3·ε), else None.
fn invert_checked<const D: usize>(a: &Tensor<D>) -> Option<(Tensor<D>, f64)> {
    let inv = a.try_inverse()?;
    let kappa = a.norm() * inv.norm();
    let rcond_est = 1.0 / kappa;
    (rcond_est.is_finite() && rcond_est > 1e3 * f64::EPSILON).then_some((inv, kappa))
}
