//! Gaussian kernel truncated at q = 3: f(q) = exp(−q²) on [0, 3). Support 3h. The normalisation is
//! that of the truncated kernel, so ∫W = 1 holds exactly: σ₂ = 1/(π(1 − e⁻⁹)),
//! σ₃ = 1/(π^{3/2} erf 3 − 6π e⁻⁹). The truncation leaves a jump of e⁻⁹ ≈ 1.2e-4 relative to W(0)
//! at the edge of the support.

use super::{Kernel, Real};
use std::f64::consts::PI;

/// erf(3), to double precision.
const ERF_3: f64 = 0.999_977_909_503_001_4;

/// The Gaussian kernel truncated at 3h, renormalised.
#[derive(Clone, Copy, Debug, Default)]
pub struct TruncatedGaussian;

impl Kernel for TruncatedGaussian {
    const SUPPORT: f64 = 3.0;
    const NAME: &'static str = "truncated_gaussian";

    fn sigma(dim: usize) -> f64 {
        let e9 = (-9.0f64).exp();
        match dim {
            2 => 1.0 / (PI * (1.0 - e9)),
            3 => 1.0 / (PI.powf(1.5) * ERF_3 - 6.0 * PI * e9),
            _ => unreachable!("dimension {dim} not supported"),
        }
    }

    #[inline]
    fn profile<R: Real>(q: R) -> (R, R) {
        // truncated at q = 3 by a select rather than a branch
        let f = (q * -1.0 * q).exp().where_below(q, 3.0);
        (f, q * -2.0 * f)
    }
}
