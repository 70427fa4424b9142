//! Periodic axes: a period [lo, lo + L) on any axis, positions kept inside it, and every pair
//! distance taken to the nearest image.
//!
//! The solver keeps one copy of each particle (no ghost images): the neighbour search
//! ([`crate::neighbours::CellGrid`]) wraps its cells on a periodic axis, and every pass that
//! forms a pair's separation takes the neighbour's image nearest the node
//! ([`Periodicity::near`]). The drift and the shift put positions back into the period
//! ([`Periodicity::wrap`]). On an open axis both are the identity, bit for bit (the half period
//! is +∞ there, so no comparison selects a shift), so a scene without periodic axes runs the
//! same operations on the same operands as before.
//!
//! The nearest image is the only one within the support when the period is at least two
//! support radii (the scene refuses shorter periods), so a row lists each neighbour once and
//! the neighbour relation stays symmetric.

use crate::math::Vector;

/// The periodic axes of a run: on axis a, positions live in [lo[a], lo[a] + len[a]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Periodicity<const D: usize> {
    lo: [f64; D],
    len: [f64; D],
    /// L/2 on a periodic axis, +∞ on an open one.
    half: [f64; D],
    /// No axis is periodic: [`Periodicity::near`] returns its point without a comparison (the
    /// same result, the comparisons' work left out of every pair loop of an open scene).
    open: bool,
}

impl<const D: usize> Default for Periodicity<D> {
    fn default() -> Self {
        Self::none()
    }
}

impl<const D: usize> Periodicity<D> {
    /// No periodic axis.
    pub const fn none() -> Self {
        Self {
            lo: [0.0; D],
            len: [0.0; D],
            half: [f64::INFINITY; D],
            open: true,
        }
    }

    /// Periodic on the axes given as `Some((lo, hi))`, hi > lo (m).
    pub fn new(axes: [Option<(f64, f64)>; D]) -> Self {
        let mut p = Self::none();
        for (a, axis) in axes.iter().enumerate() {
            if let Some((lo, hi)) = *axis {
                assert!(hi > lo && lo.is_finite() && hi.is_finite(), "bad period");
                p.lo[a] = lo;
                p.len[a] = hi - lo;
                p.half[a] = 0.5 * (hi - lo);
                p.open = false;
            }
        }
        p
    }

    /// The period [lo, hi) of axis `a`, if it is periodic.
    pub fn axis(&self, a: usize) -> Option<(f64, f64)> {
        self.half[a]
            .is_finite()
            .then(|| (self.lo[a], self.lo[a] + self.len[a]))
    }

    /// True when some axis is periodic.
    pub fn any(&self) -> bool {
        !self.open
    }

    /// The image of `p` nearest `x`, both inside the period: p itself on an open axis and
    /// wherever |p − x| ≤ L/2, p ∓ L otherwise.
    #[inline(always)]
    pub fn near(&self, p: Vector<D>, x: Vector<D>) -> Vector<D> {
        if self.open {
            return p;
        }
        let mut q = p;
        for a in 0..D {
            let r = p[a] - x[a];
            if r > self.half[a] {
                q[a] = p[a] - self.len[a];
            } else if r < -self.half[a] {
                q[a] = p[a] + self.len[a];
            }
        }
        q
    }

    /// `p` − `x` to the nearest image of `p`.
    #[inline(always)]
    pub fn separation(&self, p: Vector<D>, x: Vector<D>) -> Vector<D> {
        self.near(p, x) - x
    }

    /// `x` put back into the period on every periodic axis (at most one period away, as after
    /// a drift or a shift).
    #[inline(always)]
    pub fn wrap(&self, x: Vector<D>) -> Vector<D> {
        let mut q = x;
        for a in 0..D {
            if self.half[a].is_finite() {
                let hi = self.lo[a] + self.len[a];
                if q[a] >= hi {
                    q[a] -= self.len[a];
                } else if q[a] < self.lo[a] {
                    q[a] += self.len[a];
                }
                // a particle a rounding error below lo lands on hi itself: keep it inside
                if q[a] >= hi {
                    q[a] = self.lo[a];
                }
            }
        }
        q
    }

    /// `v` with its components along the periodic axes set to zero: the part of the body force
    /// a hydrostatic pressure can balance (none can along a periodic axis).
    pub fn open_part(&self, v: Vector<D>) -> Vector<D> {
        let mut q = v;
        for a in 0..D {
            if self.half[a].is_finite() {
                q[a] = 0.0;
            }
        }
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    type V2 = Vector<2>;

    #[test]
    fn open_axes_are_the_identity_bit_for_bit() {
        let p = Periodicity::<2>::none();
        for (a, b) in [(0.3, -1e300), (f64::MAX, -f64::MAX), (1e-300, 0.1)] {
            let (x, y) = (V2::new(a, b), V2::new(b, a));
            assert_eq!(p.near(x, y), x);
            assert_eq!(p.wrap(x), x);
            assert_eq!(p.separation(x, y), x - y);
        }
        assert!(!p.any());
    }

    #[test]
    fn the_nearest_image_is_within_half_a_period() {
        let p = Periodicity::new([Some((-0.5, 1.5)), None]);
        assert_eq!(p.axis(0), Some((-0.5, 1.5)));
        assert_eq!(p.axis(1), None);
        let x = V2::new(-0.4, 0.0);
        let q = p.near(V2::new(1.45, 7.0), x);
        assert!((q.x - (1.45 - 2.0)).abs() <= f64::EPSILON * 4.0, "{q}");
        assert_eq!(q.y, 7.0);
        // inside half a period nothing moves
        assert_eq!(p.near(V2::new(0.5, 0.0), x), V2::new(0.5, 0.0));
        for k in 0..200 {
            let a = -0.5 + 2.0 * k as f64 / 200.0;
            let r = p.separation(V2::new(a, 0.0), x);
            assert!(r.x.abs() <= 1.0, "{a}: {r}");
        }
    }

    #[test]
    fn wrapping_lands_inside_the_period() {
        let p = Periodicity::new([None, Some((0.0, 1.0))]);
        for y in [-0.25, -1e-17, 0.0, 0.999, 1.0, 1.75] {
            let w = p.wrap(V2::new(3.0, y));
            assert!((0.0..1.0).contains(&w.y), "{y} -> {}", w.y);
            assert_eq!(w.x, 3.0);
        }
        assert_eq!(p.open_part(V2::new(2.0, -9.81)), V2::new(2.0, 0.0));
    }
}
