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
        let (w, dw) = kernel.value_gradient(&(x - cloud.positions[j]));
        let v = cloud.volumes[j];
        n[s] = v * w;
        grad[s] = dw * v;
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
    ) -> Result<(), ShapeError> {
        if D == 2 {
            // four neighbours at a time in packed arithmetic, the same operations lane by lane
            let four = |f: &dyn Fn(usize) -> f64| f64x4::new([f(0), f(1), f(2), f(3)]);
            let mut done = 0;
            for ((js, n), g) in nbrs
                .chunks_exact(4)
                .zip(n.chunks_exact_mut(4))
                .zip(grad.chunks_exact_mut(4))
            {
                let p = |l: usize, a: usize| x[a] - cloud.positions[js[l] as usize][a];
                let (rx, ry) = (four(&|l| p(l, 0)), four(&|l| p(l, 1)));
                let v = four(&|l| cloud.volumes[js[l] as usize]);
                let (w, s) = kernel.value_radial4(rx * rx + ry * ry);
                let (nw, gx, gy) = (w * v, rx * s * v, ry * s * v);
                let (nw, gx, gy) = (nw.to_array(), gx.to_array(), gy.to_array());
                for l in 0..4 {
                    n[l] = nw[l];
                    g[l] = Vector::<D>::from_fn(|a, _| if a == 0 { gx[l] } else { gy[l] });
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
        Ok(())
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
