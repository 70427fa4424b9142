//! One step of the scheme as the list of its passes (the data flow of DESIGN.md; each pass is
//! in [`super::passes`], the safeguards in [`super::safeguards`]).

use super::pass_times::{Lap, Pass};
use super::passes::energy_budget;
use super::passes::inlet_particles::{advance_inlets, hold_inlet_particles};
use super::passes::internal_force::accelerations;
use super::passes::leapfrog::{advance_clock, drift_densities_and_positions, kick_velocities};
use super::passes::mass_treatment::mass_treatment;
use super::passes::neighbours::refresh_neighbours;
use super::passes::shape_functions::{shape_functions, volumes_and_weights};
use super::passes::shifting::{shift_particles, shifting_gradients};
use super::passes::stabilisers::{
    apply_artificial_viscosity, apply_bulk_viscosity, apply_density_diffusion,
    apply_hourglass_control,
};
use super::passes::state_checks::check_state;
use super::passes::stress::{predicted_velocities, pressures, viscous_stress};
use super::passes::symmetric_sph::{symmetric_accelerations, symmetric_continuity};
use super::passes::time_step::next_time_step;
use super::passes::velocity_gradient::{
    continuity_and_interpolated_velocity, continuity_and_velocity_gradient,
};
use super::passes::wall_penetrations::count_penetrations;
use super::passes::wall_state::Velocities;
use super::safeguards::wall_clearance;
use super::shapes::ShapeMode;
use super::{Simulation, StepError, WallModel};

/// The momentum and continuity equations of a run, a type per form (chosen once, in
/// [`super::select`]).
pub(super) trait Form: 'static {
    /// The energy budget counts the walls' work for this form, and the body force's nodal
    /// quadrature, which only the Galerkin form has ([`energy_budget`]).
    const WALL_WORK_COUNTED: bool;
    /// With the shift on, [`Form::continuity`] also takes the velocity gradient of v^{k+½}
    /// that the shift's Taylor correction reads (in the same sweep over each row).
    const VELOCITY_GRADIENT_IN_CONTINUITY: bool;
    /// a_i at every fluid node from the stresses and the body force; `radius` is the support
    /// radius.
    fn accelerations<B: WallModel, S: ShapeMode, const VISCOUS: bool, const GRAVITY: bool>(
        sim: &mut Simulation,
        radius: f64,
    );
    /// The continuity rate D_i and the velocity v̂_i the drift moves particles with.
    fn continuity<S: ShapeMode>(sim: &mut Simulation);
}

/// The paper's Galerkin forms: eq. 32–33 and eq. 29, 36.
pub(super) struct Galerkin;

/// Classic SPH's symmetric pair forms ([`super::passes::symmetric_sph`]).
pub(super) struct SymmetricSph;

impl Form for Galerkin {
    const WALL_WORK_COUNTED: bool = true;
    const VELOCITY_GRADIENT_IN_CONTINUITY: bool = true;
    #[inline(always)]
    fn accelerations<B: WallModel, S: ShapeMode, const VISCOUS: bool, const GRAVITY: bool>(
        sim: &mut Simulation,
        radius: f64,
    ) {
        accelerations::<B, S, VISCOUS, GRAVITY>(sim, radius);
    }
    #[inline(always)]
    fn continuity<S: ShapeMode>(sim: &mut Simulation) {
        if sim.passes.stabilisers.shifting.is_some() {
            continuity_and_velocity_gradient::<S>(sim);
        } else {
            continuity_and_interpolated_velocity::<S>(sim);
        }
    }
}

impl Form for SymmetricSph {
    const WALL_WORK_COUNTED: bool = false;
    const VELOCITY_GRADIENT_IN_CONTINUITY: bool = false;
    #[inline(always)]
    fn accelerations<B: WallModel, S: ShapeMode, const VISCOUS: bool, const GRAVITY: bool>(
        sim: &mut Simulation,
        _radius: f64,
    ) {
        symmetric_accelerations::<S, VISCOUS, GRAVITY>(sim);
    }
    #[inline(always)]
    fn continuity<S: ShapeMode>(sim: &mut Simulation) {
        symmetric_continuity::<S>(sim);
    }
}

/// Advances `sim` by one step: positions x^k, densities ρ^k, velocities v^{k−½} and
/// accelerations a^{k−1} to x^{k+1}, ρ^{k+1}, v^{k+½}, a^k. `B` is the wall model, `S` where the
/// passes read shape functions from, `F` the form of the equations; `VISCOUS` (μ > 0) and `GRAVITY` (g ≠ 0) are fixed per run.
pub(super) fn step<
    B: WallModel,
    S: ShapeMode,
    F: Form,
    const VISCOUS: bool,
    const GRAVITY: bool,
>(
    sim: &mut Simulation,
) -> Result<(), StepError> {
    let radius = sim.passes.support * sim.params.h;
    let mut lap = Lap::start();
    refresh_neighbours(sim, radius, S::STORED);
    lap.lap(&mut sim.pass_times, Pass::Neighbours);
    (sim.passes.wall_state)(sim);
    lap.lap(&mut sim.pass_times, Pass::WallState);
    volumes_and_weights::<B>(sim);
    shape_functions::<S>(sim)?; // eq. 1–10
    lap.lap(&mut sim.pass_times, Pass::ShapeFunctions);
    if VISCOUS {
        predicted_velocities(sim);
        (sim.passes.wall_velocities)(sim, Velocities::Predicted);
        viscous_stress::<B, S>(sim); // eq. 14–16
        energy_budget::record_viscous_rate(sim);
    } else {
        pressures::<B>(sim); // eq. 16
    }
    apply_bulk_viscosity(sim); // not in the paper
    lap.lap(&mut sim.pass_times, Pass::Stress);
    F::accelerations::<B, S, VISCOUS, GRAVITY>(sim, radius); // eq. 32–33
    lap.lap(&mut sim.pass_times, Pass::Forces);
    mass_treatment(sim)?; // eq. 30–31
    lap.lap(&mut sim.pass_times, Pass::MassTreatment);
    apply_artificial_viscosity(sim); // not in the paper
    lap.lap(&mut sim.pass_times, Pass::ArtificialViscosity);
    apply_hourglass_control::<S>(sim); // not in the paper
    lap.lap(&mut sim.pass_times, Pass::Hourglass);
    hold_inlet_particles(sim);
    lap.lap(&mut sim.pass_times, Pass::Inlets);
    let dt = next_time_step::<VISCOUS>(sim)?; // eq. 37–38
    kick_velocities(sim, dt); // eq. 34
    book_kick::<B, S, F, VISCOUS, GRAVITY>(sim, dt);
    lap.lap(&mut sim.pass_times, Pass::TimeStepAndKick);
    // with `method.wall_velocities = "after_kick"` (the default), the wall nodes' velocities
    // from v^{k+½}, for the continuity rate and eq. 36 (a no-op with "step_start")
    (sim.passes.wall_velocities)(sim, Velocities::Current);
    lap.lap(&mut sim.pass_times, Pass::WallState);
    F::continuity::<S>(sim); // eq. 29, 36
    lap.lap(&mut sim.pass_times, Pass::Continuity);
    apply_density_diffusion::<S>(sim); // not in the paper
    lap.lap(&mut sim.pass_times, Pass::DensityDiffusion);
    shifting_gradients::<S>(sim, F::VELOCITY_GRADIENT_IN_CONTINUITY); // not in the paper
    lap.lap(&mut sim.pass_times, Pass::ShiftGradients);
    energy_budget::record_density_term(sim, dt);
    if F::WALL_WORK_COUNTED {
        energy_budget::record_wall_continuity_work::<B, S>(sim, dt);
    }
    energy_budget::record_drift_gravity_work(sim, dt);
    drift_densities_and_positions(sim, dt); // eq. 35–36
    energy_budget::before_shift(sim);
    lap.lap(&mut sim.pass_times, Pass::Drift);
    shift_particles(sim, dt); // not in the paper
    energy_budget::after_shift(sim);
    lap.lap(&mut sim.pass_times, Pass::Shift);
    advance_inlets(sim, dt); // not in the paper's text
    lap.lap(&mut sim.pass_times, Pass::Inlets);
    if B::QUADRATURE || B::BOUNDARY_TERM {
        count_penetrations(sim, radius); // before any correction
        wall_clearance(sim, radius); // a safeguard
    }
    lap.lap(&mut sim.pass_times, Pass::WallChecks);
    advance_clock(sim, dt);
    let checked = check_state(sim);
    lap.lap(&mut sim.pass_times, Pass::StateChecks);
    checked
}

/// The energy budget's terms of the kick: the forces' work, and the walls' and the body
/// force's where the form counts them ([`energy_budget`]).
#[inline(always)]
fn book_kick<B: WallModel, S: ShapeMode, F: Form, const VISCOUS: bool, const GRAVITY: bool>(
    sim: &mut Simulation,
    dt: f64,
) {
    energy_budget::record_kick(sim, dt);
    if F::WALL_WORK_COUNTED {
        energy_budget::record_wall_force_work::<B, S, VISCOUS, GRAVITY>(sim, dt);
        energy_budget::record_body_force_work::<B, S, VISCOUS, GRAVITY>(sim, dt);
    } else {
        energy_budget::wall_work_not_counted::<B>(sim);
    }
}
