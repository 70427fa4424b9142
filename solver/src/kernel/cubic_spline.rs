//! Cubic B-spline (Monaghan & Lattanzio 1985): f(q) = 1 − 3/2 q² + 3/4 q³ on [0, 1),
//! ¼(2 − q)³ on [1, 2), 0 beyond. Support 2h; σ₂ = 10/(7π), σ₃ = 1/π.

use super::{Kernel, Real};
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

    #[inline(always)]
    fn profile<R: Real>(q: R) -> (R, R) {
        // the B-spline form ¼[(2 − q)₊³ − 4(1 − q)₊³], free of branches
        let (a, b) = ((R::splat(2.0) - q).max0(), (R::splat(1.0) - q).max0());
        (a * 0.25 * a * a - b * b * b, a * -0.75 * a + b * 3.0 * b)
    }
}
