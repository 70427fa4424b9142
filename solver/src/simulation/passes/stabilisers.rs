//! The stabilisers the paper does not use, each a pass of its own that a scene switches on in
//! `[method]` and that costs nothing when off (the pass is chosen once, in
//! [`crate::simulation::Simulation::new`]). The defaults are those of `method.scheme`
//! ([`crate::scene::Scheme`]): the recommended scheme or the paper's.
//!
//! | stabiliser | what it adds | scene key | recommended | paper |
//! |---|---|---|---|---|
//! | Monaghan's artificial viscosity | a pair force on approaching neighbours, after the mass treatment ([`crate::physics::add_artificial_viscosity`]) | `method.artificial_viscosity` (α) | 0 (off) | 0 (off) |
//! | linear bulk viscosity | a pressure −b ρ c h ∇·v from the row's divergence, added before the forces; zero for divergence-free motion ([`crate::physics::bulk_viscous_pressure`]) | `method.bulk_viscosity` (b) | 0 (off) | 0 (off) |
//! | hourglass control | Monaghan's pair force on the part of each pair's relative velocity the nodal velocity gradients do not explain, zero for linear fields ([`crate::physics::add_hourglass_control`], after Ganzenmüller 2015) | `method.hourglass` (β) | 0.5 | 0 (off) |
//! | δ-SPH density diffusion | a diffusive term in the continuity rate, with the gradient term of Antuono et al. 2010 ([`crate::physics::add_density_diffusion`]) or with the hydrostatic part taken out, after Fourtakas et al. 2019 ([`crate::physics::add_hydrostatic_density_diffusion`]) | `method.density_diffusion` (δ), `method.density_diffusion_form` (`"gradient"`, `"hydrostatic"`) | 0.1, `"gradient"` | 0 (off) |
//! | particle shifting | a move down the concentration gradient, tangential at a free surface, with the Taylor correction of ρ and v ([`crate::physics::shifting`], its own pass [`super::shifting`]) | `method.shifting` (A), `method.shifting_region` (its surface region's depth, 2 dx) | 4 | 0 (off) |
//! | tension clipping | p = max(p, 0) wherever eq. 16 is used ([`crate::simulation::Params::pressure`]) | `method.negative_pressure` | `"keep"` (off) | `"keep"` (off) |

use super::energy_budget::{with_acceleration_term, with_density_term, AccelerationTerm};
use super::velocity_gradient::{density_gradient, velocity_gradient};
use crate::kernel::Kernel;
use crate::par::{fixed_sum, ROW_BLOCK};
use crate::physics::{
    add_artificial_viscosity, add_density_diffusion, add_hourglass_control,
    add_hydrostatic_density_diffusion, bulk_viscous_pressure, hydrostatic_potential,
    DiffusionNodes, HourglassNodes, HydrostaticDiffusionNodes, PairNodes,
};
use crate::simulation::shapes::{PairShape, ShapeMode};
use crate::simulation::{DensityFn, Simulation, V2};
use rayon::prelude::*;

/// Adds the artificial viscosity to the accelerations, when the scene asks for it.
pub(in crate::simulation) fn apply_artificial_viscosity(sim: &mut Simulation) {
    if let Some(pass) = sim.passes.artificial_viscosity {
        with_acceleration_term(sim, AccelerationTerm::ArtificialViscosity, pass);
    }
}

/// Adds the linear bulk viscosity to the fluid nodes' pressures or stresses, when the scene
/// asks for it.
pub(in crate::simulation) fn apply_bulk_viscosity(sim: &mut Simulation) {
    if let Some(pass) = sim.passes.bulk_viscosity {
        pass(sim);
    }
}

/// p_b = −b ρ c h ∇·v ([`bulk_viscous_pressure`]) at every fluid node, ∇·v from this step's
/// shape functions at the velocities the stress reads (v* when viscous, v^{k−½} otherwise),
/// added to the pressure the forces read (inviscid) or to the stress (viscous: σ − p_b I).
/// Its dissipation Σ_k V_k ζ_k (∇·v_k)², ζ = b ρ c h, joins the budget's viscous rate.
pub(in crate::simulation) fn bulk_viscosity<S: ShapeMode, const VISCOUS: bool>(
    sim: &mut Simulation,
) {
    let nf = sim.n_fluid;
    let shapes = shapes!(sim);
    let p = &sim.params;
    let v = if VISCOUS { &sim.vstar } else { &sim.vel };
    let rho = &sim.rho;
    let divergence = |k: usize| {
        let (vk, mut div) = (v[k], 0.0);
        S::own(&shapes, k, |j, pair| div += (v[j] - vk).dot(&pair.grad()));
        div
    };
    let bulk = |k: usize, div: f64| {
        let c = p.material.sound_speed(rho[k]);
        bulk_viscous_pressure(p.bulk_viscosity, p.h, rho[k], c, div)
    };
    if sim.budget.on {
        let vol = &sim.vol;
        let [rate] = fixed_sum(nf, |k| {
            let div = divergence(k);
            [-vol[k] * bulk(k, div) * div]
        });
        if VISCOUS {
            sim.budget.viscous_rate += rate;
        } else {
            sim.budget.viscous_rate = rate;
        }
    }
    if VISCOUS {
        sim.stress[..nf]
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, s)| {
                let pb = bulk(k, divergence(k));
                s[(0, 0)] -= pb;
                s[(1, 1)] -= pb;
            });
    } else {
        sim.pressure[..nf]
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, pk)| *pk += bulk(k, divergence(k)));
    }
}

/// Adds the hourglass control to the accelerations, when the scene asks for it, with the nodal
/// velocity gradients L_i of the current velocities from this step's shape functions.
pub(in crate::simulation) fn apply_hourglass_control<S: ShapeMode>(sim: &mut Simulation) {
    let Some(pass) = sim.passes.hourglass else {
        return;
    };
    let nf = sim.n_fluid;
    let (vel, rho, shapes) = (&sim.vel, &sim.rho, shapes!(sim));
    let material = &sim.params.material;
    sim.vel_grad.resize(nf, crate::simulation::T2::zeros());
    sim.sound_speed.resize(nf, 0.0);
    sim.vel_grad
        .par_iter_mut()
        .zip(&mut sim.sound_speed[..])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, (l, c))| {
            *l = velocity_gradient::<S>(&shapes, vel, i);
            *c = material.sound_speed(rho[i]);
        });
    with_acceleration_term(sim, AccelerationTerm::Hourglass, pass);
}

/// The hourglass-control pass of kernel K over the current velocities and gradients.
pub(in crate::simulation) fn hourglass_control<K: Kernel>(sim: &Simulation, acc: &mut [V2]) {
    let nodes = HourglassNodes {
        positions: &sim.pos,
        velocities: &sim.vel,
        densities: &sim.rho,
        masses: &sim.mass,
        // the free fluid's: inlet particles, whose velocities are prescribed, take no part, as
        // wall nodes do not (a pair force against a prescribed velocity would push the fluid
        // with no reaction)
        gradients: &sim.vel_grad[..sim.fluid_end()],
        sound_speeds: &sim.sound_speed[..sim.fluid_end()],
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_hourglass_control::<K>(&nodes, p.hourglass, p.h, acc);
}

/// The density-diffusion pass of the scene's form, chosen once.
#[derive(Clone, Copy)]
pub(in crate::simulation) enum DensityPass {
    /// Antuono et al.'s gradient form: reads the nodal ∇ρ.
    Gradient(DensityFn),
    /// The hydrostatic form: reads the nodal [Φ, w].
    Hydrostatic(DensityFn),
}

/// Adds the density diffusion to the continuity rates, when the scene asks for it, with what
/// its form reads at the nodes: ∇ρ from this step's shape functions (exact for a linear ρ
/// under MLS), or Φ and w of the current densities and positions.
pub(in crate::simulation) fn apply_density_diffusion<S: ShapeMode>(sim: &mut Simulation) {
    let nf = sim.n_fluid;
    match sim.passes.density_diffusion {
        None => {}
        Some(DensityPass::Gradient(pass)) => {
            let (rho, shapes) = (&sim.rho, shapes!(sim));
            sim.grad_rho.resize(nf, V2::zeros());
            sim.grad_rho
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, g)| *g = density_gradient::<S>(&shapes, rho, i));
            with_density_term(sim, pass);
        }
        Some(DensityPass::Hydrostatic(pass)) => {
            let (pos, rho, p) = (&sim.pos, &sim.rho, &sim.params);
            sim.diffusion_potential.resize(nf, [0.0; 2]);
            sim.diffusion_potential
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, phi)| {
                    *phi = hydrostatic_potential(&p.material, p.gravity, pos[i], rho[i]);
                });
            with_density_term(sim, pass);
        }
    }
}

/// The artificial-viscosity pass of kernel K over the current state (v^{k−½} for fluid, the
/// wall values for wall nodes).
pub(in crate::simulation) fn artificial_viscosity<K: Kernel>(sim: &Simulation, acc: &mut [V2]) {
    let nodes = PairNodes {
        positions: &sim.pos,
        velocities: &sim.vel,
        densities: &sim.rho,
        masses: &sim.mass,
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_artificial_viscosity::<K>(&nodes, &p.material, p.artificial_viscosity, p.h, acc);
}

/// The δ-SPH density-diffusion pass of kernel K over the current state and the nodal density
/// gradients of this step.
pub(in crate::simulation) fn density_diffusion<K: Kernel>(sim: &Simulation, drho: &mut [f64]) {
    let nodes = DiffusionNodes {
        positions: &sim.pos,
        densities: &sim.rho,
        volumes: &sim.vol,
        gradients: &sim.grad_rho,
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_density_diffusion::<K>(&nodes, p.density_diffusion, p.h, p.material.c0(), drho);
}

/// The hydrostatic density-diffusion pass of kernel K over the current state and the nodal
/// [Φ, w] of this step.
pub(in crate::simulation) fn hydrostatic_density_diffusion<K: Kernel>(
    sim: &Simulation,
    drho: &mut [f64],
) {
    let nodes = HydrostaticDiffusionNodes {
        positions: &sim.pos,
        volumes: &sim.vol,
        potentials: &sim.diffusion_potential,
        neighbours: &sim.nbrs,
    };
    let p = &sim.params;
    add_hydrostatic_density_diffusion::<K>(&nodes, p.density_diffusion, p.h, p.material.c0(), drho);
}
