//! Quintic B-spline (Morris, Fox & Zhu 1997): f(q) = (3 − q)⁵ − 6(2 − q)⁵ + 15(1 − q)⁵, each term
//! only where its bracket is positive. Support 3h; σ₂ = 7/(478π), σ₃ = 1/(120π).

use super::{Kernel, Real};
use std::f64::consts::PI;

/// The quintic B-spline kernel, support radius 3h.
#[derive(Clone, Copy, Debug, Default)]
pub struct QuinticSpline;

impl Kernel for QuinticSpline {
    const SUPPORT: f64 = 3.0;
    const NAME: &'static str = "quintic_spline";

    fn sigma(dim: usize) -> f64 {
        match dim {
            2 => 7.0 / (478.0 * PI),
            3 => 1.0 / (120.0 * PI),
            _ => unreachable!("dimension {dim} not supported"),
        }
    }

    #[inline]
    fn profile<R: Real>(q: R) -> (R, R) {
        let term = |c: f64, a: f64| {
            let t = (R::splat(a) - q).max0();
            let t2 = t * t;
            (t2 * c * t2 * t, t2 * (-5.0 * c) * t2)
        };
        let (f3, d3) = term(1.0, 3.0);
        let (f2, d2) = term(-6.0, 2.0);
        let (f1, d1) = term(15.0, 1.0);
        (f3 + f2 + f1, d3 + d2 + d1)
    }
}
