//! The weakly compressible Galerkin scheme of §3.2, one step at a time.
//!
//! A step ([`step`]) is the list of its passes ([`passes`], one file each, in this order):
//!
//! 1. neighbours, reused while no particle has moved more than half the skin
//!    ([`passes::neighbours`]);
//! 2. wall state: pressure extrapolated from the fluid (Adami et al. 2012) for dummies and
//!    particle walls alike, with the dummies' mirrored velocity or the tangential velocity of
//!    free-slip particle walls ([`passes::wall_state`]); by default (`method.wall_velocities =
//!    "after_kick"`) the velocities are taken again from the predicted velocities (step 4, with
//!    viscosity) and after the kick (step 9), so that each pass mirrors the fluid velocities it
//!    is used with ([`crate::walls::WallVelocities`]);
//! 3. volumes V = M/ρ, body-force weights and shape functions N_j(x_k), ∇N_j(x_k) at every node
//!    (eq. 1–10, [`passes::shape_functions`]); classic SPH with lumped masses stores only the
//!    kernel values of each pair instead ([`shapes`]);
//! 4. pressure p_k (eq. 16) and, when μ > 0, stress σ_k = −p_k I + 2μ d′_k (eq. 14–15) with the
//!    velocity gradient at the predicted velocities ([`passes::stress`]);
//! 5. internal forces f_i = −Σ_k σ_k ∇N_i(x_k) V_k (eq. 32) gathered through the transposed
//!    neighbour index, with the body force and, for particle walls, the boundary term of eq. 33
//!    ([`passes::internal_force`], [`passes::body_and_boundary`]); a_i = f_i / M_i;
//! 6. the row-sum or consistent mass matrix instead of M_i (eq. 30–31,
//!    [`passes::mass_treatment`]);
//! 7. artificial viscosity and hourglass control, when the scene asks for them
//!    ([`passes::stabilisers`]); with both the hourglass control and the density diffusion
//!    on, the diffusion's pair sums (of ρ^k and x^k, which the kick leaves alone) are taken in
//!    the hourglass control's pair loop, the same bits as its own pass (step 11 adds them);
//! 8. Δt^{k+1} = min(CFL·h / max(c_i + |v_i|) (eq. 37–38), C_ν h²/ν, C_a √(h/max|a|))
//!    ([`passes::time_step`]);
//! 9. the kick v^{k+½} = v^{k−½} + ½(Δt^k + Δt^{k+1}) a^k (eq. 34, [`passes::leapfrog`]);
//! 10. the continuity rate D_i = −ρ_i Σ_j (v_j − v_i)·∇N_j(x_i) (eq. 29) and the interpolated
//!     velocity v̂_i = Σ_j v_j N_j(x_i) (eq. 36) ([`passes::velocity_gradient`]);
//! 11. δ-SPH density diffusion, when the scene asks for it ([`passes::stabilisers`]);
//! 12. the drift ρ^{k+1} = ρ^k + Δt^{k+1} D_i, x^{k+1} = x^k + Δt^{k+1} v̂_i (eq. 35–36,
//!     [`passes::leapfrog`]);
//! 13. particle shifting with its free-surface treatment, when the scene asks for it
//!     ([`passes::shifting`]);
//! 14. with inlets, the inlet particles put back on their prescribed paths, those past their
//!     gate made fluid and new ones spawned ([`passes::inlet_particles`], [`crate::inlet`]);
//! 15. with walls, the fluid particles behind a wall line counted, then the wall clearance
//!     constraint (a safeguard, [`safeguards`]);
//! 16. state checks ([`passes::state_checks`]).
//!
//! The safeguards that are not in the paper (Shepard fallback, weightless dry dummies, the wall
//! tension floor, the particle-wall consistency correction, the wall clearance) are listed in
//! one table in [`safeguards`], each with its `[safeguards]` scene key; the stabilisers in
//! [`passes::stabilisers`].
//!
//! Every pass is a parallel loop over particles that writes only its own particle, so results
//! are bitwise identical for any number of threads. The variant (kernel, approximation, walls,
//! viscosity, gravity) is chosen once, in [`Simulation::new`], as a monomorphised step function
//! ([`StepPasses`]).

mod checkpoint;
pub mod conditioning;
pub mod memory;
pub mod pass_times;
pub mod passes;
pub mod safeguards;
pub mod shapes;
pub mod step;

use crate::approx::{ApproxKind, Cloud, ShapeFunctions, WeightingKind};
use crate::inlet::Inlets;
use crate::kernel::KernelKind;
use crate::mass::{CgBuffers, ConsistentSolver, MassTreatment};
use crate::math::{Tensor, Vector};
use crate::neighbours::NeighbourList;
use crate::physics::Material;
use crate::walls::{WallParticles, WallTreatment};
pub use checkpoint::Checkpoint;
use pass_times::PassTimes;
pub use passes::energy_budget::Dissipation;
pub use passes::leapfrog::{drift, kick};
use passes::stabilisers::{NodalGradients, StabiliserPasses};
pub use passes::time_step::stable_time_step;
use passes::wall_state::{
    dummy_velocities, particle_wall_velocities, update_dummies, update_particle_walls, Velocities,
};
pub use safeguards::Safeguards;
use step::{step, Galerkin, SymmetricSph};

type V2 = Vector<2>;
type T2 = Tensor<2>;

/// Safety factor of the viscous limit Δt ≤ C_ν h²/ν.
pub const C_VISCOUS: f64 = 0.125;
/// Safety factor of the acceleration limit Δt ≤ C_a √(h/|a|).
pub const C_ACCEL: f64 = 0.25;
/// Clearance of the wall constraint in units of dx ([`WallParticles::keep_clear`]): fluid
/// particles start dx/2 from a wall, and one that comes closer than dx/4 is put back there.
pub const CLEARANCE: f64 = 0.25;
/// Neighbour-list skin as a fraction of the support radius. A wider skin rebuilds less often
/// but every per-pair pass carries (1 + skin)² times the pairs in the support; in the step bench
/// (100k particles, two threads) 0.08 was 10 % faster than 0.15 with linear MLS and 7 % with
/// classic SPH, and 0.05 slower again (a rebuild costs about one step).
pub const SKIN: f64 = 0.08;

/// The method variant of a run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Variant {
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub walls: WallTreatment,
    #[serde(default)]
    pub mass: MassTreatment,
}

/// Everything a simulation needs besides the particles.
#[derive(Clone, Debug)]
pub struct Params {
    pub material: Material,
    /// Gravity (m/s²).
    pub gravity: V2,
    /// Lattice spacing dx (m).
    pub dx: f64,
    /// Smoothing length h (m).
    pub h: f64,
    /// Courant number C_FL of eq. 37, in (0, 1].
    pub cfl: f64,
    /// A step whose Δt falls below this (s) stops the run.
    pub dt_floor: f64,
    /// Particles outside this box (m) stop the run.
    pub domain: (V2, V2),
    /// The periodic axes: positions wrap into the period, pairs are taken to the nearest image
    /// ([`crate::periodic`]).
    pub periodic: crate::periodic::Periodicity<2>,
    /// The stabilisers the paper does not use, each `None` when off ([`crate::method`]; their
    /// passes in [`passes::stabilisers`] and [`passes::shifting`]).
    pub stabilisers: crate::method::Stabilisers,
    /// When the wall nodes take their velocities from the fluid's.
    pub wall_velocities: crate::walls::WallVelocities,
    /// The fluid acceleration the wall pressure's extrapolation takes.
    pub wall_pressure: crate::walls::WallPressure,
    /// How the fluid velocity is carried to a wall node.
    pub wall_mirror: crate::walls::WallMirror,
    /// The safeguards the paper does not have, each switchable ([`safeguards`]).
    pub safeguards: Safeguards,
    pub variant: Variant,
}

impl Params {
    /// The pressure (Pa) the scheme uses at density ρ (kg/m³): eq. 16, clipped at zero where
    /// the scene asks (`negative_pressure`). Every pass that turns a density into a pressure
    /// goes through here.
    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        self.material
            .pressure(rho)
            .max(self.stabilisers.negative_pressure.floor())
    }
}

/// The initial fluid particles.
#[derive(Clone, Debug, Default)]
pub struct FluidInit {
    pub positions: Vec<V2>,
    pub velocities: Vec<V2>,
    pub densities: Vec<f64>,
    /// Physical masses M_i (kg per unit depth in 2D).
    pub masses: Vec<f64>,
}

/// What went wrong in a step, where, and which scene key to look at.
#[derive(Clone, Debug, PartialEq)]
pub struct StepError {
    pub step: u64,
    pub time: f64,
    /// Index of the offending particle (fluid particles first, then walls), and its position.
    pub particle: Option<(usize, V2)>,
    pub what: String,
    pub hint: &'static str,
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "step {} (t = {:.6e} s): {}",
            self.step, self.time, self.what
        )?;
        if let Some((id, x)) = self.particle {
            write!(f, " at particle {id} ({:.6e}, {:.6e}) m", x.x, x.y)?;
        }
        write!(f, "; check {}", self.hint)
    }
}

impl std::error::Error for StepError {}

/// What the step counted over a run: neighbour rebuilds, solver iterations, and how often each
/// safeguard acted ([`safeguards`]), with the wall penetrations counted before any correction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct Counters {
    pub rebuilds: u64,
    pub cg_iterations: u64,
    /// Free fluid particle-steps (free fluid particles summed over the steps): what the
    /// per-particle counts are fractions of.
    pub particle_steps: u64,
    /// Shape-function rows formed (point × step, 0 where rows are not stored).
    pub rows: u64,
    /// Rows (point × step) that fell back to Shepard functions, of [`Counters::rows`].
    pub fallback_rows: u64,
    /// Fluid particle moves by the wall clearance constraint (particle × step).
    pub wall_corrections: u64,
    /// Fluid particles behind a wall line before any correction (particle × step).
    pub penetrations: u64,
    /// The most fluid particles behind a wall line in one step.
    pub max_penetrations: u64,
    /// Wall nodes without fluid in their support, given p = 0, ρ₀, v = 0 (node × step).
    pub empty_wall_nodes: u64,
    /// Wall nodes whose extrapolated tension was clamped to 0 (node × step).
    pub wall_tension_clamps: u64,
    /// Dummy nodes without pressure given no body weight (node × step).
    pub weightless_dummies: u64,
    /// Fluid nodes whose particle-wall correction met tension (node × step).
    pub reference_pressure_clamps: u64,
    /// Fluid particles shifted only tangentially, at a free surface (particle × step).
    pub shift_surface: u64,
    /// Fluid particles not shifted, being isolated (particle × step).
    pub shift_isolated: u64,
    /// Shifts cut to the largest shift per step (particle × step).
    pub shift_capped: u64,
    /// Isolated particles whose tension was released (particle × step).
    pub splash_releases: u64,
}

impl Counters {
    /// Shepard fallback rows per row formed (NaN where none was).
    pub fn fallback_fraction(&self) -> f64 {
        self.fallback_rows as f64 / self.rows as f64
    }

    /// Splash tension releases per free fluid particle-step (NaN without a step).
    pub fn release_fraction(&self) -> f64 {
        self.splash_releases as f64 / self.particle_steps as f64
    }
}

/// Conserved and monitored quantities (SI, per unit depth in 2D).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    pub time: f64,
    pub step: u64,
    /// The last step's Δt (s).
    pub dt: f64,
    pub mass: f64,
    pub momentum: [f64; 2],
    pub kinetic: f64,
    pub potential: f64,
    pub elastic: f64,
    pub max_speed: f64,
    pub rho_min: f64,
    pub rho_max: f64,
    /// Angular momentum about the origin, Σ M x × v (kg m²/s per metre of depth).
    pub angular_momentum: f64,
    /// κ(M) of the fluid rows' moment matrices, worst and 99th percentile
    /// ([`conditioning`]).
    pub kappa_worst: f64,
    pub kappa_p99: f64,
    /// The energy each non-conservative term has taken out since t = 0, when the run keeps an
    /// energy budget ([`Simulation::track_energy`]).
    pub dissipation: Option<Dissipation>,
    /// The work the walls have done on the fluid since t = 0 (J per metre of depth), with the
    /// energy budget; NaN where it is not counted ([`passes::energy_budget`]).
    pub wall_work: Option<f64>,
    /// The work of the body force beyond M g since t = 0 (J per metre of depth), with the
    /// energy budget ([`passes::energy_budget`]).
    pub body_force_work: Option<f64>,
}

type StepFn = fn(&mut Simulation) -> Result<(), StepError>;

/// A running simulation: particle state, work buffers, and the step function of its variant.
pub struct Simulation {
    pub params: Params,
    /// Fluid particles first (`n_fluid` of them), then wall particles.
    pub pos: Vec<V2>,
    /// Nodal velocities: v^{k−½} for fluid, the current wall values for walls.
    pub vel: Vec<V2>,
    pub rho: Vec<f64>,
    /// Physical masses (fluid) and nominal masses ρ₀V (walls).
    pub mass: Vec<f64>,
    pub n_fluid: usize,
    walls: WallParticles,
    /// a^{k−1} of the fluid particles.
    pub acc: Vec<V2>,
    pub time: f64,
    pub steps: u64,
    /// Δt^k, the step that led to the current state (0 before the first step).
    pub dt_prev: f64,
    /// Steps never go past this time (s); set by the run loop to land on output times.
    pub dt_cap_time: f64,
    passes: StepPasses,
    // work buffers, reused every step
    grid_positions: Vec<V2>,
    nbrs: NeighbourList,
    transpose: Vec<u32>,
    /// Work buffer of the transposition (rank of every node in the grid's cell order).
    rank: Vec<u32>,
    sf: ShapeFunctions<2>,
    /// Kernel values per pair, W and the radial factor of ∇W, when the variant does not store
    /// shape functions ([`shapes::KernelEstimate`]).
    radial: Vec<[f64; 2]>,
    vol: Vec<f64>,
    body_weight: Vec<f64>,
    pressure: Vec<f64>,
    stress: Vec<T2>,
    vstar: Vec<V2>,
    drho: Vec<f64>,
    vhat: Vec<V2>,
    /// The nodal gradients the stabilisers read (their other arrays are their passes' own,
    /// [`passes::stabilisers`]).
    gradients: NodalGradients,
    /// Fluid particles with a wall node in their neighbour row (set at each rebuild): the only
    /// ones the clearance constraint can concern before the next rebuild, and with particle
    /// walls the only ones whose force can get the boundary-consistency correction (it is made
    /// where a wall node lies within the support).
    near_wall: Vec<bool>,
    /// Row-sum masses of the fluid rows and a per-node scratch array (row-sum and consistent
    /// mass treatments).
    row_mass: Vec<f64>,
    node_scratch: Vec<f64>,
    /// The mass solves: the mixed mass's CG buffers, the consistent mass's factorisation, the
    /// forces, and the previous solution (CG's warm start).
    cg: CgBuffers,
    consistent: ConsistentSolver,
    force: Vec<V2>,
    mass_solution: Vec<V2>,
    /// (p, ρ, v, v*, what the extrapolation did) of the wall nodes, reused every step.
    dummy_state: Vec<passes::wall_state::WallState>,
    /// The no-slip wall nodes by depth band ([`passes::wall_state`]'s continuation).
    no_slip: passes::wall_state::NoSlipBands,
    /// Neighbour-list skin as a fraction of the support radius ([`SKIN`]).
    skin: f64,
    /// What the step has counted so far: rebuilds, CG iterations, and how often each safeguard
    /// acted, with the wall penetrations counted before any correction (reported in the run
    /// summary and the studies).
    pub counts: Counters,
    /// The energy budget, when the scene asks for one ([`passes::energy_budget`]).
    budget: passes::energy_budget::EnergyBudget,
    /// The inlets and their particles, the last of the fluid range ([`crate::inlet`]).
    inlets: Option<Box<Inlets>>,
    /// Wall time per pass since the simulation was built ([`pass_times`]).
    pass_times: PassTimes,
}

impl Simulation {
    /// Builds a simulation; the variant's step function is chosen here, once.
    pub fn new(params: Params, fluid: FluidInit, walls: WallParticles) -> Self {
        let n_fluid = fluid.positions.len();
        let no_slip = passes::wall_state::NoSlipBands::of(&walls, params.dx);
        let mut pos = fluid.positions;
        let mut vel = fluid.velocities;
        let mut rho = fluid.densities;
        let mut mass = fluid.masses;
        let m = &params.material;
        let wall_volume = match params.variant.walls {
            WallTreatment::Dummy => params.dx * params.dx,
            WallTreatment::Particle => 0.5 * params.dx * params.dx,
        };
        for &p in &walls.positions {
            pos.push(p);
            vel.push(V2::zeros());
            rho.push(m.rho0);
            mass.push(m.rho0 * wall_volume);
        }
        let passes = select(&params, !walls.is_empty(), false);
        let viscous = params.material.mu > 0.0;
        let n = pos.len();
        Self {
            params,
            pos,
            vel,
            rho,
            mass,
            n_fluid,
            walls,
            acc: vec![V2::zeros(); n_fluid],
            time: 0.0,
            steps: 0,
            dt_prev: 0.0,
            dt_cap_time: f64::INFINITY,
            passes,
            grid_positions: Vec::new(),
            nbrs: NeighbourList::default(),
            transpose: Vec::new(),
            rank: Vec::new(),
            sf: ShapeFunctions::default(),
            radial: Vec::new(),
            vol: vec![0.0; n],
            body_weight: vec![0.0; n],
            pressure: vec![0.0; n],
            // the stress tensor only where there is viscosity (σ = −p I otherwise)
            stress: vec![T2::zeros(); if viscous { n } else { 0 }],
            vstar: vec![V2::zeros(); n],
            drho: vec![0.0; n],
            vhat: vec![V2::zeros(); n_fluid],
            gradients: NodalGradients::default(),
            near_wall: vec![false; n_fluid],
            row_mass: Vec::new(),
            node_scratch: Vec::new(),
            cg: CgBuffers::default(),
            force: Vec::new(),
            mass_solution: vec![V2::zeros(); n_fluid],
            consistent: ConsistentSolver::default(),
            dummy_state: Vec::new(),
            no_slip,
            skin: SKIN,
            counts: Counters::default(),
            budget: Default::default(),
            inlets: None,
            pass_times: PassTimes::default(),
        }
    }

    /// Makes the last `inlets.buffer.len()` fluid particles the inlet particles of `inlets`
    /// (the scene builds them there, [`Inlets::initial_particles`]).
    pub fn set_inlets(&mut self, inlets: Inlets) {
        assert!(
            inlets.buffer.len() <= self.n_fluid,
            "inlet particles are fluid-range nodes"
        );
        self.inlets = Some(Box::new(inlets));
    }

    /// The inlets of the run, if it has any.
    pub fn inlets(&self) -> Option<&Inlets> {
        self.inlets.as_deref()
    }

    /// Number of inlet particles (the last of the fluid range, before the walls).
    pub fn n_buffer(&self) -> usize {
        self.inlets.as_ref().map_or(0, |i| i.buffer.len())
    }

    /// End of the free fluid particles: the fluid range less its inlet particles.
    pub fn fluid_end(&self) -> usize {
        self.n_fluid - self.n_buffer()
    }

    /// Resizes the per-node work buffers to the particle arrays after particles were added or
    /// reordered (inlets), and has the next step rebuild its neighbour rows.
    fn resize_work_buffers(&mut self) {
        let (n, nf) = (self.pos.len(), self.n_fluid);
        self.vol.resize(n, 0.0);
        self.body_weight.resize(n, 0.0);
        self.pressure.resize(n, 0.0);
        if !self.stress.is_empty() {
            self.stress.resize(n, T2::zeros());
        }
        self.vstar.resize(n, V2::zeros());
        self.drho.resize(n, 0.0);
        self.vhat.resize(nf, V2::zeros());
        self.near_wall.resize(nf, false);
        self.grid_positions.clear();
    }

    /// Keeps the energy budget from here on ([`passes::energy_budget`], scene key
    /// `run.energy_budget`): what viscosity and each stabiliser take out, in
    /// [`Diagnostics::dissipation`]. It changes no result.
    pub fn track_energy(&mut self) {
        self.budget.on = true;
    }
    /// Whether the stored shape-function rows belong to the current neighbour rows of every
    /// node (not before the first step, nor when the rows are not stored).
    fn stored_rows_are_current(&self) -> bool {
        self.sf.n.len() == self.nbrs.indices.len() && self.nbrs.len() == self.pos.len()
    }

    /// ½ vᵀ M_α v, the kinetic energy of the consistent (α = 1) or mixed mass the accelerations
    /// are solved with, M_α = (1 − α) diag(M) + α m, with m from the last step's shape
    /// functions: the energy whose rate is the forces' power vᵀ f, which the energy budget
    /// counts. vᵀ m v = Σ_k ρ_k V_k |Σ_j N_j(x_k) v_j|² (eq. 30). None for the lumped and
    /// row-sum masses (½ Σ M_i |v_i|²) and before the first step.
    fn matrix_kinetic_energy(&self) -> Option<f64> {
        let alpha = match self.params.variant.mass {
            MassTreatment::Consistent | MassTreatment::Mixed(_) => self.params.variant.mass.alpha(),
            MassTreatment::Lumped | MassTreatment::RowSum => return None,
        };
        if !self.stored_rows_are_current() {
            return None;
        }
        let nf = self.n_fluid;
        let (nbrs, n) = (&self.nbrs, &self.sf.n);
        let [lumped, matrix] = crate::par::fixed_sum(self.pos.len(), |k| {
            let row = nbrs.offsets[k]..nbrs.offsets[k + 1];
            let mut u = V2::zeros();
            for (&j, &nj) in nbrs.indices[row.clone()].iter().zip(&n[row]) {
                if (j as usize) < nf {
                    u += self.vel[j as usize] * nj;
                }
            }
            let own = if k < nf {
                self.mass[k] * self.vel[k].norm_squared()
            } else {
                0.0
            };
            [own, self.body_weight[k] * u.norm_squared()]
        });
        Some(0.5 * ((1.0 - alpha) * lumped + alpha * matrix))
    }

    /// The fluid block of the consistent mass matrix m_ij of eq. 30 as of the last step's shape
    /// functions (dense, for diagnostics on small clouds: its spectrum, in the `mass_matrix`
    /// study). Empty before the first step, and for symmetric SPH, whose rows are not stored.
    pub fn consistent_mass_matrix(&self) -> nalgebra::DMatrix<f64> {
        if !self.stored_rows_are_current() {
            return nalgebra::DMatrix::zeros(0, 0);
        }
        crate::mass::MassOperator {
            neighbours: &self.nbrs,
            transpose: &self.transpose,
            n: &self.sf.n,
            quadrature_mass: &self.body_weight,
            n_fluid: self.n_fluid,
        }
        .dense()
    }

    /// Advances one step. The step runs on a thread of the rayon pool (the caller's, if it is
    /// one; otherwise it waits for it): each of its parallel passes then starts from a worker
    /// instead of being sent to the pool and waited for from outside, one hand-over per step
    /// instead of one per pass, which took a 1 s column of 1 600 particles from 19–25 s to
    /// 13–16 s on two threads. The passes are the same, so the results are too.
    pub fn step(&mut self) -> Result<(), StepError> {
        let step = self.passes.step;
        rayon::scope(|_| step(self))
    }

    /// Makes the step store its shape functions per pair whatever the variant (a test of the
    /// classic-SPH passes that evaluate the kernel in place, which must give the same bits).
    #[cfg(test)]
    pub(crate) fn store_shape_functions(&mut self) {
        self.passes = select(&self.params, self.n_walls() > 0, true);
    }

    /// Sets the neighbour-list skin (a fraction of the support radius; [`SKIN`] by default), a
    /// test of the results' independence of it.
    #[cfg(test)]
    pub(crate) fn set_skin(&mut self, skin: f64) {
        self.skin = skin;
    }

    /// The counts of the run so far.
    pub fn counters(&self) -> Counters {
        self.counts
    }

    /// Wall time spent in each pass of the step since the simulation was built.
    pub fn pass_times(&self) -> &PassTimes {
        &self.pass_times
    }

    /// Number of wall particles.
    pub fn n_walls(&self) -> usize {
        self.pos.len() - self.n_fluid
    }

    /// Wall particle data (normals, measures, slip).
    pub fn walls(&self) -> &WallParticles {
        &self.walls
    }

    /// Pressure (Pa) of every node at the current state, from eq. 16 (walls: their current
    /// pressure).
    pub fn pressures(&self) -> Vec<f64> {
        (0..self.pos.len())
            .map(|i| {
                if i < self.n_fluid || self.params.variant.walls == WallTreatment::Particle {
                    self.params.pressure(self.rho[i])
                } else {
                    self.pressure[i]
                }
            })
            .collect()
    }

    /// Conserved and monitored quantities of the fluid, summed in a fixed order (deterministic
    /// for any thread count).
    pub fn diagnostics(&self) -> Diagnostics {
        let m = &self.params.material;
        let g = self.params.gravity;
        // the free fluid: inlet particles are a boundary condition
        let nf = self.fluid_end();
        let mut d = Diagnostics {
            time: self.time,
            step: self.steps,
            dt: self.dt_prev,
            rho_min: f64::INFINITY,
            rho_max: f64::NEG_INFINITY,
            ..Default::default()
        };
        let mut mom = V2::zeros();
        for i in 0..nf {
            let (mi, v) = (self.mass[i], self.vel[i]);
            d.mass += mi;
            mom += v * mi;
            d.angular_momentum += mi * self.pos[i].perp(&v);
            d.kinetic += 0.5 * mi * v.norm_squared();
            d.potential -= mi * g.dot(&self.pos[i]);
            d.elastic += mi * m.elastic_energy(self.rho[i]);
            d.max_speed = d.max_speed.max(v.norm());
            d.rho_min = d.rho_min.min(self.rho[i]);
            d.rho_max = d.rho_max.max(self.rho[i]);
        }
        d.momentum = [mom.x, mom.y];
        if let Some(k) = self.matrix_kinetic_energy() {
            d.kinetic = k;
        }
        let kappa = conditioning::summarise(if self.nbrs.len() == self.pos.len() {
            (self.passes.condition)(self)
        } else {
            Vec::new()
        });
        (d.kappa_worst, d.kappa_p99) = (kappa.worst, kappa.p99);
        d.dissipation = self.budget.on.then_some(self.budget.totals);
        d.wall_work = self.budget.on.then_some(self.budget.wall_work);
        d.body_force_work = self.budget.on.then_some(self.budget.body_force_work);
        d
    }

    /// The neighbour rows of the last step (rows over fluid then wall nodes).
    pub fn neighbours(&self) -> &NeighbourList {
        &self.nbrs
    }

    /// Shape functions of the last step, aligned with [`Simulation::neighbours`]; empty for
    /// classic SPH with lumped masses, whose passes form them from the kernel values per pair.
    pub fn shape_functions(&self) -> &ShapeFunctions<2> {
        &self.sf
    }

    /// The accelerations a^k of the current state (internal, body and boundary forces over the
    /// lumped masses), computed by a zero-length step whose effects are undone: for tests of
    /// the force pass.
    pub fn accelerations(&mut self) -> Result<Vec<V2>, StepError> {
        let saved = (
            self.pos.clone(),
            self.vel.clone(),
            self.rho.clone(),
            self.acc.clone(),
        );
        let (t, s, dtp) = (self.time, self.steps, self.dt_prev);
        let cap = self.dt_cap_time;
        self.dt_cap_time = self.time; // a zero-length step
        let result = self.step();
        let acc = self.acc.clone();
        (self.pos, self.vel, self.rho, self.acc) = saved;
        (self.time, self.steps, self.dt_prev, self.dt_cap_time) = (t, s, dtp, cap);
        result.map(|_| acc)
    }
}

/// The shape-function pass of the chosen kernel and approximation, with its conditioning limit.
type ShapeFn = fn(&mut ShapeFunctions<2>, f64, &[V2], &Cloud<2>, &NeighbourList, f64) -> usize;
/// The wall-state update of the chosen kernel and wall treatment.
type WallFn = fn(&mut Simulation);
/// The wall nodes' velocities again from the fluid's ([`passes::wall_state::dummy_velocities`]).
type WallVelocityFn = fn(&mut Simulation, Velocities);
/// κ(M) of every fluid row, for the chosen kernel and approximation.
type ConditionFn = fn(&Simulation) -> Vec<f64>;

/// The step function of the run's variant and the passes it calls through a pointer (each
/// monomorphised per kernel, approximation or wall treatment), chosen once from the runtime
/// variant. (Function pointers of the step, not smoothing kernels.)
#[derive(Clone)]
struct StepPasses {
    step: StepFn,
    shape: ShapeFn,
    wall_state: WallFn,
    wall_velocities: WallVelocityFn,
    /// The stabilisers' passes, each when the scene asks for it.
    stabilisers: StabiliserPasses,
    /// κ(M) of the fluid rows, for the diagnostics.
    condition: ConditionFn,
    /// The kernel pass of [`shapes::KernelEstimate`].
    radial: shapes::RadialFn,
    /// The step gathers through the transposed neighbour index (stored shape functions).
    transposed: bool,
    support: f64,
}

/// The one dispatch from the runtime variant to monomorphised code: the shape-function pass per
/// kernel × approximation, the wall update per kernel × treatment, and the rest of the step per
/// walls × shape storage × viscosity × gravity (so a run without walls, viscosity or gravity
/// does not pay for them, and the number of instantiations stays a sum over the kernels and
/// approximations, not a product with them). Classic SPH with lumped masses evaluates its
/// kernel estimate in each pass ([`shapes::KernelEstimate`]) unless `store` asks for stored
/// rows (the two are bitwise equal; the mass matrices read the stored rows).
fn select(params: &Params, has_walls: bool, store: bool) -> StepPasses {
    let v = params.variant;
    // the symmetric form reads the kernel estimate only (its masses are lumped: the scene
    // refuses any other treatment)
    let symmetric = v.approximation.is_symmetric_sph();
    let estimate = symmetric
        || (!store && v.approximation == ApproxKind::ClassicSph && v.mass == MassTreatment::Lumped);
    let viscous = params.material.mu > 0.0;
    let gravity = params.gravity != V2::zeros();
    let shape: ShapeFn = crate::with_kernel!(v.kernel, K => crate::with_approx!(
        v.approximation, v.weighting, A => ShapeFunctions::<2>::recompute_with_fallback::<K, A>
    ));
    let wall_state: WallFn = match (has_walls, v.walls) {
        (false, _) => |_| {},
        (true, WallTreatment::Dummy) => crate::with_kernel!(v.kernel, K => update_dummies::<K>),
        (true, WallTreatment::Particle) => {
            crate::with_kernel!(v.kernel, K => update_particle_walls::<K>)
        }
    };
    let refresh = has_walls && params.wall_velocities == crate::walls::WallVelocities::AfterKick;
    let wall_velocities: WallVelocityFn = match (refresh, v.walls) {
        (false, _) => |_, _| {},
        (true, WallTreatment::Dummy) => {
            crate::with_kernel!(v.kernel, K => dummy_velocities::<K>)
        }
        (true, WallTreatment::Particle) => {
            crate::with_kernel!(v.kernel, K => particle_wall_velocities::<K>)
        }
    };
    macro_rules! by_physics {
        ($B:ty, $S:ty, $F:ty) => {
            match (viscous, gravity) {
                (false, false) => step::<$B, $S, $F, false, false>,
                (false, true) => step::<$B, $S, $F, false, true>,
                (true, false) => step::<$B, $S, $F, true, false>,
                (true, true) => step::<$B, $S, $F, true, true>,
            }
        };
        ($B:ty) => {
            match (estimate, symmetric) {
                (_, true) => by_physics!($B, shapes::KernelEstimate, SymmetricSph),
                (true, false) => by_physics!($B, shapes::KernelEstimate, Galerkin),
                (false, false) => by_physics!($B, shapes::Stored, Galerkin),
            }
        };
    }
    let step: StepFn = match (has_walls, v.walls) {
        (false, _) => by_physics!(NoWalls),
        (true, WallTreatment::Dummy) => by_physics!(DummyWalls),
        (true, WallTreatment::Particle) => by_physics!(ParticleWalls),
    };
    StepPasses {
        step,
        shape,
        wall_state,
        wall_velocities,
        stabilisers: StabiliserPasses::select(&params.stabilisers, v.kernel, estimate, viscous),
        condition: crate::with_kernel!(v.kernel, K => crate::with_approx!(
            v.approximation, v.weighting, A => conditioning::row_conditions::<K, A>
        )),
        radial: crate::with_kernel!(v.kernel, K => shapes::radial_rows::<K>),
        transposed: !estimate,
        support: v.kernel.support(),
    }
}

/// How wall nodes take part in a step: a type per treatment, so that a run without walls, or
/// with the other treatment, carries no runtime branch for it.
trait WallModel {
    /// Wall nodes are quadrature points of the domain integrals (eq. 32 and the body force).
    const QUADRATURE: bool;
    /// Wall nodes carry the eq. 33 boundary term.
    const BOUNDARY_TERM: bool;
}

struct NoWalls;
struct DummyWalls;
struct ParticleWalls;

impl WallModel for NoWalls {
    const QUADRATURE: bool = false;
    const BOUNDARY_TERM: bool = false;
}
impl WallModel for DummyWalls {
    const QUADRATURE: bool = true;
    const BOUNDARY_TERM: bool = false;
}
impl WallModel for ParticleWalls {
    const QUADRATURE: bool = false;
    const BOUNDARY_TERM: bool = true;
}

#[cfg(test)]
mod tests;
