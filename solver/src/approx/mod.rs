//! Shape functions N_j(x) and ∇N_j(x) for every neighbour j of an evaluation point x (paper §2).
//!
//! The variants, one type each behind [`Approximation`]:
//! - [`ClassicSph`]: the kernel estimate N_j = V_j W(x − x_j);
//! - [`CorrectedSph`]: Shepard-normalised kernel with the Bonet & Lok (1999) gradient correction;
//! - [`Mls`] with a [`Linear`] or [`Quadratic`] basis and weighting [`KernelWeight`] (W, eq. 8,
//!   classic MLS) or [`VolumeWeight`] (W_V, eq. 7, MLSRKPM): eq. 10 with the full derivative.
//!
//! Values are stored row by row beside the [`NeighbourList`] they were computed for: entry s of
//! [`ShapeFunctions::n`] and [`ShapeFunctions::grad`] belongs to the pair (k, `indices[s]`).

mod classic_sph;
mod corrected_sph;
mod mls;
mod mls_linear_2d;
mod weighting;

pub use classic_sph::ClassicSph;
pub use corrected_sph::CorrectedSph;
pub use mls::{Basis, Linear, Mls, Quadratic};
pub use weighting::{KernelWeight, VolumeWeight, Weighting};

use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use crate::neighbours::NeighbourList;
use crate::par::try_fill_rows2;
use crate::periodic::Periodicity;

/// The particles that carry the nodal values: positions (m) and tributary volumes V_j (m^D),
/// with the periodic axes the positions wrap on ([`Periodicity::none`] for none).
#[derive(Clone, Copy, Debug)]
pub struct Cloud<'a, const D: usize> {
    pub positions: &'a [Vector<D>],
    pub volumes: &'a [f64],
    pub periodic: Periodicity<D>,
}

impl<const D: usize> Cloud<'_, D> {
    /// The position of particle j, its image nearest x on a periodic axis.
    #[inline(always)]
    pub fn at(&self, j: usize, x: &Vector<D>) -> Vector<D> {
        self.periodic.near(self.positions[j], *x)
    }
}

/// Why a row of shape functions could not be formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShapeError {
    /// The moment matrix (MLS) or the gradient-correction matrix (corrected SPH) at evaluation
    /// point `point` is singular to working precision: too few neighbours, or neighbours on a
    /// line. `neighbours` is the count found within the support.
    Singular { point: usize, neighbours: usize },
}

impl std::fmt::Display for ShapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShapeError::Singular { point, neighbours } => write!(
                f,
                "singular moment matrix at evaluation point {point} ({neighbours} neighbours in \
                 the support): too few neighbours for the basis; increase h/dx"
            ),
        }
    }
}

impl std::error::Error for ShapeError {}

/// One way of building shape functions from a kernel and a particle cloud.
pub trait Approximation<const D: usize>: Copy + Default + Send + Sync + 'static {
    /// Name used in scene files and reports.
    const NAME: &'static str;
    /// The smallest number of neighbours a point needs for a non-singular row.
    const MIN_NEIGHBOURS: usize;

    /// Fills `n[s]`, `grad[s]` for the neighbours `nbrs[s]` of the point `x`, and returns an
    /// estimate of the condition number of the matrix it solved, from its factorisation (the
    /// linear MLS row in 2D: κ(M) itself; the other MLS rows: the lower bound from the Cholesky
    /// pivots; corrected SPH: the Frobenius-norm estimate; classic SPH: 1). `point` is only
    /// used to name the point in an error. Must write every entry of `n` and `grad`.
    #[allow(clippy::too_many_arguments)]
    fn row<K: Kernel>(
        kernel: &ScaledKernel<K, D>,
        h: f64,
        x: &Vector<D>,
        cloud: &Cloud<D>,
        nbrs: &[u32],
        n: &mut [f64],
        grad: &mut [Vector<D>],
        point: usize,
    ) -> Result<f64, ShapeError>;

    /// The 2-norm condition number of the matrix this approximation solves at `x` (the MLS moment
    /// matrix, the Bonet–Lok correction matrix; 1 for classic SPH). For studies, not hot loops.
    fn condition<K: Kernel>(
        kernel: &ScaledKernel<K, D>,
        h: f64,
        x: &Vector<D>,
        cloud: &Cloud<D>,
        nbrs: &[u32],
    ) -> f64;
}

/// Shape-function values and gradients for every (point, neighbour) pair of a [`NeighbourList`].
#[derive(Clone, Debug, Default)]
pub struct ShapeFunctions<const D: usize> {
    /// N_j(x_k), aligned with `NeighbourList::indices`.
    pub n: Vec<f64>,
    /// ∇N_j(x_k) (1/m), aligned with `NeighbourList::indices`.
    pub grad: Vec<Vector<D>>,
}

impl<const D: usize> ShapeFunctions<D> {
    /// Computes the shape functions at `points` for the neighbour rows `nbrs`.
    pub fn compute<K: Kernel, A: Approximation<D>>(
        h: f64,
        points: &[Vector<D>],
        cloud: &Cloud<D>,
        nbrs: &NeighbourList,
    ) -> Result<Self, ShapeError> {
        let mut out = Self::default();
        out.recompute::<K, A>(h, points, cloud, nbrs)?;
        Ok(out)
    }

    /// Sizes the storage for the pairs of `nbrs` (one row per point), keeping allocations.
    fn prepare(&mut self, points: &[Vector<D>], nbrs: &NeighbourList) {
        assert_eq!(
            points.len(),
            nbrs.len(),
            "one neighbour row per evaluation point"
        );
        crate::par::resize_exact(&mut self.n, nbrs.pairs(), 0.0);
        crate::par::resize_exact(&mut self.grad, nbrs.pairs(), Vector::zeros());
    }

    /// Recomputes in place, reusing the allocations (the per-step path of the solver).
    /// On error the first failing point (lowest index) is reported, for any thread count.
    pub fn recompute<K: Kernel, A: Approximation<D>>(
        &mut self,
        h: f64,
        points: &[Vector<D>],
        cloud: &Cloud<D>,
        nbrs: &NeighbourList,
    ) -> Result<(), ShapeError> {
        self.prepare(points, nbrs);
        let kernel = ScaledKernel::<K, D>::new(h);
        try_fill_rows2(
            &nbrs.offsets,
            &mut self.n,
            &mut self.grad,
            nbrs.len(),
            &|k, n, g| A::row(&kernel, h, &points[k], cloud, nbrs.row(k), n, g, k).map(|_| ()),
        )
    }
}

impl<const D: usize> ShapeFunctions<D> {
    /// Like [`ShapeFunctions::recompute`], but a row whose matrix is singular, or whose
    /// condition estimate exceeds `kappa_limit` (a particle that has lost its neighbours: a
    /// splash, the tip of a thin jet, a wall point far from the fluid), falls back to Shepard
    /// functions N_j = V_j W_j / Σ_k V_k W_k with their exact gradient, which keep Σ_j N_j = 1
    /// and Σ_j ∇N_j = 0 (so momentum is still conserved) but reproduce only constants. Returns
    /// the number of rows that fell back; callers report it. The point must be its own
    /// neighbour (as particles are), so the Shepard sum is positive.
    pub fn recompute_with_fallback<K: Kernel, A: Approximation<D>>(
        &mut self,
        h: f64,
        points: &[Vector<D>],
        cloud: &Cloud<D>,
        nbrs: &NeighbourList,
        kappa_limit: f64,
    ) -> usize {
        use std::sync::atomic::{AtomicUsize, Ordering};
        self.prepare(points, nbrs);
        let kernel = ScaledKernel::<K, D>::new(h);
        let fallbacks = AtomicUsize::new(0);
        let _ = try_fill_rows2(
            &nbrs.offsets,
            &mut self.n,
            &mut self.grad,
            nbrs.len(),
            &|k, n, g| {
                let kappa = A::row(&kernel, h, &points[k], cloud, nbrs.row(k), n, g, k);
                if !kappa.is_ok_and(|kappa| kappa <= kappa_limit) {
                    fallbacks.fetch_add(1, Ordering::Relaxed);
                    corrected_sph::shepard(&kernel, &points[k], cloud, nbrs.row(k), n, g);
                }
                Ok::<(), ()>(())
            },
        );
        fallbacks.into_inner()
    }
}

/// The approximation variants a scene or study can name, for the one dispatch at the top.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ApproxKind {
    /// Classic SPH inside the Galerkin form: N_j = V_j W(x − x_j) in eq. 29 and 32 (the
    /// force does not conserve momentum).
    ClassicSph,
    /// Classic SPH as SPH codes run it (PySPH's WCSPH): the same kernel estimate with the
    /// symmetric pressure form and the standard continuity equation instead of the Galerkin
    /// forms (`simulation/passes/symmetric_sph.rs`); conserves momentum.
    SymmetricSph,
    CorrectedSph,
    MlsLinear,
    MlsQuadratic,
}

/// The MLS weighting: W (eq. 8, classic MLS) or W_V (eq. 7, MLSRKPM).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WeightingKind {
    /// W = diag{W(x − x_i)}, eq. 8.
    Kernel,
    /// W_V = diag{W(x − x_i) V_i}, eq. 7.
    Volume,
}

impl ApproxKind {
    pub const ALL: [ApproxKind; 5] = [
        ApproxKind::ClassicSph,
        ApproxKind::SymmetricSph,
        ApproxKind::CorrectedSph,
        ApproxKind::MlsLinear,
        ApproxKind::MlsQuadratic,
    ];

    /// True for the MLS variants, the only ones the weighting applies to.
    pub fn is_mls(self) -> bool {
        matches!(self, ApproxKind::MlsLinear | ApproxKind::MlsQuadratic)
    }

    /// Polynomial degree the approximation reproduces exactly (0 for classic SPH, which
    /// reproduces nothing exactly on a general cloud).
    pub fn degree(self) -> usize {
        match self {
            ApproxKind::ClassicSph | ApproxKind::SymmetricSph => 0,
            ApproxKind::CorrectedSph => 0,
            ApproxKind::MlsLinear => 1,
            ApproxKind::MlsQuadratic => 2,
        }
    }

    /// The momentum and continuity equations are SPH's symmetric pair forms, not the Galerkin
    /// forms of eq. 29 and 32.
    pub fn is_symmetric_sph(self) -> bool {
        self == ApproxKind::SymmetricSph
    }

    pub fn name(self) -> &'static str {
        match self {
            ApproxKind::ClassicSph => "classic_sph",
            ApproxKind::SymmetricSph => "symmetric_sph",
            ApproxKind::CorrectedSph => "corrected_sph",
            ApproxKind::MlsLinear => "mls_linear",
            ApproxKind::MlsQuadratic => "mls_quadratic",
        }
    }
}

impl WeightingKind {
    pub const ALL: [WeightingKind; 2] = [WeightingKind::Kernel, WeightingKind::Volume];

    pub fn name(self) -> &'static str {
        match self {
            WeightingKind::Kernel => "W",
            WeightingKind::Volume => "W_V",
        }
    }
}

/// Calls `$body` with `$A` bound to the approximation type named by `$approx` and `$weighting`
/// (the weighting is ignored by the SPH variants): the one place where the runtime choice becomes
/// a type.
#[macro_export]
macro_rules! with_approx {
    ($approx:expr, $weighting:expr, $A:ident => $body:expr) => {{
        use $crate::approx::{
            ApproxKind as __Ak, KernelWeight, Linear, Mls, Quadratic, VolumeWeight,
            WeightingKind as __Wk,
        };
        match ($approx, $weighting) {
            (__Ak::ClassicSph | __Ak::SymmetricSph, _) => {
                type $A = $crate::approx::ClassicSph;
                $body
            }
            (__Ak::CorrectedSph, _) => {
                type $A = $crate::approx::CorrectedSph;
                $body
            }
            (__Ak::MlsLinear, __Wk::Kernel) => {
                type $A = Mls<Linear, KernelWeight>;
                $body
            }
            (__Ak::MlsLinear, __Wk::Volume) => {
                type $A = Mls<Linear, VolumeWeight>;
                $body
            }
            (__Ak::MlsQuadratic, __Wk::Kernel) => {
                type $A = Mls<Quadratic, KernelWeight>;
                $body
            }
            (__Ak::MlsQuadratic, __Wk::Volume) => {
                type $A = Mls<Quadratic, VolumeWeight>;
                $body
            }
        }
    }};
}

#[cfg(test)]
mod tests;
