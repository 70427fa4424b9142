//! Classic SPH kernel estimate: N_j(x) = V_j W(x − x_j, h), ∇N_j(x) = V_j ∇ₓW(x − x_j, h)
//! (Gingold & Monaghan 1977; Lucy 1977). Reproduces no polynomial exactly on a general cloud,
//! and not even constants where the support is truncated.

use super::{Approximation, Cloud, ShapeError};
use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;
use wide::f64x4;

/// N_j = V_j W(x − x_j), ∇N_j = V_j ∇W one neighbour at a time.
#[inline(always)]
fn scalar_rows<K: Kernel, const D: usize>(
    kernel: &ScaledKernel<K, D>,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<D>],
) {
    for (s, &j) in nbrs.iter().enumerate() {
        let j = j as usize;
        let (w, dw) = kernel.value_gradient(&(x - cloud.at(j, x)));
        let v = cloud.volumes[j];
        n[s] = v * w;
        grad[s] = dw * v;
    }
}

/// N_j = V_j W(x − x_j), ∇N_j = V_j ∇W for the neighbours `nbrs` of x: in 2D four neighbours
/// at a time, bitwise equal to one at a time. Also the first pass of the Shepard functions.
#[inline(always)]
pub(crate) fn kernel_estimate<K: Kernel, const D: usize>(
    kernel: &ScaledKernel<K, D>,
    x: &Vector<D>,
    cloud: &Cloud<D>,
    nbrs: &[u32],
    n: &mut [f64],
    grad: &mut [Vector<D>],
) {
    if D == 2 {
        // four neighbours at a time in packed arithmetic, the same operations lane by lane
        let mut done = 0;
        for ((js, n), g) in nbrs
            .chunks_exact(4)
            .zip(n.chunks_exact_mut(4))
            .zip(grad.chunks_exact_mut(4))
        {
            let j = [js[0], js[1], js[2], js[3]].map(|j| j as usize);
            let p = j.map(|j| cloud.at(j, x));
            let rx = f64x4::new(p.map(|p| x[0] - p[0]));
            let ry = f64x4::new(p.map(|p| x[1] - p[1]));
            let v = f64x4::new(j.map(|j| cloud.volumes[j]));
            let (w, s) = kernel.value_radial4(rx * rx + ry * ry);
            let (nw, gx, gy) = (w * v, rx * s * v, ry * s * v);
            let (nw, gx, gy) = (nw.to_array(), gx.to_array(), gy.to_array());
            for l in 0..4 {
                n[l] = nw[l];
                (g[l][0], g[l][1]) = (gx[l], gy[l]);
            }
            done += 4;
        }
        scalar_rows(
            kernel,
            x,
            cloud,
            &nbrs[done..],
            &mut n[done..],
            &mut grad[done..],
        );
    } else {
        scalar_rows(kernel, x, cloud, nbrs, n, grad);
    }
}

/// The classic SPH kernel estimate.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClassicSph;

impl<const D: usize> Approximation<D> for ClassicSph {
    const NAME: &'static str = "classic_sph";
    const MIN_NEIGHBOURS: usize = 1;

    #[inline]
    fn row<K: Kernel>(
        kernel: &ScaledKernel<K, D>,
        _h: f64,
        x: &Vector<D>,
        cloud: &Cloud<D>,
        nbrs: &[u32],
        n: &mut [f64],
        grad: &mut [Vector<D>],
        _point: usize,
    ) -> Result<f64, ShapeError> {
        kernel_estimate(kernel, x, cloud, nbrs, n, grad);
        Ok(1.0)
    }

    fn condition<K: Kernel>(
        _: &ScaledKernel<K, D>,
        _: f64,
        _: &Vector<D>,
        _: &Cloud<D>,
        _: &[u32],
    ) -> f64 {
        1.0
    }
}
