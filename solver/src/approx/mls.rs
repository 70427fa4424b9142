//! Moving-least-squares shape functions, eq. 10: Nᵀ(x) = pᵀ(x) M⁻¹(x) P W(x), with
//! M = P W Pᵀ (eq. 4–6) and the weighting W = diag{W(x − x_i)} (eq. 8, classic MLS) or
//! W_V = diag{W(x − x_i) V_i} (eq. 7, MLSRKPM; Liu, Li & Belytschko 1997).
//!
//! The basis is evaluated about a fixed centre x̄ and scaled by h for conditioning,
//! p_j = p((x_j − x̄)/h). With γ = M⁻¹ p((x − x̄)/h) the values are N_j = γᵀ p_j w_j. The
//! gradient is the full derivative taken with x̄ held fixed (∇M⁻¹ = −M⁻¹ ∇M M⁻¹):
//!
//! ∂ₐN_j = γₐᵀ p_j w_j + γᵀ p_j ∂ₐw_j,   γₐ = M⁻¹ (∂ₐp(x) − ∂ₐM γ),   ∂ₐM = Σ_k p_k p_kᵀ ∂ₐw_k.
//!
//! For a complete polynomial basis the shape functions do not depend on the centre: a shift of
//! x̄ maps p to T·p with T invertible, and T cancels in eq. 10. The centre is therefore free, and
//! we take the weighted centroid of the neighbours, x̄ = Σ w_j x_j / Σ w_j, held fixed while
//! differentiating. With x̄ = x the moment matrix of a point at the edge of the cloud (all
//! neighbours on one side) has a large off-diagonal block and is poorly conditioned; about the
//! centroid the constant and linear blocks decouple, which lowers κ(M) and with it the round-off
//! in the reproducing conditions.
//!
//! M is solved by its Cholesky factor (1 + D solves), never inverted. A point whose moment matrix
//! is singular to working precision is refused with [`ShapeError::Singular`]: it has too few
//! neighbours for the basis, or they lie on a line.

use super::weighting::Weighting;
use super::{Approximation, Cloud, ShapeError};
use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use nalgebra::{SMatrix, SVector};

/// A polynomial basis p(ξ) of size M in D dimensions, in scaled coordinates ξ = (x − x̄)/h.
pub trait Basis<const D: usize, const M: usize>: Copy + Default + Send + Sync + 'static {
    /// p(ξ).
    fn p(xi: &Vector<D>) -> SVector<f64, M>;
    /// ∂p/∂ξₐ at ξ, for each axis a.
    fn dp(xi: &Vector<D>) -> [SVector<f64, M>; D];
}

/// Linear basis p = [1, ξ₁, …, ξ_D], M = D + 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct Linear;

/// Quadratic basis p = [1, ξₐ, ξₐξ_b (a ≤ b)], M = 1 + D + D(D + 1)/2.
#[derive(Clone, Copy, Debug, Default)]
pub struct Quadratic;

fn linear_gradients<const D: usize, const M: usize>() -> [SVector<f64, M>; D] {
    std::array::from_fn(|a| {
        let mut e = SVector::<f64, M>::zeros();
        e[1 + a] = 1.0;
        e
    })
}

impl Basis<2, 3> for Linear {
    #[inline]
    fn p(xi: &Vector<2>) -> SVector<f64, 3> {
        SVector::<f64, 3>::new(1.0, xi[0], xi[1])
    }
    fn dp(_: &Vector<2>) -> [SVector<f64, 3>; 2] {
        linear_gradients()
    }
}

impl Basis<3, 4> for Linear {
    #[inline]
    fn p(xi: &Vector<3>) -> SVector<f64, 4> {
        SVector::<f64, 4>::new(1.0, xi[0], xi[1], xi[2])
    }
    fn dp(_: &Vector<3>) -> [SVector<f64, 4>; 3] {
        linear_gradients()
    }
}

impl Basis<2, 6> for Quadratic {
    #[inline]
    fn p(xi: &Vector<2>) -> SVector<f64, 6> {
        let (x, y) = (xi[0], xi[1]);
        SVector::<f64, 6>::from([1.0, x, y, x * x, x * y, y * y])
    }
    fn dp(xi: &Vector<2>) -> [SVector<f64, 6>; 2] {
        let (x, y) = (xi[0], xi[1]);
        [
            SVector::<f64, 6>::from([0.0, 1.0, 0.0, 2.0 * x, y, 0.0]),
            SVector::<f64, 6>::from([0.0, 0.0, 1.0, 0.0, x, 2.0 * y]),
        ]
    }
}

impl Basis<3, 10> for Quadratic {
    #[inline]
    fn p(xi: &Vector<3>) -> SVector<f64, 10> {
        let (x, y, z) = (xi[0], xi[1], xi[2]);
        SVector::<f64, 10>::from([1.0, x, y, z, x * x, x * y, x * z, y * y, y * z, z * z])
    }
    fn dp(xi: &Vector<3>) -> [SVector<f64, 10>; 3] {
        let (x, y, z) = (xi[0], xi[1], xi[2]);
        [
            SVector::<f64, 10>::from([0.0, 1.0, 0.0, 0.0, 2.0 * x, y, z, 0.0, 0.0, 0.0]),
            SVector::<f64, 10>::from([0.0, 0.0, 1.0, 0.0, 0.0, x, 0.0, 2.0 * y, z, 0.0]),
            SVector::<f64, 10>::from([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, x, 0.0, y, 2.0 * z]),
        ]
    }
}

/// MLS shape functions with basis `B` and weighting `Wt`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Mls<B, Wt>(std::marker::PhantomData<(B, Wt)>);

/// The moment matrix M and its derivatives ∂ₐM about the weighted centroid x̄ of the neighbours
/// of x, and c = (x̄ − x)/h. Stores w_j in `n` and ∇w_j in `grad` for the caller's second pass.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn moments<K: Kernel, B: Basis<D, M>, Wt: Weighting, const D: usize, const M: usize>(
    kernel: &ScaledKernel<K, D>,
    inv_h: f64,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<D>],
) -> (SMatrix<f64, M, M>, [SMatrix<f64, M, M>; D], Vector<D>) {
    let mut sum_w = 0.0;
    let mut sum_wr = Vector::<D>::zeros();
    for (s, &j) in nbrs.iter().enumerate() {
        let j = j as usize;
        let r = cloud.at(j, x) - x;
        let (w, dw) = kernel.value_gradient(&(-r));
        let f = Wt::factor(cloud.volumes[j]);
        n[s] = w * f;
        grad[s] = dw * f;
        sum_w += w * f;
        sum_wr += r * (w * f);
    }
    let c = if sum_w > 0.0 {
        sum_wr * (inv_h / sum_w)
    } else {
        Vector::zeros()
    };
    let mut m = SMatrix::<f64, M, M>::zeros();
    let mut dm = [SMatrix::<f64, M, M>::zeros(); D];
    for (s, &j) in nbrs.iter().enumerate() {
        let (w, dw) = (n[s], grad[s]);
        let p = B::p(&((cloud.at(j as usize, x) - x) * inv_h - c));
        // only the upper triangle is accumulated; the lower is mirrored below
        for col in 0..M {
            for row in 0..=col {
                let pp = p[row] * p[col];
                m[(row, col)] += pp * w;
                for a in 0..D {
                    dm[a][(row, col)] += pp * dw[a];
                }
            }
        }
    }
    for col in 0..M {
        for row in 0..col {
            m[(col, row)] = m[(row, col)];
            for mat in dm.iter_mut() {
                mat[(col, row)] = mat[(row, col)];
            }
        }
    }
    (m, dm, c)
}

/// The shared MLS row: see the module documentation for the formulas.
#[allow(clippy::too_many_arguments)]
#[inline]
pub(super) fn mls_row<K: Kernel, B: Basis<D, M>, Wt: Weighting, const D: usize, const M: usize>(
    kernel: &ScaledKernel<K, D>,
    h: f64,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<D>],
    point: usize,
) -> Result<f64, ShapeError> {
    let inv_h = 1.0 / h;
    let singular = ShapeError::Singular {
        point,
        neighbours: nbrs.len(),
    };
    if nbrs.len() < M {
        return Err(singular);
    }
    let (m, dm, c) = moments::<K, B, Wt, D, M>(kernel, inv_h, x, cloud, nbrs, n, grad);
    let chol = m.cholesky().ok_or(singular)?;
    // The Cholesky pivots bound the condition number from below: κ(M) ≥ (max Lᵢᵢ / min Lᵢᵢ)².
    // A pivot ratio below √(1e3·ε) means M is singular to working precision.
    let diag = chol.l_dirty().diagonal();
    if diag.min() <= (1e3 * f64::EPSILON).sqrt() * diag.max() {
        return Err(singular);
    }
    // the point itself in the basis coordinates: ξ = (x − x̄)/h = −c
    let gamma = chol.solve(&B::p(&(-c)));
    let dp = B::dp(&(-c));
    let gamma_d: [SVector<f64, M>; D] =
        std::array::from_fn(|a| chol.solve(&(dp[a] * inv_h - dm[a] * gamma)));
    for (s, &j) in nbrs.iter().enumerate() {
        let p = B::p(&((cloud.at(j as usize, x) - x) * inv_h - c));
        let gp = gamma.dot(&p);
        let w = n[s];
        let dw = grad[s];
        n[s] = gp * w;
        grad[s] = Vector::<D>::from_fn(|a, _| gamma_d[a].dot(&p) * w + gp * dw[a]);
    }
    Ok((diag.max() / diag.min()).powi(2))
}

fn mls_condition<K: Kernel, B: Basis<D, M>, Wt: Weighting, const D: usize, const M: usize>(
    kernel: &ScaledKernel<K, D>,
    h: f64,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
) -> f64 {
    let mut n = vec![0.0; nbrs.len()];
    let mut g = vec![Vector::<D>::zeros(); nbrs.len()];
    let (m, _, _) = moments::<K, B, Wt, D, M>(kernel, 1.0 / h, x, cloud, nbrs, &mut n, &mut g);
    let eig = nalgebra::DMatrix::from_column_slice(M, M, m.as_slice()).symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    if lo <= 0.0 {
        f64::INFINITY
    } else {
        hi / lo
    }
}

macro_rules! mls_for {
    ($basis:ty, $d:literal, $m:literal, $name:literal) => {
        mls_for!($basis, $d, $m, $name, mls_row::<K, $basis, Wt, $d, $m>);
    };
    ($basis:ty, $d:literal, $m:literal, $name:literal, $row:expr) => {
        impl<Wt: Weighting> Approximation<$d> for Mls<$basis, Wt> {
            const NAME: &'static str = $name;
            const MIN_NEIGHBOURS: usize = $m;

            #[inline]
            fn row<K: Kernel>(
                kernel: &ScaledKernel<K, $d>,
                h: f64,
                x: &Vector<$d>,
                cloud: &Cloud<$d>,
                nbrs: &[u32],
                n: &mut [f64],
                grad: &mut [Vector<$d>],
                point: usize,
            ) -> Result<f64, ShapeError> {
                $row(kernel, h, x, cloud, nbrs, n, grad, point)
            }

            fn condition<K: Kernel>(
                kernel: &ScaledKernel<K, $d>,
                h: f64,
                x: &Vector<$d>,
                cloud: &Cloud<$d>,
                nbrs: &[u32],
            ) -> f64 {
                mls_condition::<K, $basis, Wt, $d, $m>(kernel, h, x, cloud, nbrs)
            }
        }
    };
}

// the paper's production row has its own throughput-minded implementation
mls_for!(
    Linear,
    2,
    3,
    "mls_linear",
    super::mls_linear_2d::linear_row_2d::<K, Wt>
);
mls_for!(Linear, 3, 4, "mls_linear");
mls_for!(Quadratic, 2, 6, "mls_quadratic");
mls_for!(Quadratic, 3, 10, "mls_quadratic");
