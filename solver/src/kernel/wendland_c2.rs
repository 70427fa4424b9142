//! Wendland C2 (Wendland 1995, in the SPH scaling of Dehnen & Aly 2012): f(q) = (1 − q/2)⁴ (2q + 1)
//! on [0, 2). Support 2h; σ₂ = 7/(4π), σ₃ = 21/(16π).

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The Wendland C2 kernel, support radius 2h.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC2;

impl Kernel for WendlandC2 {
    const SUPPORT: f64 = 2.0;
    const NAME: &'static str = "wendland_c2";

    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (4.0 * PI),
            3 => 21.0 / (16.0 * PI),
            _ => unreachable!("dimension {dim} not supported"),
        }
    }

    #[inline]
    fn profile<R: Real>(q: R) -> (R, R) {
        let t = (R::splat(1.0) - q * 0.5).max0();
        let t3 = t * t * t;
        // d/dq [t⁴ (2q + 1)] = −2 t³ (2q + 1) + 2 t⁴ = −5 q t³
        (t3 * t * (q * 2.0 + 1.0), q * -5.0 * t3)
    }
}
