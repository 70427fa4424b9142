//! Classic SPH's own equations, for [`crate::approx::ApproxKind::SymmetricSph`]: the kernel
//! estimate of classic SPH with the symmetric form of the momentum equation and the standard
//! continuity equation (Monaghan 1992; PySPH's WCSPH scheme) instead of the Galerkin forms of
//! eq. 29 and 32:
//!
//! - dv_i/dt = Σ_j m_j (σ_i/ρ_i² + σ_j/ρ_j²) ∇_i W_ij + g, with σ = −pI inviscid and
//!   σ = −pI + 2μd′ from the kernel estimate of the velocity gradient with viscosity
//!   (Libersky & Petschek's form);
//! - dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij;
//! - positions move with v (eq. 36's interpolated velocity is the Galerkin scheme's).
//!
//! The pair terms are antisymmetric, so the pairs among fluid particles conserve linear momentum
//! to round-off, and the inviscid ones (along x_ij) angular momentum too (tested). The sums run
//! over node i's own row, wall (dummy) nodes included with the pressure and density extrapolated
//! to them, with m_j ∇_i W_ij = ρ_j · V_j ∇_i W_ij, the pair's ∇N_j(x_i) of the kernel estimate.

use super::velocity_gradient::continuity_pass;
use crate::par::ROW_BLOCK;
use crate::simulation::shapes::{PairShape, ShapeMode};
use crate::simulation::{Simulation, T2, V2};
use rayon::prelude::*;

/// a_i of the symmetric form at every fluid node.
pub(in crate::simulation) fn symmetric_accelerations<
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
>(
    sim: &mut Simulation,
) {
    let shapes = shapes!(sim);
    let (rho, pressure, stress, g) = (&sim.rho, &sim.pressure, &sim.stress, sim.params.gravity);
    sim.acc
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, a)| {
            let mut sum = V2::zeros();
            if VISCOUS {
                let si = stress[i] / (rho[i] * rho[i]);
                S::own(&shapes, i, |j, pair| {
                    let sj: T2 = stress[j] / (rho[j] * rho[j]);
                    sum += (si + sj) * pair.grad() * rho[j];
                });
            } else {
                let pi = pressure[i] / (rho[i] * rho[i]);
                S::own(&shapes, i, |j, pair| {
                    let pj = pressure[j] / (rho[j] * rho[j]);
                    sum -= pair.grad() * (rho[j] * (pi + pj));
                });
            }
            *a = if GRAVITY { sum + g } else { sum };
        });
}

/// dρ_i/dt = Σ_j m_j (v_i − v_j)·∇_i W_ij, and v̂_i = v_i (the drift moves particles with v).
pub(in crate::simulation) fn symmetric_continuity<S: ShapeMode>(sim: &mut Simulation) {
    continuity_pass(sim, |shapes, vel, rho, i| {
        let vi = vel[i];
        let mut rate = 0.0;
        S::own(shapes, i, |j, pair| {
            rate += (vi - vel[j]).dot(&pair.grad()) * rho[j];
        });
        (rate, vi)
    });
}
