//! The arithmetic a kernel profile needs, over one value (`f64`) or four at once
//! ([`wide::f64x4`], packed SSE2/AVX operations), so that each kernel writes its profile once
//! and the shape-function loops can evaluate four neighbours per instruction. Every operation
//! is the IEEE one lane by lane, so a lane of the packed profile equals the scalar profile
//! bitwise.

use std::ops::{Add, Mul, Sub};
use wide::{f64x4, CmpLt};

/// One or four `f64` lanes.
pub trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// Every lane set to `x`.
    fn splat(x: f64) -> Self;
    /// max(self, 0) lane by lane.
    fn max0(self) -> Self;
    /// `self` in the lanes where `q < bound`, 0 elsewhere.
    fn where_below(self, q: Self, bound: f64) -> Self;
    /// e^self lane by lane, by the scalar `f64::exp` (exact agreement with one lane).
    fn exp(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.max(0.0)
    }
    #[inline(always)]
    fn where_below(self, q: Self, bound: f64) -> Self {
        if q < bound {
            self
        } else {
            0.0
        }
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
}

impl Real for f64x4 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x4::splat(x)
    }
    #[inline(always)]
    fn max0(self) -> Self {
        self.max(f64x4::ZERO)
    }
    #[inline(always)]
    fn where_below(self, q: Self, bound: f64) -> Self {
        q.cmp_lt(f64x4::splat(bound)).blend(self, f64x4::ZERO)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64x4::new(self.to_array().map(f64::exp))
    }
}
