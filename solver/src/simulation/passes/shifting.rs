//! Particle shifting with its free-surface treatment ([`crate::physics::shifting`]), when the
//! scene asks for it: after the drift, each fluid particle moves by δr_i, and its density and
//! velocity are carried there by their Taylor expansion, ρ_i += ∇ρ_i·δr_i, v_i += L_i δr_i, with
//! the gradients at x^k of this step's shape functions (Lind et al. 2012; ∇ρ^k for ∇ρ^{k+1},
//! a difference of O(Δt) in a correction of O(δr)).
//!
//! The velocity corrections would change the momentum by Σ_i M_i L_i δr_i, and the moves and
//! corrections together the angular momentum: the mass-weighted mean of the corrections is
//! taken off, then the rigid rotation that carries the change of angular momentum, so that the
//! shift conserves both exactly (tested), while a linear field is still carried exactly up to
//! those two global terms (zero for a symmetric flow). Energy is not conserved by the shift;
//! the diagnostics show its drift. On the
//! elliptical drop at dx = 0.025 m to t = 0.0076 s (measured with the first, own-row surface
//! rule), the Taylor correction of the velocity takes
//! the error of b from 1.4e-3 to 8e-4; without it the energy falls by 4e-4, with it it rises
//! by 3e-3 (the shift moves fixed masses into the sparse, faster parts of the flow).
//!
//! The shifted positions are the state x^{k+1}: the wall penetrations are counted after this
//! pass, which moves particles by their concentration alone, not by where a wall line is.

use super::velocity_gradient::{density_gradient, velocity_gradient};
use crate::kernel::Kernel;
use crate::method::Shifting;
use crate::par::{fixed_sum, ROW_BLOCK};
use crate::physics::{shift_displacements, Shift, ShiftCounts, ShiftNodes, ShiftRow};
use crate::simulation::memory::vec_bytes;
use crate::simulation::safeguards::splash_density;
use crate::simulation::shapes::ShapeMode;
use crate::simulation::{Simulation, T2, V2};
use crate::KernelKind;
use rayon::prelude::*;

/// The particle shift of one kernel, with its own arrays: the shifts δr_i of the step and the
/// work rows between its two sweeps.
#[derive(Clone)]
pub(in crate::simulation) struct ShiftingPass {
    pub of: Shifting,
    run: ShiftFn,
    shifts: Vec<Shift>,
    rows: Vec<ShiftRow>,
}

/// The shifts of the fluid particles for a scale A h U Δt (m²).
type ShiftFn = fn(&Simulation, &Shifting, f64, &mut Vec<ShiftRow>, &mut [Shift]) -> ShiftCounts;

impl ShiftingPass {
    pub fn new(of: Shifting, kernel: KernelKind) -> Self {
        Self {
            of,
            run: crate::with_kernel!(kernel, K => shifting::<K>),
            shifts: Vec::new(),
            rows: Vec::new(),
        }
    }

    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.shifts) + vec_bytes(&self.rows)
    }
}

/// The gradients the Taylor correction of the shift reads, ∇ρ^k and L_i of v^{k+½} at the
/// positions x^k of this step's shape functions: run after the kick and before the drift.
/// `velocity_fresh`: the continuity pass has taken L_i already (the Galerkin form does, in
/// its sweep over each row).
pub(in crate::simulation) fn shifting_gradients<S: ShapeMode>(
    sim: &mut Simulation,
    velocity_fresh: bool,
) {
    if sim.passes.stabilisers.shifting.is_none() {
        return;
    }
    let nf = sim.n_fluid;
    let (rho, vel, shapes) = (&sim.rho, &sim.vel, shapes!(sim));
    // the density diffusion's gradient form, when on, has taken ∇ρ^k from the same shape
    // functions and densities (the drift comes after it): it is not taken twice
    let density_gradient_fresh = sim.passes.stabilisers.diffuses_gradient();
    if density_gradient_fresh && velocity_fresh {
        return;
    }
    let gradients = &mut sim.gradients;
    gradients.density.resize(nf, V2::zeros());
    gradients.velocity.resize(nf, T2::zeros());
    gradients
        .density
        .par_iter_mut()
        .zip(&mut gradients.velocity[..])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, (g, l))| {
            if !density_gradient_fresh {
                *g = density_gradient::<S>(&shapes, rho, i);
            }
            if !velocity_fresh {
                *l = velocity_gradient::<S>(&shapes, vel, i);
            }
        });
}

/// Shifts the fluid particles after the drift of a step of length `dt` (s), with the
/// gradients of [`shifting_gradients`].
pub(in crate::simulation) fn shift_particles(sim: &mut Simulation, dt: f64) {
    let Some(mut pass) = sim.passes.stabilisers.shifting.take() else {
        return;
    };
    // the free fluid moves; inlet particles (after it, up to n_fluid) are nodes of the
    // concentration but keep their prescribed paths
    let nf = sim.fluid_end();
    let speed = sim.vel[..nf]
        .par_iter()
        .map(|v| v.norm())
        .reduce(|| 0.0, f64::max);
    let scale = pass.of.a * sim.params.h * speed * dt;
    let mut shift = std::mem::take(&mut pass.shifts);
    shift.resize(sim.n_fluid, Shift::default());
    let counts = (pass.run)(sim, &pass.of, scale, &mut pass.rows, &mut shift);
    // the velocity corrections L_i δr_i, less their mass-weighted mean: the shift rearranges
    // the particles within the fluid and must not create momentum
    let (vel_grad, mass) = (&sim.gradients.velocity, &sim.mass[..nf]);
    let [px, py, total] = fixed_sum(nf, |i| {
        let c = carried(&shift[i], &vel_grad[i]) * mass[i];
        [c.x, c.y, mass[i]]
    });
    let mean = V2::new(px, py) / total;
    let before = angular_momentum(sim, nf);
    sim.pos[..nf]
        .par_iter_mut()
        .zip(&mut sim.rho[..nf])
        .zip(&mut sim.vel[..nf])
        .zip(&shift[..nf])
        .zip(sim.gradients.density.par_iter().zip(vel_grad))
        .with_min_len(ROW_BLOCK)
        .for_each(|((((x, rho), v), s), (g, l))| {
            *x += s.displacement;
            if !s.at_surface {
                *rho += g.dot(&s.displacement);
            }

            *v += carried(s, l) - mean;
        });
    // nor angular momentum: the change the moves and corrections made, ΔL, is taken off by
    // the rigid rotation ω ẑ × (x − x̄) with ω = ΔL / Σ M |x − x̄|², which leaves the linear
    // momentum as it is; not on a periodic axis, where angular momentum is no invariant of
    // the flow and a rigid rotation is not periodic (the positions are wrapped after it)
    let periodic = sim.params.periodic;
    if periodic.any() {
        super::leapfrog::wrap_positions(sim);
    } else {
        take_off_rotation(sim, nf, before, total);
    }
    // the splash tension release (a safeguard): an isolated particle carries no tension
    let (rho0, release) = (
        sim.params.material.rho0,
        sim.params.safeguards.splash_tension_release,
    );
    sim.counts.splash_releases += sim.rho[..nf]
        .par_iter_mut()
        .zip(&shift[..nf])
        .with_min_len(ROW_BLOCK)
        .map(|(rho, s)| {
            let (new, raised) = splash_density(*rho, rho0, release && s.isolated);
            *rho = new;
            u64::from(raised)
        })
        .sum::<u64>();
    pass.shifts = shift;
    sim.passes.stabilisers.shifting = Some(pass);
    sim.counts.shift_surface += counts.surface;
    sim.counts.shift_isolated += counts.isolated;
    sim.counts.shift_capped += counts.capped;
}

/// Σ M_i x_i × v_i of the first `nf` fluid particles.
fn angular_momentum(sim: &Simulation, nf: usize) -> f64 {
    let (pos, vel, mass) = (&sim.pos, &sim.vel, &sim.mass);
    fixed_sum(nf, |i| [mass[i] * pos[i].perp(&vel[i])])[0]
}

/// Takes the change of angular momentum since `before` off the first `nf` fluid particles by a
/// rigid rotation about their centre of mass (`total` their mass).
fn take_off_rotation(sim: &mut Simulation, nf: usize, before: f64, total: f64) {
    let (pos, mass) = (&sim.pos, &sim.mass[..nf]);
    let [mx, my] = fixed_sum(nf, |i| [mass[i] * pos[i].x, mass[i] * pos[i].y]);
    let centre = V2::new(mx, my) / total;
    let [inertia] = fixed_sum(nf, |i| [mass[i] * (pos[i] - centre).norm_squared()]);
    let omega = (angular_momentum(sim, nf) - before) / inertia;
    if omega != 0.0 && inertia > 0.0 {
        sim.vel[..nf]
            .par_iter_mut()
            .zip(&sim.pos[..nf])
            .with_min_len(ROW_BLOCK)
            .for_each(|(v, x)| {
                let r = x - centre;
                *v -= V2::new(-r.y, r.x) * omega;
            });
    }
}

/// The Taylor correction L_i δr_i of a particle's velocity, none at a free surface.
#[inline]
fn carried(s: &Shift, l: &T2) -> V2 {
    if s.at_surface {
        V2::zeros()
    } else {
        l * s.displacement
    }
}

/// The shift of kernel K over the positions after the drift and this step's volumes.
fn shifting<K: Kernel>(
    sim: &Simulation,
    of: &Shifting,
    scale: f64,
    rows: &mut Vec<ShiftRow>,
    shift: &mut [Shift],
) -> ShiftCounts {
    let nodes = ShiftNodes {
        positions: &sim.pos,
        volumes: &sim.vol,
        neighbours: &sim.nbrs,
        n_fluid: sim.n_fluid,
        periodic: sim.params.periodic,
    };
    shift_displacements::<K>(
        &nodes,
        sim.params.h,
        sim.params.dx,
        scale,
        of.region,
        rows,
        shift,
    )
}
