//! The paper's production row, linear MLS in 2D (eq. 10 with the full derivative, the formulas
//! of [`super::mls`]), written for throughput: the neighbours are gathered once into
//! structure-of-arrays buffers (per thread, reused), the kernel is evaluated four neighbours at
//! a time in packed arithmetic, the moments are summed in two interleaved lanes, and the 3 × 3
//! moment matrix is factored (LDLᵀ) and solved by hand. A row's sums run in a fixed order, so its
//! result does not depend on the thread count; it agrees with the generic row to round-off
//! (tested), not bitwise.

use super::weighting::Weighting;
use super::{Cloud, ShapeError};
use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use std::cell::RefCell;
use wide::{f64x2, f64x4};

/// Per-neighbour buffers of one row, padded to a multiple of four lanes.
#[derive(Default)]
struct Scratch {
    /// r = x_j − x
    rx: Vec<f64>,
    ry: Vec<f64>,
    /// the weighting factor, then w_j = W(x − x_j)·factor
    w: Vec<f64>,
    /// ∇w_j
    gx: Vec<f64>,
    gy: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch::default());
}

/// One row N_j(x), ∇N_j(x) for the neighbours `nbrs` of x; see [`super::mls`].
#[allow(clippy::too_many_arguments)]
#[inline]
pub fn linear_row_2d<K: Kernel, Wt: Weighting>(
    kernel: &ScaledKernel<K, 2>,
    h: f64,
    x: &Vector<2>,
    cloud: &Cloud<2>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<2>],
    point: usize,
) -> Result<f64, ShapeError> {
    let len = nbrs.len();
    let singular = ShapeError::Singular {
        point,
        neighbours: len,
    };
    if len < 3 {
        return Err(singular);
    }
    SCRATCH
        .with_borrow_mut(|s| {
            let padded = len.div_ceil(4) * 4;
            for v in [&mut s.rx, &mut s.ry, &mut s.w, &mut s.gx, &mut s.gy] {
                v.resize(padded, 0.0);
            }
            let (rx, ry) = (&mut s.rx[..padded], &mut s.ry[..padded]);
            let (w, gx, gy) = (&mut s.w[..padded], &mut s.gx[..padded], &mut s.gy[..padded]);
            let inv_h = 1.0 / h;
            // gather r = x_j − x and the weighting factors; padding lanes get r = 0 and factor 0,
            // so that they carry w = ∇w = 0
            for (k, &j) in nbrs.iter().enumerate() {
                let j = j as usize;
                let p = cloud.at(j, x);
                rx[k] = p.x - x.x;
                ry[k] = p.y - x.y;
                w[k] = Wt::factor(cloud.volumes[j]);
            }
            for k in len..padded {
                (rx[k], ry[k], w[k]) = (0.0, 0.0, 0.0);
            }
            let (cx, cy) = weights_and_centroid(kernel, inv_h, rx, ry, w, gx, gy);
            let (m, mx, my) = moments(inv_h, cx, cy, rx, ry, w, gx, gy);
            let chol = Ldlt3::new(&m)?;
            let kappa = centred_condition(&m);
            // γ = M⁻¹ p(−c); γₐ = M⁻¹ (∂ₐp/h − ∂ₐM γ) with ∂ₐp = e₁₊ₐ
            let gamma = chol.solve([1.0, -cx, -cy]);
            let dmg = |d: &[f64; 6]| {
                [
                    d[0] * gamma[0] + d[1] * gamma[1] + d[2] * gamma[2],
                    d[1] * gamma[0] + d[3] * gamma[1] + d[4] * gamma[2],
                    d[2] * gamma[0] + d[4] * gamma[1] + d[5] * gamma[2],
                ]
            };
            let (ax, ay) = (dmg(&mx), dmg(&my));
            let gamma_x = chol.solve([-ax[0], inv_h - ax[1], -ax[2]]);
            let gamma_y = chol.solve([-ay[0], -ay[1], inv_h - ay[2]]);
            for (k, (n, g)) in n.iter_mut().zip(grad.iter_mut()).enumerate() {
                let (a, b, w) = (rx[k] * inv_h - cx, ry[k] * inv_h - cy, w[k]);
                let gp = gamma[0] + gamma[1] * a + gamma[2] * b;
                let gpx = gamma_x[0] + gamma_x[1] * a + gamma_x[2] * b;
                let gpy = gamma_y[0] + gamma_y[1] * a + gamma_y[2] * b;
                *n = gp * w;
                *g = Vector::<2>::new(gpx * w + gp * gx[k], gpy * w + gp * gy[k]);
            }
            Some(kappa)
        })
        .ok_or(singular)
}

/// Fills w_j = W(x − x_j)·factor (`w` holds the factors on entry) and ∇w_j into `gx`, `gy`,
/// four neighbours at a time, and returns the weighted centroid as c = (x̄ − x)/h.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn weights_and_centroid<K: Kernel>(
    kernel: &ScaledKernel<K, 2>,
    inv_h: f64,
    rx: &[f64],
    ry: &[f64],
    w: &mut [f64],
    gx: &mut [f64],
    gy: &mut [f64],
) -> (f64, f64) {
    // w_j = W(x − x_j)·factor and ∇w_j = (x − x_j)·s_j·factor = −r·s_j·factor, four at a
    // time, with the sums Σw and Σw r of the weighted centroid in four lanes
    let four = |v: &[f64]| f64x4::new([v[0], v[1], v[2], v[3]]);
    let (mut sw, mut swx, mut swy) = (f64x4::ZERO, f64x4::ZERO, f64x4::ZERO);
    for ((((rx, ry), w), gx), gy) in rx
        .chunks_exact(4)
        .zip(ry.chunks_exact(4))
        .zip(w.chunks_exact_mut(4))
        .zip(gx.chunks_exact_mut(4))
        .zip(gy.chunks_exact_mut(4))
    {
        let (rx, ry, f) = (four(rx), four(ry), four(w));
        let (wk, sk) = kernel.value_radial4(rx * rx + ry * ry);
        // −s·factor: negation is exact, so −r·(s·factor) has the bits of (−r)·(s·factor)
        let (wf, sf) = (wk * f, -(sk * f));
        w.copy_from_slice(&wf.to_array());
        gx.copy_from_slice(&(rx * sf).to_array());
        gy.copy_from_slice(&(ry * sf).to_array());
        sw += wf;
        swx += wf * rx;
        swy += wf * ry;
    }
    // the weighted centroid, as c = (x̄ − x)/h
    let (sw, swx, swy) = (sum4(sw), sum4(swx), sum4(swy));
    if sw > 0.0 {
        (swx * inv_h / sw, swy * inv_h / sw)
    } else {
        (0.0, 0.0)
    }
}

/// The upper triangles of M = Σ w p pᵀ and of its derivatives ∂ₐM = Σ ∂ₐw p pᵀ, with
/// p = (1, ξ, η) about the centroid c.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn moments(
    inv_h: f64,
    cx: f64,
    cy: f64,
    rx: &[f64],
    ry: &[f64],
    w: &[f64],
    gx: &[f64],
    gy: &[f64],
) -> ([f64; 6], [f64; 6], [f64; 6]) {
    // M = Σ w p pᵀ and ∂ₐM = Σ ∂ₐw p pᵀ with p = (1, ξ, η), ξ = r/h − c, upper triangles,
    // even and odd neighbours in the two lanes (padding lanes: finite ξ, zero weight)
    let two = |v: &[f64]| f64x2::new([v[0], v[1]]);
    let (ih, cx2, cy2) = (f64x2::splat(inv_h), f64x2::splat(cx), f64x2::splat(cy));
    let mut m = [f64x2::ZERO; 6];
    let mut mx = [f64x2::ZERO; 6];
    let mut my = [f64x2::ZERO; 6];
    for ((((rx, ry), w), gx), gy) in rx
        .chunks_exact(2)
        .zip(ry.chunks_exact(2))
        .zip(w.chunks_exact(2))
        .zip(gx.chunks_exact(2))
        .zip(gy.chunks_exact(2))
    {
        let (a, b) = (two(rx) * ih - cx2, two(ry) * ih - cy2);
        let (w, gx, gy) = (two(w), two(gx), two(gy));
        let p = [f64x2::ONE, a, b, a * a, a * b, b * b];
        for e in 0..6 {
            m[e] += w * p[e];
            mx[e] += gx * p[e];
            my[e] += gy * p[e];
        }
    }
    let fold = |v: [f64x2; 6]| v.map(|l| l.as_array_ref()[0] + l.as_array_ref()[1]);
    (fold(m), fold(mx), fold(my))
}

/// The sum of four lanes as (l₀ + l₁) + (l₂ + l₃), whatever instruction set the build targets:
/// `wide`'s own reduction adds (l₀ + l₂) + (l₁ + l₃) where AVX is enabled, which would make a
/// build for the machine's own instruction set (`-C target-cpu=native`) round differently.
#[inline(always)]
fn sum4(v: f64x4) -> f64 {
    let l = v.to_array();
    (l[0] + l[1]) + (l[2] + l[3])
}

/// κ(M) of a moment matrix about the weighted centroid, given by its upper triangle: there the
/// first moments M₀₁, M₀₂ vanish (to round-off), so the eigenvalues are M₀₀ and those of the
/// second-moment block, in closed form.
#[inline(always)]
fn centred_condition(m: &[f64; 6]) -> f64 {
    let mean = 0.5 * (m[3] + m[5]);
    let radius = (0.25 * (m[3] - m[5]) * (m[3] - m[5]) + m[4] * m[4]).sqrt();
    let (lo, hi) = (mean - radius, mean + radius);
    m[0].max(hi) / m[0].min(lo)
}

/// The LDLᵀ factors of a symmetric 3 × 3 matrix given by its upper triangle
/// (m₀₀, m₀₁, m₀₂, m₁₁, m₁₂, m₂₂): the strict lower triangle of the unit L and the reciprocal
/// of D. Free of square roots, so the factorisation is a short chain of three divisions.
struct Ldlt3 {
    l10: f64,
    l20: f64,
    l21: f64,
    inv_d: [f64; 3],
}

impl Ldlt3 {
    /// None when the matrix is not positive definite, or singular to working precision by the
    /// criterion of the generic row, there on the Cholesky pivots Lᵢᵢ = √dᵢ:
    /// min dᵢ ≤ 1e3·ε max dᵢ (κ(M) ≥ max dᵢ / min dᵢ).
    #[inline(always)]
    fn new(m: &[f64; 6]) -> Option<Self> {
        // a pivot that is not positive (or NaN) refuses the matrix
        let positive = |d: f64| Some(d).filter(|d| *d > 0.0);
        let d0 = positive(m[0])?;
        let i0 = 1.0 / d0;
        let (l10, l20) = (m[1] * i0, m[2] * i0);
        let d1 = positive(m[3] - l10 * m[1])?;
        let i1 = 1.0 / d1;
        let e21 = m[4] - l20 * m[1];
        let l21 = e21 * i1;
        let d2 = positive(m[5] - l20 * m[2] - l21 * e21)?;
        let (lo, hi) = (d0.min(d1).min(d2), d0.max(d1).max(d2));
        if lo <= 1e3 * f64::EPSILON * hi {
            return None;
        }
        Some(Self {
            l10,
            l20,
            l21,
            inv_d: [i0, i1, 1.0 / d2],
        })
    }

    /// M⁻¹ b: L z = b, then Lᵀ y = D⁻¹ z.
    #[inline(always)]
    fn solve(&self, b: [f64; 3]) -> [f64; 3] {
        let z0 = b[0];
        let z1 = b[1] - self.l10 * z0;
        let z2 = b[2] - self.l20 * z0 - self.l21 * z1;
        let y2 = z2 * self.inv_d[2];
        let y1 = z1 * self.inv_d[1] - self.l21 * y2;
        let y0 = z0 * self.inv_d[0] - self.l10 * y1 - self.l20 * y2;
        [y0, y1, y2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_lanes_are_summed_in_the_portable_order() {
        // (l₀ + l₁) + (l₂ + l₃) = 1e16 − 1e16 = 0, each 1 lost to rounding beside 1e16;
        // AVX's (l₀ + l₂) + (l₁ + l₃) would give 2
        assert_eq!(sum4(f64x4::new([1e16, 1.0, -1e16, 1.0])), 0.0);
        assert_eq!(sum4(f64x4::new([1.0, 2.0, 3.0, 4.0])), 10.0);
    }
}
