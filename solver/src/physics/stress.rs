//! Cauchy stress of a Newtonian fluid, eq. 14: σ = −pI + 2μd′, with the rate of deformation
//! d = ½(l + lᵀ) and its deviator d′ = d − ⅓tr(d)I (eq. 15). In 2D the flow is plane
//! (d_zz = 0), so the in-plane deviator is also d − ⅓tr(d)I: the ⅓ stays, it is not ½.

use crate::math::Tensor;

/// d′ = sym(l) − ⅓ tr(l) I for the velocity gradient l (1/s), eq. 15.
#[inline]
pub fn deviatoric_rate<const D: usize>(l: &Tensor<D>) -> Tensor<D> {
    let d = (l + l.transpose()) * 0.5;
    d - Tensor::<D>::identity() * (l.trace() / 3.0)
}

/// σ = −pI + 2μ d′ (Pa), eq. 14.
#[inline]
pub fn cauchy_stress<const D: usize>(p: f64, mu: f64, l: &Tensor<D>) -> Tensor<D> {
    deviatoric_rate(l) * (2.0 * mu) - Tensor::<D>::identity() * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_rotation_has_no_viscous_stress() {
        let l = Tensor::<2>::new(0.0, -3.0, 3.0, 0.0);
        assert_eq!(cauchy_stress(5.0, 2.0, &l), Tensor::<2>::identity() * -5.0);
    }

    #[test]
    fn shear_and_dilatation() {
        // simple shear v_x = γ̇ y: σ_xy = μ γ̇
        let l = Tensor::<2>::new(0.0, 4.0, 0.0, 0.0);
        let s = cauchy_stress(0.0, 0.5, &l);
        assert!((s[(0, 1)] - 2.0).abs() < 1e-15 && (s[(1, 0)] - 2.0).abs() < 1e-15);
        // uniform dilatation in 3D has no deviator
        let l3 = Tensor::<3>::identity() * 2.0;
        assert!(deviatoric_rate(&l3).norm() < 1e-15);
        // plane dilatation in 2D keeps ⅓ of the trace: d′_xx = 2 − 4/3
        let d2 = deviatoric_rate(&(Tensor::<2>::identity() * 2.0));
        assert!((d2[(0, 0)] - 2.0 / 3.0).abs() < 1e-15);
    }
}
