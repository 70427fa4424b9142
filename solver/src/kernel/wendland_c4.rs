//! Wendland C4 (Wendland 1995, in the SPH scaling of Dehnen & Aly 2012):
//! f(q) = (1 − q/2)⁶ (35/12 q² + 3q + 1) on [0, 2). Support 2h; σ₂ = 9/(4π), σ₃ = 495/(256π).

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The Wendland C4 kernel, support radius 2h.
#[derive(Clone, Copy, Debug, Default)]
pub struct WendlandC4;

impl Kernel for WendlandC4 {
    const SUPPORT: f64 = 2.0;
    const NAME: &'static str = "wendland_c4";

    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 9.0 / (4.0 * PI),
            3 => 495.0 / (256.0 * PI),
            _ => unreachable!("dimension {dim} not supported"),
        }
    }

    #[inline]
    fn profile<R: Real>(q: R) -> (R, R) {
        let t = (R::splat(1.0) - q * 0.5).max0();
        let t2 = t * t;
        let t5 = t2 * t2 * t;
        let poly = q * (35.0 / 12.0) * q + q * 3.0 + 1.0;
        // d/dq [t⁶ poly] = −3 t⁵ poly + t⁶ poly'
        let dpoly = q * (35.0 / 6.0) + 3.0;
        (t5 * t * poly, t5 * (poly * -3.0 + t * dpoly))
    }
}
