//! Cubic B-spline (Monaghan & Lattanzio 1985): f(q) = 1 − 3/2 q² + 3/4 q³ on [0, 1),
//! ¼(2 − q)³ on [1, 2), 0 beyond. Support 2h; σ₂ = 10/(7π), σ₃ = 1/π.

use super::Kernel;
use std::f64::consts::PI;

/// The cubic B-spline kernel, support radius 2h.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const SUPPORT: f64 = 2.0;
    const NAME: &'static str = "cubic_spline";

    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 10.0 / (7.0 * PI),
            3 => 1.0 / PI,
            _ => unreachable!("dimension {dim} not supported"),
        }
    }

    #[inline]
    fn profile(q: f64) -> (f64, f64) {
        if q < 1.0 {
            (
                1.0 - 1.5 * q * q + 0.75 * q * q * q,
                -3.0 * q + 2.25 * q * q,
            )
        } else if q < 2.0 {
            let t = 2.0 - q;
            (0.25 * t * t * t, -0.75 * t * t)
        } else {
            (0.0, 0.0)
        }
    }
}
