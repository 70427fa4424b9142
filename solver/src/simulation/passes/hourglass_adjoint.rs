//! The adjoint part of the hourglass control (`method.hourglass_form = "adjoint"`,
//! [`crate::physics::HourglassForm`]): what turns the pair force of
//! [`crate::physics::add_hourglass_control`] into the force of a dissipation function.
//!
//! The pair force is F_i = −Σ_j κ_ij u_ij x_ij, with u_ij = ε_ij·x_ij the residual
//! ε_ij = v_ij − ½(L_i + L_j) x_ij along the pair, and κ_ij = M_i M_j s_ij Π_ij / u_ij ≥ 0
//! Monaghan's coefficient (s = W′/|x| < 0, Π of α = β). Those are the direct derivatives of
//! D = ¼ Σ_i Σ_j κ_ij u_ij² over the pair sum. The residual also depends on the velocities
//! through L_k = Σ_j (v_j − v_k) ⊗ ∇N_j(x_k). With T_k = Σ_j κ_kj u_kj x_kj ⊗ x_kj, a
//! symmetric tensor per node, that dependence gives
//!
//! F_m += ½ [Σ_k T_k ∇N_m(x_k) − T_m Σ_j ∇N_j(x_m)],
//!
//! summed over the fluid nodes k whose rows hold m (the transposed index, as the internal
//! force gathers). The k = m term of the first sum and the j = m term of the second cancel,
//! so both sums run over whole rows. Then F = −∂D/∂v, and the work is F·v = −2D ≤ 0: the term
//! never adds energy. This holds when the wall nodes' velocities are taken as given; a wall
//! that carries the fluid's velocity is outside it. D is unchanged by a rigid motion wherever
//! L reproduces linear fields (linear MLS), so Σ F = 0 and Σ x × F = 0. Only the hourglass
//! control's nodes (the free fluid) take part, as in the pair form.

use crate::kernel::{Kernel, ScaledKernel};
use crate::par::ROW_BLOCK;
use crate::physics::artificial_viscosity::monaghan_pi;
use crate::simulation::shapes::{PairShape, ShapeMode};
use crate::simulation::{Simulation, T2, V2};
use rayon::prelude::*;

/// Adds the adjoint part to `acc` at every free fluid node, for β = `beta` and the nodes'
/// sound speeds `sound_speeds`, with the velocity gradients in `sim.gradients.velocity` (of
/// the velocities the pair form read).
pub(in crate::simulation) fn add_hourglass_adjoint<K: Kernel, S: ShapeMode>(
    sim: &Simulation,
    beta: f64,
    sound_speeds: &[f64],
    acc: &mut [V2],
) {
    let nh = sim.fluid_end();
    let h = sim.params.h;
    let kernel = ScaledKernel::<K, 2>::new(h);
    let eps = 0.01 * h * h;
    let (pos, vel, rho, mass) = (&sim.pos, &sim.vel, &sim.rho, &sim.mass);
    let (grads, periodic, nbrs) = (&sim.gradients.velocity, sim.params.periodic, &sim.nbrs);
    let tensors: Vec<T2> = (0..nh)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| {
            let mut t = T2::zeros();
            for &j in nbrs.row(i) {
                let j = j as usize;
                if j >= nh || j == i {
                    continue;
                }
                let r = pos[i] - periodic.near(pos[j], pos[i]);
                let residual = (vel[i] - vel[j]) - (grads[i] + grads[j]) * r * 0.5;
                let u = residual.dot(&r);
                let c = 0.5 * (sound_speeds[i] + sound_speeds[j]);
                let r2 = r.norm_squared();
                let pi = monaghan_pi(beta, h, eps, u, r2, c, rho[i] + rho[j]);
                let (_, s) = kernel.value_radial(r2);
                // κ u = M_i M_j s Π
                t += r * r.transpose() * (mass[i] * mass[j] * s * pi);
            }
            t
        })
        .collect();
    let shapes = shapes!(sim);
    acc[..nh]
        .par_iter_mut()
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(m, a)| {
            let mut f = V2::zeros();
            S::transposed(&shapes, m, |k, pair| {
                if k < nh {
                    f += tensors[k] * pair.grad();
                }
            });
            let mut g = V2::zeros();
            S::own(&shapes, m, |_, pair| g += pair.grad());
            f -= tensors[m] * g;
            *a += f * (0.5 / mass[m]);
        });
}
