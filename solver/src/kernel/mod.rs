//! Smoothing kernels W(r, h) = σ_D / h^D · f(q), q = |r| / h (paper §2, the kernel of eq. 2).
//!
//! One file per kernel behind one [`Kernel`] trait. Every kernel has compact support: W = 0 for
//! q ≥ [`Kernel::SUPPORT`], i.e. for |r| ≥ SUPPORT·h. **The support radius is SUPPORT·h, in units of
//! h** — 2h for the cubic spline and the Wendland kernels, 3h for the quintic spline and the
//! truncated Gaussian. Normalisation σ_D makes ∫W dV = 1 in D = 2 and D = 3.

mod cubic_spline;
mod quintic_spline;
mod real;
mod truncated_gaussian;
mod wendland_c2;
mod wendland_c4;

pub use cubic_spline::CubicSpline;
pub use quintic_spline::QuinticSpline;
pub use real::Real;
pub use truncated_gaussian::TruncatedGaussian;
pub use wendland_c2::WendlandC2;
pub use wendland_c4::WendlandC4;

use crate::math::Vector;
use std::cell::RefCell;
use wide::{f64x4, CmpGt, CmpLt};

/// Squared distances, W and s of one row ([`ScaledKernel::radial_row`]), per thread.
type RowValues = (Vec<f64>, Vec<f64>, Vec<f64>);

thread_local! {
    static ROW_VALUES: RefCell<RowValues> = const { RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

/// A radially symmetric smoothing kernel with compact support.
///
/// Implementors give the dimensionless profile f(q) and its derivative; the trait turns them
/// into W(r, h) and ∇W in any dimension through [`ScaledKernel`].
pub trait Kernel: Copy + Default + Send + Sync + 'static {
    /// Support radius in units of h: f(q) = 0 for q ≥ SUPPORT.
    const SUPPORT: f64;
    /// Name used in scene files and reports (snake_case).
    const NAME: &'static str;
    /// Normalisation σ_D for dimension `dim` (2 or 3), so that ∫ σ_D/h^D f(|r|/h) dV = 1.
    fn sigma(dim: usize) -> f64;
    /// The profile f(q) and its derivative f'(q), for q ≥ 0: of one value (`f64`) or of four
    /// at once (`wide::f64x4`), with the same arithmetic lane by lane.
    fn profile<R: Real>(q: R) -> (R, R);
}

/// A kernel at a fixed smoothing length h in dimension D, with σ_D/h^D precomputed so that the
/// per-pair evaluation is one profile call.
#[derive(Clone, Copy, Debug)]
pub struct ScaledKernel<K: Kernel, const D: usize> {
    inv_h: f64,
    norm: f64,
    radius_sq: f64,
    _kernel: std::marker::PhantomData<K>,
}

impl<K: Kernel, const D: usize> ScaledKernel<K, D> {
    /// The kernel at smoothing length `h` (m). Panics if `h` is not positive and finite; the
    /// scene validation refuses such input before any kernel is built.
    pub fn new(h: f64) -> Self {
        assert!(
            h.is_finite() && h > 0.0,
            "smoothing length must be positive, got {h}"
        );
        let inv_h = 1.0 / h;
        let radius = K::SUPPORT * h;
        Self {
            inv_h,
            norm: K::sigma(D) * inv_h.powi(D as i32),
            radius_sq: radius * radius,
            _kernel: std::marker::PhantomData,
        }
    }

    /// The support radius SUPPORT·h (m).
    pub fn radius(&self) -> f64 {
        self.radius_sq.sqrt()
    }

    /// W(r, h) for the separation r = x − x_j.
    #[inline]
    pub fn value(&self, r: &Vector<D>) -> f64 {
        let r2 = r.norm_squared();
        if r2 >= self.radius_sq {
            return 0.0;
        }
        self.norm * K::profile(r2.sqrt() * self.inv_h).0
    }

    /// W(r, h) and its gradient with respect to x, ∇ₓW(x − x_j, h), for r = x − x_j.
    #[inline]
    pub fn value_gradient(&self, r: &Vector<D>) -> (f64, Vector<D>) {
        let (w, s) = self.value_radial(r.norm_squared());
        (w, r * s)
    }

    /// W and the radial factor s = W′(|r|)/|r| of the gradient, ∇ₓW(x − x_j) = (x − x_j)·s,
    /// from the squared distance r² = |x − x_j|² (m²). Free of branches, so that loops over
    /// candidate pairs vectorise.
    #[inline(always)]
    pub fn value_radial(&self, r2: f64) -> (f64, f64) {
        // Selects instead of an early return: a branch on the distance is mispredicted for
        // about a quarter of the candidate pairs (the neighbour-list skin). Outside the support
        // (r² ≥ radius²) both are exactly zero.
        let dist = r2.sqrt();
        let (f, df) = K::profile(dist * self.inv_h);
        let inside = r2 < self.radius_sq;
        let w = if inside { self.norm * f } else { 0.0 };
        let s = if inside && dist > 0.0 {
            self.norm * df * self.inv_h / dist
        } else {
            0.0
        };
        (w, s)
    }

    /// Calls `f(w, s)` with [`ScaledKernel::value_radial`] of every squared distance `r2`
    /// yields, evaluated four at a time ([`ScaledKernel::value_radial4`], the same bits): for
    /// pair loops over a neighbour row that need the kernel of each pair, so that its square
    /// root and division run packed and the loop's sums keep their order. Per-thread buffers,
    /// reused; `f` must not call it again. It pays where a pair does much besides its kernel
    /// (the shift's moment sums: about 8 % faster on the a/dx = 80 dam break, two runs each); in the hourglass
    /// and density-diffusion loops the two sweeps over the row cost more than they saved
    /// (30 % slower there, measured on the same runs): the density diffusion calls the scalar
    /// kernel inline, and the hourglass loop packs its whole pair term with
    /// [`ScaledKernel::value_radial4`] in one sweep.
    #[inline]
    pub fn radial_row<R>(
        &self,
        r2: impl Iterator<Item = f64>,
        f: impl FnOnce(&[f64], &[f64]) -> R,
    ) -> R {
        ROW_VALUES.with_borrow_mut(|(d2, w, s)| {
            d2.clear();
            d2.extend(r2);
            let len = d2.len();
            // padding lanes lie outside the support (W = s = 0) and are not handed to f
            d2.resize(len.div_ceil(4) * 4, self.radius_sq);
            w.resize(d2.len(), 0.0);
            s.resize(d2.len(), 0.0);
            for ((d2, w), s) in d2
                .chunks_exact(4)
                .zip(w.chunks_exact_mut(4))
                .zip(s.chunks_exact_mut(4))
            {
                let (w4, s4) = self.value_radial4(f64x4::new([d2[0], d2[1], d2[2], d2[3]]));
                w.copy_from_slice(&w4.to_array());
                s.copy_from_slice(&s4.to_array());
            }
            f(&w[..len], &s[..len])
        })
    }

    /// [`ScaledKernel::value_radial`] of four squared distances at once, equal lane by lane.
    #[inline(always)]
    pub fn value_radial4(&self, r2: f64x4) -> (f64x4, f64x4) {
        let dist = r2.sqrt();
        let (f, df) = K::profile(dist * self.inv_h);
        let inside = r2.cmp_lt(f64x4::splat(self.radius_sq));
        let w = inside.blend(f * self.norm, f64x4::ZERO);
        let s = (inside & dist.cmp_gt(f64x4::ZERO))
            .blend(df * self.norm * self.inv_h / dist, f64x4::ZERO);
        (w, s)
    }
}

/// The kernel variants a scene can name, for the one dispatch at the top of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    CubicSpline,
    QuinticSpline,
    WendlandC2,
    WendlandC4,
    TruncatedGaussian,
}

impl KernelKind {
    /// Every kernel, in the order reports list them.
    pub const ALL: [KernelKind; 5] = [
        KernelKind::CubicSpline,
        KernelKind::QuinticSpline,
        KernelKind::WendlandC2,
        KernelKind::WendlandC4,
        KernelKind::TruncatedGaussian,
    ];

    /// Support radius in units of h.
    pub fn support(self) -> f64 {
        match self {
            KernelKind::CubicSpline => CubicSpline::SUPPORT,
            KernelKind::QuinticSpline => QuinticSpline::SUPPORT,
            KernelKind::WendlandC2 => WendlandC2::SUPPORT,
            KernelKind::WendlandC4 => WendlandC4::SUPPORT,
            KernelKind::TruncatedGaussian => TruncatedGaussian::SUPPORT,
        }
    }

    /// The snake_case name used in scene files.
    pub fn name(self) -> &'static str {
        match self {
            KernelKind::CubicSpline => CubicSpline::NAME,
            KernelKind::QuinticSpline => QuinticSpline::NAME,
            KernelKind::WendlandC2 => WendlandC2::NAME,
            KernelKind::WendlandC4 => WendlandC4::NAME,
            KernelKind::TruncatedGaussian => TruncatedGaussian::NAME,
        }
    }
}

/// Calls `$body` with the type alias `$K` bound to the kernel type named by `$kind`: the one
/// place where a runtime kernel choice becomes a compile-time type.
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $K:ident => $body:expr) => {
        match $kind {
            $crate::kernel::KernelKind::CubicSpline => {
                type $K = $crate::kernel::CubicSpline;
                $body
            }
            $crate::kernel::KernelKind::QuinticSpline => {
                type $K = $crate::kernel::QuinticSpline;
                $body
            }
            $crate::kernel::KernelKind::WendlandC2 => {
                type $K = $crate::kernel::WendlandC2;
                $body
            }
            $crate::kernel::KernelKind::WendlandC4 => {
                type $K = $crate::kernel::WendlandC4;
                $body
            }
            $crate::kernel::KernelKind::TruncatedGaussian => {
                type $K = $crate::kernel::TruncatedGaussian;
                $body
            }
        }
    };
}

#[cfg(test)]
mod tests;
