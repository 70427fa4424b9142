//! The velocity gradient l_k = Σ_j (v_j − v_k) ⊗ ∇N_j(x_k), the continuity rate of eq. 29,
//! D_i = −ρ_i Σ_j (v_j − v_i)·∇N_j(x_i), and the interpolated velocity of eq. 36,
//! v̂_i = Σ_j v_j N_j(x_i).
//!
//! Sums over neighbours use differences (v_j − v_k): equal to the plain sums because
//! Σ_j ∇N_j = 0, with round-off that does not grow with |v|/h.

use crate::par::ROW_BLOCK;
use crate::simulation::shapes::{PairShape, ShapeMode, Shapes};
use crate::simulation::{Simulation, T2, V2};
use rayon::prelude::*;

/// l_k = Σ_j (v_j − v_k) ⊗ ∇N_j(x_k) over the row of node k.
#[inline(always)]
pub(in crate::simulation) fn velocity_gradient<S: ShapeMode>(
    shapes: &Shapes<'_>,
    v: &[V2],
    k: usize,
) -> T2 {
    let mut l = T2::zeros();
    let vk = v[k];
    S::own(shapes, k, |j, pair| {
        l += (v[j] - vk) * pair.grad().transpose();
    });
    l
}

/// D_i (eq. 29) and v̂_i (eq. 36) of every fluid node from the velocities v^{k+½}.
pub(in crate::simulation) fn continuity_and_interpolated_velocity<S: ShapeMode>(
    sim: &mut Simulation,
) {
    continuity_pass(sim, |shapes, vel, rho, i| {
        let vi = vel[i];
        let (mut div, mut v) = (0.0, V2::zeros());
        S::own(shapes, i, |j, pair| {
            let vj = vel[j];
            div += (vj - vi).dot(&pair.grad());
            v += vj * pair.n();
        });
        (-rho[i] * div, v)
    });
}

/// D_i and v̂_i as [`continuity_and_interpolated_velocity`] and, in the same sweep over each
/// row, L_i of v^{k+½} as [`velocity_gradient`] (the shift's Taylor correction reads it): each
/// sum in its own order, the same bits as the two sweeps.
pub(in crate::simulation) fn continuity_and_velocity_gradient<S: ShapeMode>(sim: &mut Simulation) {
    let nf = sim.n_fluid;
    let (vel, rho) = (&sim.vel, &sim.rho);
    let shapes = shapes!(sim);
    let gradients = &mut sim.gradients.velocity;
    gradients.resize(nf, T2::zeros());
    sim.drho[..nf]
        .par_iter_mut()
        .zip(&mut sim.vhat[..])
        .zip(&mut gradients[..])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, ((d, vh), l))| {
            let vi = vel[i];
            let (mut div, mut v, mut g) = (0.0, V2::zeros(), T2::zeros());
            S::own(&shapes, i, |j, pair| {
                let vj = vel[j];
                div += (vj - vi).dot(&pair.grad());
                v += vj * pair.n();
                g += (vj - vi) * pair.grad().transpose();
            });
            (*d, *vh, *l) = (-rho[i] * div, v, g);
        });
}

/// Sets the continuity rate D_i and the drift velocity v̂_i of every fluid node to
/// `node(shapes, velocities, densities, i)`, in parallel over the nodes (the loop both forms of
/// the equations share).
pub(in crate::simulation) fn continuity_pass(
    sim: &mut Simulation,
    node: impl Fn(&Shapes<'_>, &[V2], &[f64], usize) -> (f64, V2) + Sync,
) {
    let nf = sim.n_fluid;
    let (vel, rho) = (&sim.vel, &sim.rho);
    let shapes = shapes!(sim);
    sim.drho[..nf]
        .par_iter_mut()
        .zip(&mut sim.vhat[..])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, (d, vh))| (*d, *vh) = node(&shapes, vel, rho, i));
}

/// ∇ρ_i = Σ_j (ρ_j − ρ_i) ∇N_j(x_i) from this step's shape functions (exact for a linear ρ
/// under MLS); the density diffusion and the shift's Taylor correction read it.
#[inline]
pub(in crate::simulation) fn density_gradient<S: ShapeMode>(
    shapes: &Shapes<'_>,
    rho: &[f64],
    i: usize,
) -> V2 {
    let (ri, mut sum) = (rho[i], V2::zeros());
    S::own(shapes, i, |j, pair| sum += pair.grad() * (rho[j] - ri));
    sum
}
