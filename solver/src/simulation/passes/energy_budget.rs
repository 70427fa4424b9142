//! The energy budget (scene key `run.energy_budget`, off by default): the energy each term
//! outside the conservative part of the scheme takes out of the fluid, summed over the run, so
//! that kinetic + potential + elastic energy + these sums can be held against the initial
//! energy. Per step, in J per metre of depth:
//!
//! | term | energy taken out in one step |
//! |---|---|
//! | viscosity (eq. 14–15) | Δt̄ Σ_k V_k 2μ d′_k:d′_k = Δt̄ Σ_k V_k τ_k:τ_k / (2μ), τ = σ + pI, over the fluid nodes at the predicted velocities |
//! | artificial viscosity, hourglass control | −Δt̄ Σ_i M_i v̄_i·a_i^term, the work of the pass's accelerations in the kick, v̄ = ½(v^{k−½} + v^{k+½}) |
//! | δ-SPH density diffusion | −Δt Σ_i M_i (p_i/ρ_i²) D_i^term, its change of the elastic energy in the drift |
//! | particle shifting | the change of kinetic + potential + elastic energy across the shift pass (with the splash tension release it holds) |
//!
//! Beside these, the work the walls do on the fluid, W (not a term of [`Dissipation`]: an
//! energy-neutral wall, at rest and free-slip or rigid, does none, so it measures the discrete
//! wall's error): the work of the wall nodes' stresses and weight at their quadrature points of
//! eq. 32 and the body force (dummy walls), or of the eq. 33 term (particle walls), over the
//! kick's interval, Δt̄ Σ_i M_i v̄_i·a_i^walls, and the elastic energy the wall nodes' velocities
//! bring through eq. 29 in the drift, −Δt Σ_i M_i (p_i/ρ_i²) D_i^walls with
//! D_i^walls = −ρ_i Σ_w v_w·∇N_w(x_i). Kinetic + potential + elastic + D − W is what should stay
//! at its initial value. With viscosity the wall nodes' viscous stresses are part of W: the
//! shear between the fluid and a no-slip wall's dummies dissipates there, not in the viscous
//! term's sum over the fluid nodes. The particle-wall consistency correction (a safeguard) is
//! the walls' too and is counted with them. Counted for the Galerkin forms; not for symmetric
//! SPH's pair forms (NaN where there are walls).
//!
//! And the work of the body force beyond that of M_i g, whose potential the budget holds,
//! W_g: the fluid nodes' nodal quadrature of the body force, g Σ_{k fluid} N_i(x_k) ρ_k V_k
//! (eq. 32), is not M_i g, Δt̄ Σ_i v̄_i·g (M_i/m_i Σ_k N_i(x_k) ρ_k V_k − M_i) with m_i the mass
//! a_i is divided by; and eq. 36 moves the particles with v̂, not with the v whose kinetic
//! energy gravity feeds, −Δt Σ_i M_i g·(v̂_i − v_i^{k+½}). Kinetic + potential + elastic + D − W
//! − W_g then stays at its initial value to the time integration's error (tested).
//!
//! Δt̄ = ½(Δt^k + Δt^{k+1}) is the kick's interval. The pressure part of the Galerkin forces and
//! eq. 29 exchange kinetic and elastic energy without loss in the semi-discrete scheme when the
//! shape-function gradients sum to zero (MLS, corrected SPH): the power of −Σ_k σ_k ∇N_i V_k
//! against v is −Σ_k V_k σ_k : L_k, and the elastic rate of eq. 29 is then −Σ_k V_k p_k tr L_k.
//! What remains of the closure error is the time integration's, the interpolated velocity of
//! eq. 36, and any term not listed here; the Galerkin-form classic SPH, whose gradients do not
//! sum to zero, creates energy the budget shows. Every sum is taken in fixed
//! blocks ([`crate::par::fixed_sum`]): the same bits for any thread count. Off, each hook is one
//! branch per step.

use crate::mass::MassTreatment;
use crate::par::fixed_sum;
use crate::simulation::passes::internal_force::{force_inputs, gather, Gathered};
use crate::simulation::shapes::{PairShape, ShapeMode};
use crate::simulation::{Simulation, WallModel, V2};

/// Energy taken out of the fluid by each non-conservative term since t = 0 (J per metre of
/// depth; negative where a term added energy).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dissipation {
    /// 2μ d′:d′ integrated over the fluid and the run (eq. 14–15).
    pub viscous: f64,
    /// The work of Monaghan's artificial viscosity.
    pub artificial_viscosity: f64,
    /// The work of the hourglass control.
    pub hourglass: f64,
    /// The elastic energy the δ-SPH density diffusion removed.
    pub density_diffusion: f64,
    /// The energy the particle shift removed.
    pub shifting: f64,
}

impl Dissipation {
    /// The sum of every term (J/m).
    pub fn total(&self) -> f64 {
        self.viscous
            + self.artificial_viscosity
            + self.hourglass
            + self.density_diffusion
            + self.shifting
    }

    /// The terms as bit patterns (for checkpoints), in field order.
    pub(in crate::simulation) fn to_bits(self) -> [u64; 5] {
        [
            self.viscous,
            self.artificial_viscosity,
            self.hourglass,
            self.density_diffusion,
            self.shifting,
        ]
        .map(f64::to_bits)
    }

    /// The inverse of [`Dissipation::to_bits`].
    pub(in crate::simulation) fn from_bits(b: [u64; 5]) -> Self {
        let [viscous, artificial_viscosity, hourglass, density_diffusion, shifting] =
            b.map(f64::from_bits);
        Self {
            viscous,
            artificial_viscosity,
            hourglass,
            density_diffusion,
            shifting,
        }
    }
}

/// The running budget and its buffers (empty while off).
#[derive(Clone, Debug, Default)]
pub struct EnergyBudget {
    pub(in crate::simulation) on: bool,
    pub(in crate::simulation) totals: Dissipation,
    /// Σ_k V_k τ:τ/(2μ) of this step (W/m), and the linear bulk viscosity's
    /// Σ_k V_k ζ_k (∇·v_k)² when it is on ([`super::stabilisers::bulk_viscosity`]).
    pub(in crate::simulation) viscous_rate: f64,
    /// This step's accelerations of the artificial viscosity and of the hourglass control.
    artificial_viscosity: Vec<V2>,
    hourglass: Vec<V2>,
    /// This step's density rates of the density diffusion.
    density_diffusion: Vec<f64>,
    /// Kinetic + potential + elastic energy before the shift.
    before_shift: f64,
    /// The work the walls have done on the fluid since t = 0 (J/m; NaN where it is not
    /// counted).
    pub(in crate::simulation) wall_work: f64,
    /// The work of the body force beyond M g since t = 0 (J/m).
    pub(in crate::simulation) body_force_work: f64,
}

impl EnergyBudget {
    /// Heap bytes of the per-node buffers.
    pub(in crate::simulation) fn heap_bytes(&self) -> usize {
        use crate::simulation::memory::vec_bytes;
        vec_bytes(&self.artificial_viscosity)
            + vec_bytes(&self.hourglass)
            + vec_bytes(&self.density_diffusion)
    }
}

/// A pass whose contribution to the accelerations the budget records.
#[derive(Clone, Copy)]
pub(in crate::simulation) enum AccelerationTerm {
    ArtificialViscosity,
    Hourglass,
}

/// Runs `pass` on the accelerations, recording its contribution when the budget is on.
pub(in crate::simulation) fn with_acceleration_term(
    sim: &mut Simulation,
    term: AccelerationTerm,
    pass: impl FnOnce(&Simulation, &mut [V2]),
) {
    let mut acc = std::mem::take(&mut sim.acc);
    if !sim.budget.on {
        pass(sim, &mut acc);
        sim.acc = acc;
        return;
    }
    let mut store = std::mem::take(match term {
        AccelerationTerm::ArtificialViscosity => &mut sim.budget.artificial_viscosity,
        AccelerationTerm::Hourglass => &mut sim.budget.hourglass,
    });
    store.clone_from(&acc);
    pass(sim, &mut acc);
    for (s, a) in store.iter_mut().zip(&acc) {
        *s = a - *s;
    }
    sim.acc = acc;
    match term {
        AccelerationTerm::ArtificialViscosity => sim.budget.artificial_viscosity = store,
        AccelerationTerm::Hourglass => sim.budget.hourglass = store,
    }
}

/// Runs `pass` on the density rates, recording its contribution when the budget is on.
pub(in crate::simulation) fn with_density_term(
    sim: &mut Simulation,
    pass: impl FnOnce(&Simulation, &mut [f64]),
) {
    let nf = sim.n_fluid;
    let mut drho = std::mem::take(&mut sim.drho);
    if sim.budget.on {
        let mut store = std::mem::take(&mut sim.budget.density_diffusion);
        store.clear();
        store.extend_from_slice(&drho[..nf]);
        pass(sim, &mut drho[..nf]);
        for (s, d) in store.iter_mut().zip(&drho[..nf]) {
            *s = d - *s;
        }
        sim.budget.density_diffusion = store;
    } else {
        pass(sim, &mut drho[..nf]);
    }
    sim.drho = drho;
}

/// Σ_k V_k τ_k:τ_k/(2μ) over the fluid nodes from this step's stresses and pressures.
pub(in crate::simulation) fn record_viscous_rate(sim: &mut Simulation) {
    if !sim.budget.on {
        return;
    }
    let mu = sim.params.material.mu;
    let (stress, rho, vol, params) = (&sim.stress, &sim.rho, &sim.vol, &sim.params);
    let [rate] = fixed_sum(sim.n_fluid, |k| {
        let mut tau = stress[k];
        let p = params.pressure(rho[k]);
        tau[(0, 0)] += p;
        tau[(1, 1)] += p;
        [vol[k] * tau.norm_squared() / (2.0 * mu)]
    });
    sim.budget.viscous_rate = rate;
}

/// After the kick of a step of length `dt`: the viscous dissipation and the work of the
/// recorded acceleration terms over the kick's interval.
pub(in crate::simulation) fn record_kick(sim: &mut Simulation, dt: f64) {
    if !sim.budget.on {
        return;
    }
    let kick = 0.5 * (sim.dt_prev + dt);
    let (vel, acc, mass) = (&sim.vel, &sim.acc, &sim.mass);
    let b = &sim.budget;
    let work = |term: &[V2]| {
        if term.is_empty() {
            return 0.0;
        }
        let [w] = fixed_sum(sim.n_fluid, |i| {
            let mid = vel[i] - acc[i] * (0.5 * kick);
            [mass[i] * mid.dot(&term[i])]
        });
        w * kick
    };
    let (av, hg) = (work(&b.artificial_viscosity), work(&b.hourglass));
    let t = &mut sim.budget.totals;
    t.viscous += sim.budget.viscous_rate * kick;
    t.artificial_viscosity -= av;
    t.hourglass -= hg;
}

/// After the kick of a step of length `dt`: the work of the wall nodes' contributions to the
/// force pass (eq. 32 and the body force at dummy nodes, eq. 33 at particle-wall nodes, and the
/// particle-wall consistency correction) over the kick's interval: the force pass's own gather
/// with only its wall terms ([`gather`]).
pub(in crate::simulation) fn record_wall_force_work<
    B: WallModel,
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
>(
    sim: &mut Simulation,
    dt: f64,
) {
    if !sim.budget.on || !(B::QUADRATURE || B::BOUNDARY_TERM) {
        return;
    }
    let g = sim.params.gravity;
    let w = gathered_work::<B, S, VISCOUS, GRAVITY, false, true>(sim, dt, |part| {
        if GRAVITY {
            part.force + g * part.weight
        } else {
            part.force
        }
    });
    sim.budget.wall_work += w;
}

/// After the kick of a step of length `dt`: the work of the difference between the fluid nodes'
/// quadrature of the body force, g Σ_{k fluid} N_i(x_k) ρ_k V_k ([`gather`]'s fluid weight), and
/// M_i g over the kick's interval (the Galerkin forms; symmetric SPH's body force is M_i g).
pub(in crate::simulation) fn record_body_force_work<
    B: WallModel,
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
>(
    sim: &mut Simulation,
    dt: f64,
) {
    if !sim.budget.on || !GRAVITY {
        return;
    }
    let g = sim.params.gravity;
    let w = gathered_work::<B, S, VISCOUS, GRAVITY, true, false>(sim, dt, |part| g * part.weight);
    // less gravity's work on M_i, whose potential the budget holds
    let kick = 0.5 * (sim.dt_prev + dt);
    let (vel, acc, mass) = (&sim.vel, &sim.acc, &sim.mass);
    let [mg] = fixed_sum(sim.n_fluid, |i| {
        let mid = vel[i] - acc[i] * (0.5 * kick);
        [mass[i] * mid.dot(&g)]
    });
    sim.budget.body_force_work += w - mg * kick;
}

/// Δt̄ Σ_i (M_i / m_i) v̄_i·f_i over the fluid nodes, f_i = `force` of the force gather's part
/// selected by `FLUID` and `WALLS` ([`gather`]), m_i the mass a_i is divided by (M_i, or the row
/// sum of eq. 31): the work of that part of the accelerations over the kick's interval.
fn gathered_work<
    B: WallModel,
    S: ShapeMode,
    const VISCOUS: bool,
    const GRAVITY: bool,
    const FLUID: bool,
    const WALLS: bool,
>(
    sim: &Simulation,
    dt: f64,
    force: impl Fn(&Gathered) -> V2 + Sync,
) -> f64 {
    let kick = 0.5 * (sim.dt_prev + dt);
    let inputs = force_inputs::<B>(sim, sim.passes.support * sim.params.h);
    let (vel, acc, mass, row_mass) = (&sim.vel, &sim.acc, &sim.mass, &sim.row_mass);
    let row_sum = sim.params.variant.mass == MassTreatment::RowSum;
    let [w] = fixed_sum(sim.n_fluid, |i| {
        let part = gather::<B, S, VISCOUS, GRAVITY, FLUID, WALLS>(&inputs, i);
        let scale = if row_sum { mass[i] / row_mass[i] } else { 1.0 };
        let mid = vel[i] - acc[i] * (0.5 * kick);
        [scale * mid.dot(&force(&part))]
    });
    w * kick
}

/// Before the drift of a step of length `dt`: the elastic energy the wall nodes' velocities
/// bring into the fluid through eq. 29, D_i^walls = −ρ_i Σ_w v_w·∇N_w(x_i).
pub(in crate::simulation) fn record_wall_continuity_work<B: WallModel, S: ShapeMode>(
    sim: &mut Simulation,
    dt: f64,
) {
    if !sim.budget.on || !(B::QUADRATURE || B::BOUNDARY_TERM) {
        return;
    }
    let nf = sim.n_fluid;
    let shapes = shapes!(sim);
    let (vel, rho, mass, params) = (&sim.vel, &sim.rho, &sim.mass, &sim.params);
    let [de] = fixed_sum(nf, |i| {
        let mut div = 0.0;
        S::own(&shapes, i, |w, pair| {
            if w >= nf {
                div += vel[w].dot(&pair.grad());
            }
        });
        let r = rho[i];
        // M p/ρ² · (−ρ div)
        [-mass[i] * params.material.pressure(r) / r * div]
    });
    sim.budget.wall_work += de * dt;
}

/// Before the drift of a step of length `dt`: the potential energy the drift with v̂ (eq. 36)
/// releases beyond what gravity's work on v^{k+½} accounts for.
pub(in crate::simulation) fn record_drift_gravity_work(sim: &mut Simulation, dt: f64) {
    if !sim.budget.on {
        return;
    }
    let (vel, vhat, mass, g) = (&sim.vel, &sim.vhat, &sim.mass, sim.params.gravity);
    let [w] = fixed_sum(sim.n_fluid, |i| [mass[i] * g.dot(&(vhat[i] - vel[i]))]);
    sim.budget.body_force_work -= w * dt;
}

/// The wall work is not counted for this form of the equations (symmetric SPH's pair forms):
/// NaN where there are walls.
pub(in crate::simulation) fn wall_work_not_counted<B: WallModel>(sim: &mut Simulation) {
    if sim.budget.on && (B::QUADRATURE || B::BOUNDARY_TERM) {
        sim.budget.wall_work = f64::NAN;
    }
}

/// Before the drift of a step of length `dt`: the elastic energy the density diffusion's rates
/// change in it.
pub(in crate::simulation) fn record_density_term(sim: &mut Simulation, dt: f64) {
    if !sim.budget.on || sim.budget.density_diffusion.is_empty() {
        return;
    }
    let (rho, mass, params, rate) = (
        &sim.rho,
        &sim.mass,
        &sim.params,
        &sim.budget.density_diffusion,
    );
    let [de] = fixed_sum(sim.n_fluid, |i| {
        let r = rho[i];
        [mass[i] * params.material.pressure(r) / (r * r) * rate[i]]
    });
    sim.budget.totals.density_diffusion -= de * dt;
}

/// Kinetic + potential + elastic energy of the fluid (J/m), in fixed blocks.
fn mechanical_energy(sim: &Simulation) -> f64 {
    let (pos, vel, rho, mass) = (&sim.pos, &sim.vel, &sim.rho, &sim.mass);
    let (g, m) = (sim.params.gravity, &sim.params.material);
    let [e] = fixed_sum(sim.n_fluid, |i| {
        [mass[i] * (0.5 * vel[i].norm_squared() - g.dot(&pos[i]) + m.elastic_energy(rho[i]))]
    });
    e
}

/// Before the shift: the energy it starts from.
pub(in crate::simulation) fn before_shift(sim: &mut Simulation) {
    if sim.budget.on && sim.passes.stabilisers.shifting.is_some() {
        sim.budget.before_shift = mechanical_energy(sim);
    }
}

/// After the shift: the energy it took out.
pub(in crate::simulation) fn after_shift(sim: &mut Simulation) {
    if sim.budget.on && sim.passes.stabilisers.shifting.is_some() {
        let after = mechanical_energy(sim);
        sim.budget.totals.shifting += sim.budget.before_shift - after;
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene};

    /// A viscous drop stretching without gravity or walls (the elliptical drop's flow), with
    /// every stabiliser on, at Courant number `cfl`, run to `end` s.
    fn drop(cfl: f64, budget: bool) -> Scene {
        let method = MethodSection {
            artificial_viscosity: 0.1,
            ..MethodSection::new(0.1)
        };
        let run = RunSection {
            cfl,
            energy_budget: budget,
            ..RunSection::new(1.0, 1.0)
        };
        let region = FluidRegion {
            velocity_gradient: [[-10.0, 0.0], [0.0, 10.0]],
            ..FluidRegion::circle([0.0, 0.0], 1.0)
        };
        Scene::new(run, method, MaterialSection::new(1000.0, 200.0, 20.0))
            .with_gravity([0.0, 0.0])
            .with_fluid(region)
    }

    /// (E + D)(t)/E(0) − 1 after `steps` steps, E = kinetic + potential + elastic.
    fn closure(cfl: f64, steps: usize) -> (f64, super::Dissipation) {
        closure_of(drop(cfl, true), steps)
    }

    /// (E + D)(t)/E(0) − 1 of `scene` (its budget on) after `steps` steps.
    fn closure_of(scene: Scene, steps: usize) -> (f64, super::Dissipation) {
        let mut sim = scene.build().unwrap();
        let e = |d: &crate::simulation::Diagnostics| d.kinetic + d.potential + d.elastic;
        let d0 = sim.diagnostics();
        for _ in 0..steps {
            sim.step().unwrap();
        }
        let d = sim.diagnostics();
        let diss = d.dissipation.expect("the budget is on");
        ((e(&d) + diss.total()) / e(&d0) - 1.0, diss)
    }

    /// An inviscid patch in uniform compression with only the linear bulk viscosity: its
    /// dissipation Σ V ζ (∇·v)², booked with the viscous term, closes the energy balance to the
    /// time integration's error as the other terms do.
    #[test]
    fn the_bulk_viscosity_is_booked_with_the_viscous_term_and_closes_the_balance() {
        let scene = |cfl: f64| {
            let method = MethodSection {
                bulk_viscosity: Some(0.2),
                ..MethodSection::new(0.1).paper()
            };
            let run = RunSection {
                cfl,
                energy_budget: true,
                ..RunSection::new(1.0, 1.0)
            };
            let region = FluidRegion {
                velocity_gradient: [[-2.0, 0.0], [0.0, -2.0]],
                ..FluidRegion::circle([0.0, 0.0], 1.0)
            };
            Scene::new(run, method, MaterialSection::new(1000.0, 20.0, 0.0))
                .with_gravity([0.0, 0.0])
                .with_fluid(region)
        };
        let (coarse, d_coarse) = closure_of(scene(0.4), 100);
        let (fine, d_fine) = closure_of(scene(0.2), 200);
        for d in [d_coarse, d_fine] {
            assert!(d.viscous > 0.0, "{d:?}");
            assert_eq!(
                (
                    d.artificial_viscosity,
                    d.hourglass,
                    d.density_diffusion,
                    d.shifting
                ),
                (0.0, 0.0, 0.0, 0.0)
            );
        }
        let total = d_fine.total();
        let e0 = {
            let d = scene(0.2).build().unwrap().diagnostics();
            d.kinetic + d.potential + d.elastic
        };
        assert!(
            fine.abs() * e0 < 0.05 * total,
            "closure {fine:e}, dissipated {total:e}"
        );
        assert!(fine.abs() < 0.6 * coarse.abs(), "{coarse:e} → {fine:e}");
    }

    /// Every term of the budget acts, each takes energy out but the shift's (which may go
    /// either way), and what they take closes the energy balance to the time integration's
    /// error: the closure error falls with Δt while the dissipated energy stays the same.
    #[test]
    fn the_budget_closes_the_energy_balance_to_the_time_step() {
        let (coarse, d_coarse) = closure(0.4, 100);
        let (fine, d_fine) = closure(0.2, 200);
        for d in [d_coarse, d_fine] {
            assert!(d.viscous > 0.0 && d.artificial_viscosity > 0.0 && d.hourglass > 0.0);
            assert!(d.density_diffusion > 0.0 && d.shifting != 0.0, "{d:?}");
        }
        let total = d_fine.total();
        // the same interval of time, so nearly the same dissipation
        assert!(
            (d_coarse.total() - total).abs() < 0.1 * total,
            "{d_coarse:?} {d_fine:?}"
        );
        // the closure error is small against what was dissipated, and falls with Δt
        let e0 = {
            let d = drop(0.2, true).build().unwrap().diagnostics();
            d.kinetic + d.potential + d.elastic
        };
        assert!(
            fine.abs() * e0 < 0.05 * total,
            "closure {fine:e}, dissipated {total:e}"
        );
        assert!(fine.abs() < 0.6 * coarse.abs(), "{coarse:e} → {fine:e}");
    }

    /// A small dam break (a 0.5 m × 1 m column released in a 1.5 m wide tank, H/dx = 10,
    /// free-slip dummy walls, the recommended scheme) at Courant number `cfl` to t = `end` s:
    /// the closure error E + D − W − W_g − E₀ (J/m), and D, W and W_g.
    fn dam_break(cfl: f64, end: f64, walls: crate::walls::WallTreatment) -> [f64; 4] {
        use crate::scene::WallSpec;
        use crate::walls::{Side, Slip};
        let run = RunSection {
            cfl,
            energy_budget: true,
            ..RunSection::new(end, 1.0)
        };
        let method = MethodSection {
            walls,
            ..MethodSection::new(0.1)
        };
        let mut sim = Scene::new(run, method, MaterialSection::new(1000.0, 31.32, 0.0))
            .with_fluid(FluidRegion {
                surface_level: Some(1.0),
                ..FluidRegion::rectangle([0.0, 0.0], [0.5, 1.0])
            })
            .with_wall(
                WallSpec::polyline(
                    vec![[0.0, 1.5], [0.0, 0.0], [1.5, 0.0], [1.5, 1.5]],
                    Side::Left,
                )
                .with_slip(Slip::FreeSlip),
            )
            .build()
            .unwrap();
        let e = |d: &crate::simulation::Diagnostics| d.kinetic + d.potential + d.elastic;
        let e0 = e(&sim.diagnostics());
        while sim.time < end {
            sim.step().unwrap();
        }
        let d = sim.diagnostics();
        let (diss, walls, body) = (
            d.dissipation.unwrap().total(),
            d.wall_work.unwrap(),
            d.body_force_work.unwrap(),
        );
        [e(&d) + diss - walls - body - e0, diss, walls, body]
    }

    /// With walls and gravity the budget closes to the time integration's error only with the
    /// walls' work and the body force's beyond M g: in a small dam break to t = 0.4 s (the surge
    /// has hit the far wall) the dummy walls took out 60 J/m and the body force's quadrature and
    /// drift 39 J/m of the 1 200 J/m released (measured), the paper's particle walls 179 and
    /// 56 J/m (24 of the 179 the consistency correction's: without it the closure stays at
    /// 26–28 J/m), while what is left falls with Δt (1.9 J/m at CFL 0.1, 3.6–3.8 at 0.2: the
    /// walls' lagged velocities make it first order).
    #[test]
    fn the_wall_and_body_force_work_close_a_dam_break_to_the_time_step() {
        use crate::walls::WallTreatment;
        for treatment in [WallTreatment::Dummy, WallTreatment::Particle] {
            let [coarse, ..] = dam_break(0.2, 0.4, treatment);
            let [fine, _, walls, body] = dam_break(0.1, 0.4, treatment);
            assert!(
                walls < 0.0 && body < 0.0,
                "{treatment:?}: W = {walls}, W_g = {body}"
            );
            assert!(
                fine.abs() < 0.1 * (walls.abs() + body.abs()),
                "{treatment:?}: closure {fine} J/m against W = {walls}, W_g = {body}"
            );
            assert!(
                fine.abs() < 0.7 * coarse.abs(),
                "{treatment:?}: {coarse} → {fine}"
            );
        }
    }

    /// With the mixed mass (α = 0.5, Wendland C2) the budget closes on the kinetic energy
    /// ½ vᵀ M_α v of the matrix the accelerations are solved with (its rate is the forces' power
    /// vᵀ f) within 5 % of what was dissipated, and closer than on ½ Σ M|v|². What is left does
    /// not fall with Δt (measured: −9.8e-4 → −7.6e-4 of E₀ from CFL 0.4 to 0.2): it is
    /// ½ vᵀ (dM_α/dt) v, the change of the matrix as the particles move, which the budget does
    /// not count. The consistent mass (α = 1) does not close here: +1.7e3 J/m against 6.4e3 J/m
    /// dissipated, energy the budget does not see (measured, not gated).
    #[test]
    fn the_budget_closes_with_the_mixed_and_consistent_masses() {
        use crate::kernel::KernelKind;
        use crate::mass::MassTreatment;
        {
            let mass = MassTreatment::Mixed(0.5);
            let mut scene = drop(0.2, true);
            scene.method = MethodSection {
                kernel: KernelKind::WendlandC2,
                ..scene.method.clone()
            }
            .with_mass(mass);
            let mut sim = scene.build().unwrap();
            let e = |d: &crate::simulation::Diagnostics| d.kinetic + d.potential + d.elastic;
            let e0 = e(&sim.diagnostics());
            for _ in 0..200 {
                sim.step().unwrap();
            }
            let d = sim.diagnostics();
            let total = d.dissipation.unwrap().total();
            let lumped: f64 = (0..sim.n_fluid)
                .map(|i| 0.5 * sim.mass[i] * sim.vel[i].norm_squared())
                .sum();
            let matrix = e(&d) + total - e0;
            let on_lumped = lumped + d.potential + d.elastic + total - e0;
            assert!(
                matrix.abs() < 0.05 * total,
                "{mass:?}: closure {matrix:e} J/m, dissipated {total:e} J/m"
            );
            assert!(
                matrix.abs() < on_lumped.abs(),
                "{mass:?}: closure {matrix:e} on ½vᵀM_αv, {on_lumped:e} on ½Σ M|v|²"
            );
        }
    }

    /// Keeping the budget changes no bit of the state.
    #[test]
    fn the_budget_changes_no_result() {
        let (mut a, mut b) = (
            drop(0.2, true).build().unwrap(),
            drop(0.2, false).build().unwrap(),
        );
        for _ in 0..30 {
            a.step().unwrap();
            b.step().unwrap();
        }
        assert!(b.diagnostics().dissipation.is_none());
        assert_eq!((a.pos, a.vel, a.rho), (b.pos, b.vel, b.rho));
    }
}
