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
use super::hourglass_adjoint::add_hourglass_adjoint;
use super::shifting::ShiftingPass;
use super::velocity_gradient::{density_gradient, velocity_gradient};
use crate::kernel::Kernel;
use crate::method::{ArtificialViscosity, BulkViscosity, DensityDiffusion, Hourglass, Stabilisers};
use crate::par::{fixed_sum, ROW_BLOCK};
use crate::physics::{
    add_artificial_viscosity, add_density_diffusion, add_hourglass_control,
    add_hourglass_control_and_density_diffusion, add_hydrostatic_density_diffusion,
    bulk_viscous_pressure, hydrostatic_potential, Bracket, DensityDiffusionForm, DiffusionNodes,
    DiffusionPairs, GradientBracket, HourglassForm, HourglassNodes, HourglassScratch,
    HydrostaticBracket, HydrostaticDiffusionNodes, PairNodes,
};
use crate::simulation::memory::vec_bytes;
use crate::simulation::shapes::{self, PairShape, ShapeMode};
use crate::simulation::{Simulation, T2, V2};
use crate::KernelKind;
use rayon::prelude::*;

/// The stabilisers' passes of a run, each chosen once from [`Stabilisers`] (`None` when off)
/// with its kernel's function, its coefficients and its own scratch arrays.
#[derive(Clone, Default)]
pub(in crate::simulation) struct StabiliserPasses {
    pub artificial_viscosity: Option<ArtificialViscosityPass>,
    pub bulk_viscosity: Option<BulkViscosityPass>,
    pub hourglass: Option<HourglassPass>,
    pub density_diffusion: Option<DensityDiffusionPass>,
    pub shifting: Option<ShiftingPass>,
}

/// The nodal gradients the stabilisers read, scratch that they share: L_i (the hourglass
/// control's, of v^{k−½} before the kick; the shift's, of v^{k+½} after it) and ∇ρ_i (the
/// density diffusion's gradient form and the shift, taken once when both run).
#[derive(Clone, Default)]
pub(in crate::simulation) struct NodalGradients {
    pub velocity: Vec<T2>,
    pub density: Vec<V2>,
}

impl NodalGradients {
    pub fn heap_bytes(&self) -> usize {
        vec_bytes(&self.velocity) + vec_bytes(&self.density)
    }
}

/// Monaghan's artificial viscosity of one kernel.
#[derive(Clone, Copy)]
pub(in crate::simulation) struct ArtificialViscosityPass {
    pub of: ArtificialViscosity,
    run: fn(&Simulation, &ArtificialViscosity, &mut [V2]),
}

/// The linear bulk viscosity of one shape mode, with or without viscous stresses.
#[derive(Clone, Copy)]
pub(in crate::simulation) struct BulkViscosityPass {
    pub of: BulkViscosity,
    run: fn(&mut Simulation, &BulkViscosity),
}

/// The hourglass control of one kernel, with the sound speeds c(ρ_i) it reads. When the
/// density diffusion runs too, its pair sums are taken in the hourglass control's pair loop
/// (`with_diffusion`, chosen once for the kernel and the form), which reads the same pairs at
/// the same positions.
#[derive(Clone)]
pub(in crate::simulation) struct HourglassPass {
    pub of: Hourglass,
    run: fn(&Simulation, &HourglassPass, &mut HourglassScratch, &mut [V2]),
    with_diffusion: Option<FusedRun>,
    sound_speeds: Vec<f64>,
    scratch: HourglassScratch,
}

/// The hourglass control with the density diffusion's pair sums into the rates.
type FusedRun = fn(
    &Simulation,
    &HourglassPass,
    &DensityDiffusionPass,
    &mut HourglassScratch,
    (&mut [V2], &mut [f64]),
);

/// The density diffusion of one kernel and form, with the nodal [Φ, w] its hydrostatic form
/// reads ([`crate::physics::hydrostatic_potential`]), and, when the hourglass control sums its
/// pairs (`fused`), the rates that pass leaves for it to add after the continuity pass.
#[derive(Clone)]
pub(in crate::simulation) struct DensityDiffusionPass {
    pub of: DensityDiffusion,
    run: fn(&Simulation, &DensityDiffusionPass, &mut [f64]),
    fused: bool,
    potentials: Vec<[f64; 2]>,
    rates: Vec<f64>,
}

impl StabiliserPasses {
    /// The passes of `s` for `kernel`; `estimate` and `viscous` pick the bulk viscosity's shape
    /// mode and stress.
    pub fn select(s: &Stabilisers, kernel: KernelKind, estimate: bool, viscous: bool) -> Self {
        let bulk_run: fn(&mut Simulation, &BulkViscosity) = match (estimate, viscous) {
            (true, false) => bulk_viscosity::<shapes::KernelEstimate, false>,
            (true, true) => bulk_viscosity::<shapes::KernelEstimate, true>,
            (false, false) => bulk_viscosity::<shapes::Stored, false>,
            (false, true) => bulk_viscosity::<shapes::Stored, true>,
        };
        Self {
            artificial_viscosity: s.artificial_viscosity.map(|of| ArtificialViscosityPass {
                of,
                run: crate::with_kernel!(kernel, K => artificial_viscosity::<K>),
            }),
            bulk_viscosity: s
                .bulk_viscosity
                .map(|of| BulkViscosityPass { of, run: bulk_run }),
            hourglass: s.hourglass.map(|of| HourglassPass {
                of,
                run: crate::with_kernel!(kernel, K => hourglass_control::<K>),
                with_diffusion: s.density_diffusion.map(|d| -> FusedRun {
                    match d.form {
                        DensityDiffusionForm::Gradient => crate::with_kernel!(
                            kernel, K => hourglass_and_diffusion::<K, GradientForm>
                        ),
                        DensityDiffusionForm::Hydrostatic => crate::with_kernel!(
                            kernel, K => hourglass_and_diffusion::<K, HydrostaticForm>
                        ),
                    }
                }),
                sound_speeds: Vec::new(),
                scratch: HourglassScratch::default(),
            }),
            density_diffusion: s.density_diffusion.map(|of| DensityDiffusionPass {
                of,
                run: match of.form {
                    DensityDiffusionForm::Gradient => {
                        crate::with_kernel!(kernel, K => density_diffusion::<K>)
                    }
                    DensityDiffusionForm::Hydrostatic => {
                        crate::with_kernel!(kernel, K => hydrostatic_density_diffusion::<K>)
                    }
                },
                fused: s.hourglass.is_some(),
                potentials: Vec::new(),
                rates: Vec::new(),
            }),
            shifting: s.shifting.map(|of| ShiftingPass::new(of, kernel)),
        }
    }

    /// The heap bytes of the passes' own arrays.
    pub fn heap_bytes(&self) -> usize {
        self.hourglass
            .as_ref()
            .map_or(0, |p| vec_bytes(&p.sound_speeds) + p.scratch.heap_bytes())
            + self
                .density_diffusion
                .as_ref()
                .map_or(0, |p| vec_bytes(&p.potentials) + vec_bytes(&p.rates))
            + self.shifting.as_ref().map_or(0, |p| p.heap_bytes())
    }

    /// The density diffusion runs its gradient form (and so takes ∇ρ^k this step).
    pub fn diffuses_gradient(&self) -> bool {
        self.density_diffusion
            .as_ref()
            .is_some_and(|p| p.of.form == DensityDiffusionForm::Gradient)
    }
}

/// Adds the artificial viscosity to the accelerations, when the scene asks for it.
pub(in crate::simulation) fn apply_artificial_viscosity(sim: &mut Simulation) {
    if let Some(pass) = sim.passes.stabilisers.artificial_viscosity {
        with_acceleration_term(sim, AccelerationTerm::ArtificialViscosity, |sim, acc| {
            (pass.run)(sim, &pass.of, acc)
        });
    }
}

/// Adds the linear bulk viscosity to the fluid nodes' pressures or stresses, when the scene
/// asks for it.
pub(in crate::simulation) fn apply_bulk_viscosity(sim: &mut Simulation) {
    if let Some(pass) = sim.passes.stabilisers.bulk_viscosity {
        (pass.run)(sim, &pass.of);
    }
}

/// p_b = −b ρ c h ∇·v ([`bulk_viscous_pressure`]) at every fluid node, ∇·v from this step's
/// shape functions at the velocities the stress reads (v* when viscous, v^{k−½} otherwise),
/// added to the pressure the forces read (inviscid) or to the stress (viscous: σ − p_b I).
/// Its dissipation Σ_k V_k ζ_k (∇·v_k)², ζ = b ρ c h, joins the budget's viscous rate.
fn bulk_viscosity<S: ShapeMode, const VISCOUS: bool>(sim: &mut Simulation, of: &BulkViscosity) {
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
        bulk_viscous_pressure(of.b, p.h, rho[k], c, div)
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
///
/// With the density diffusion on, its nodal quantities (∇ρ^k or [Φ, w]) are taken first and
/// its pair sums in the same pair loop, into the rates [`apply_density_diffusion`] adds.
pub(in crate::simulation) fn apply_hourglass_control<S: ShapeMode>(sim: &mut Simulation) {
    let Some(mut pass) = sim.passes.stabilisers.hourglass.take() else {
        return;
    };
    let mut diffusion = sim.passes.stabilisers.density_diffusion.take();
    if let Some(d) = diffusion.as_mut() {
        density_diffusion_nodes::<S>(sim, d);
    }
    let nf = sim.n_fluid;
    let (vel, rho, shapes) = (&sim.vel, &sim.rho, shapes!(sim));
    let material = &sim.params.material;
    let gradients = &mut sim.gradients.velocity;
    gradients.resize(nf, T2::zeros());
    pass.sound_speeds.resize(nf, 0.0);
    gradients
        .par_iter_mut()
        .zip(&mut pass.sound_speeds[..])
        .with_min_len(ROW_BLOCK)
        .enumerate()
        .for_each(|(i, (l, c))| {
            *l = velocity_gradient::<S>(&shapes, vel, i);
            *c = material.sound_speed(rho[i]);
        });
    let mut scratch = std::mem::take(&mut pass.scratch);
    // the adjoint form's part, after the pair force and in the same budget term; one branch
    // per step
    type Adjoint = fn(&Simulation, f64, &[f64], &mut [V2]);
    let adjoint = (pass.of.form == HourglassForm::Adjoint).then(|| -> Adjoint {
        crate::with_kernel!(sim.params.variant.kernel, K => add_hourglass_adjoint::<K, S>)
    });
    let add_adjoint = |sim: &Simulation, pass: &HourglassPass, acc: &mut [V2]| {
        if let Some(add) = adjoint {
            add(sim, pass.of.beta, &pass.sound_speeds, acc);
        }
    };
    match (pass.with_diffusion, diffusion.as_mut()) {
        (Some(run), Some(d)) => {
            let mut rates = std::mem::take(&mut d.rates);
            rates.resize(nf, 0.0);
            with_acceleration_term(sim, AccelerationTerm::Hourglass, |sim, acc| {
                run(sim, &pass, d, &mut scratch, (acc, &mut rates));
                add_adjoint(sim, &pass, acc);
            });
            d.rates = rates;
        }
        _ => with_acceleration_term(sim, AccelerationTerm::Hourglass, |sim, acc| {
            (pass.run)(sim, &pass, &mut scratch, acc);
            add_adjoint(sim, &pass, acc);
        }),
    }
    pass.scratch = scratch;
    sim.passes.stabilisers.hourglass = Some(pass);
    sim.passes.stabilisers.density_diffusion = diffusion;
}

/// The hourglass-control pass of kernel K over the current velocities and gradients.
fn hourglass_control<K: Kernel>(
    sim: &Simulation,
    pass: &HourglassPass,
    scratch: &mut HourglassScratch,
    acc: &mut [V2],
) {
    let nodes = hourglass_nodes(sim, pass);
    add_hourglass_control::<K>(&nodes, (pass.of.beta, sim.params.h), scratch, acc);
}

/// The nodes the hourglass control reads: the current velocities and gradients.
fn hourglass_nodes<'a>(sim: &'a Simulation, pass: &'a HourglassPass) -> HourglassNodes<'a> {
    HourglassNodes {
        positions: &sim.pos,
        velocities: &sim.vel,
        densities: &sim.rho,
        masses: &sim.mass,
        // the free fluid's: inlet particles, whose velocities are prescribed, take no part, as
        // wall nodes do not (a pair force against a prescribed velocity would push the fluid
        // with no reaction)
        gradients: &sim.gradients.velocity[..sim.fluid_end()],
        sound_speeds: &pass.sound_speeds[..sim.fluid_end()],
        neighbours: &sim.nbrs,
        periodic: sim.params.periodic,
    }
}

/// The two density-diffusion forms' pair brackets, of this step's state.
trait Form {
    type Of<'a>: Bracket;
    fn bracket<'a>(sim: &'a Simulation, pass: &'a DensityDiffusionPass) -> Self::Of<'a>;
}

/// Antuono et al.'s gradient form.
struct GradientForm;

impl Form for GradientForm {
    type Of<'a> = GradientBracket<'a>;
    fn bracket<'a>(sim: &'a Simulation, _: &'a DensityDiffusionPass) -> GradientBracket<'a> {
        GradientBracket {
            densities: &sim.rho,
            gradients: &sim.gradients.density,
        }
    }
}

/// The hydrostatic form.
struct HydrostaticForm;

impl Form for HydrostaticForm {
    type Of<'a> = HydrostaticBracket<'a>;
    fn bracket<'a>(_: &'a Simulation, pass: &'a DensityDiffusionPass) -> HydrostaticBracket<'a> {
        HydrostaticBracket {
            potentials: &pass.potentials,
        }
    }
}

/// The hourglass control of kernel K with the density diffusion of form F in its pair loop.
fn hourglass_and_diffusion<K: Kernel, F: Form>(
    sim: &Simulation,
    pass: &HourglassPass,
    diffusion: &DensityDiffusionPass,
    scratch: &mut HourglassScratch,
    out: (&mut [V2], &mut [f64]),
) {
    let p = &sim.params;
    let pairs = DiffusionPairs {
        positions: &sim.pos,
        volumes: &sim.vol,
        neighbours: &sim.nbrs,
        periodic: p.periodic,
        fluid: sim.n_fluid,
        scale: diffusion.of.delta * p.h * p.material.c0(),
        bracket: F::bracket(sim, diffusion),
    };
    add_hourglass_control_and_density_diffusion::<K, _>(
        &hourglass_nodes(sim, pass),
        (pass.of.beta, p.h),
        &pairs,
        scratch,
        out,
    );
}

/// Adds the density diffusion to the continuity rates, when the scene asks for it, with what
/// its form reads at the nodes: ∇ρ from this step's shape functions (exact for a linear ρ
/// under MLS), or Φ and w of the current densities and positions.
///
/// When the hourglass control runs, it has summed the pairs already, before the kick (the
/// term reads ρ^k and x^k, which the kick leaves alone): its rates are added here.
pub(in crate::simulation) fn apply_density_diffusion<S: ShapeMode>(sim: &mut Simulation) {
    let Some(mut pass) = sim.passes.stabilisers.density_diffusion.take() else {
        return;
    };
    if pass.fused {
        with_density_term(sim, |_, drho| {
            for (d, r) in drho.iter_mut().zip(&pass.rates) {
                *d += r;
            }
        });
    } else {
        density_diffusion_nodes::<S>(sim, &mut pass);
        with_density_term(sim, |sim, drho| (pass.run)(sim, &pass, drho));
    }
    sim.passes.stabilisers.density_diffusion = Some(pass);
}

/// What the density diffusion's form reads at the nodes, of this step's ρ^k and x^k: ∇ρ from
/// this step's shape functions (exact for a linear ρ under MLS), or Φ and w.
fn density_diffusion_nodes<S: ShapeMode>(sim: &mut Simulation, pass: &mut DensityDiffusionPass) {
    let nf = sim.n_fluid;
    match pass.of.form {
        DensityDiffusionForm::Gradient => {
            let (rho, shapes) = (&sim.rho, shapes!(sim));
            let gradients = &mut sim.gradients.density;
            gradients.resize(nf, V2::zeros());
            gradients
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, g)| *g = density_gradient::<S>(&shapes, rho, i));
        }
        DensityDiffusionForm::Hydrostatic => {
            let (pos, rho, p) = (&sim.pos, &sim.rho, &sim.params);
            // no hydrostatic pressure can balance a body force along a periodic axis, and −g·x
            // would jump at its seam
            let g = p.periodic.open_part(p.gravity);
            pass.potentials.resize(nf, [0.0; 2]);
            pass.potentials
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, phi)| {
                    *phi = hydrostatic_potential(&p.material, g, pos[i], rho[i]);
                });
        }
    }
}

/// The artificial-viscosity pass of kernel K over the current state (v^{k−½} for fluid, the
/// wall values for wall nodes).
fn artificial_viscosity<K: Kernel>(sim: &Simulation, of: &ArtificialViscosity, acc: &mut [V2]) {
    let nodes = PairNodes {
        positions: &sim.pos,
        velocities: &sim.vel,
        densities: &sim.rho,
        masses: &sim.mass,
        neighbours: &sim.nbrs,
        periodic: sim.params.periodic,
    };
    let p = &sim.params;
    add_artificial_viscosity::<K>(&nodes, &p.material, of.alpha, p.h, acc);
}

/// The δ-SPH density-diffusion pass of kernel K over the current state and the nodal density
/// gradients of this step.
fn density_diffusion<K: Kernel>(sim: &Simulation, pass: &DensityDiffusionPass, drho: &mut [f64]) {
    let nodes = DiffusionNodes {
        positions: &sim.pos,
        densities: &sim.rho,
        volumes: &sim.vol,
        gradients: &sim.gradients.density,
        neighbours: &sim.nbrs,
        periodic: sim.params.periodic,
    };
    let p = &sim.params;
    add_density_diffusion::<K>(&nodes, pass.of.delta, p.h, p.material.c0(), drho);
}

/// The hydrostatic density-diffusion pass of kernel K over the current state and the nodal
/// [Φ, w] of this step.
fn hydrostatic_density_diffusion<K: Kernel>(
    sim: &Simulation,
    pass: &DensityDiffusionPass,
    drho: &mut [f64],
) {
    let nodes = HydrostaticDiffusionNodes {
        positions: &sim.pos,
        volumes: &sim.vol,
        potentials: &pass.potentials,
        neighbours: &sim.nbrs,
        periodic: sim.params.periodic,
    };
    let p = &sim.params;
    add_hydrostatic_density_diffusion::<K>(&nodes, pass.of.delta, p.h, p.material.c0(), drho);
}
