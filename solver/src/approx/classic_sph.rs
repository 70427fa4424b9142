//! Classic SPH kernel estimate: N_j(x) = V_j W(x − x_j, h), ∇N_j(x) = V_j ∇ₓW(x − x_j, h)
//! (Gingold & Monaghan 1977; Lucy 1977). Reproduces no polynomial exactly on a general cloud,
//! and not even constants where the support is truncated.

use super::{Approximation, Cloud, ShapeError};
use crate::kernel::{Kernel, ScaledKernel};
use crate::math::Vector;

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
        for (s, &j) in nbrs.iter().enumerate() {
            let j = j as usize;
            let (w, dw) = kernel.value_gradient(&(x - cloud.positions[j]));
            let v = cloud.volumes[j];
            n[s] = v * w;
            grad[s] = dw * v;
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
