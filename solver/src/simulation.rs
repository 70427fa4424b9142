//! The weakly compressible Galerkin scheme of §3.2, one step at a time.
//!
//! Per step (positions x^k, densities ρ^k, velocities v^{k−½}, accelerations a^{k−1}):
//!
//! 1. neighbours (reused while no particle has moved more than half the skin);
//! 2. wall state: pressure extrapolated from the fluid (Adami et al. 2012) for dummies and
//!    particle walls alike, with the dummies' mirrored velocity or the tangential velocity of
//!    free-slip particle walls;
//! 3. volumes V = M/ρ and shape functions N_j(x_k), ∇N_j(x_k) at every node (eq. 1–10); a row
//!    with a singular moment matrix falls back to Shepard functions and is counted
//!    ([`Simulation::fallback_rows`]);
//! 4. pressure p_k (eq. 16) and, when μ > 0, stress σ_k = −p_k I + 2μ d′_k (eq. 14–15) with the
//!    velocity gradient l_k = Σ_j (v*_j − v*_k) ⊗ ∇N_j(x_k) taken with the predicted
//!    v* = v^{k−½} + ½Δt^k a^{k−1} (an inviscid run keeps p only: σ = −p I);
//! 5. internal forces f_i = −Σ_k σ_k ∇N_i(x_k) V_k (eq. 32) gathered through the transposed
//!    neighbour index, body force Σ_k N_i(x_k) ρ_k g V_k and, for particle walls, the boundary
//!    term Σ_k N_i(x_k) σ_k n_k A_k (eq. 33) with a consistency correction next to the walls
//!    (a uniform pressure gives no force); a_i = f_i / M_i (lumped physical masses) or the
//!    solution of the row-sum or consistent mass matrix (eq. 30–31, [`crate::mass`]), plus,
//!    when the scene asks for it, Monaghan's artificial viscosity (a pair term the paper does
//!    not use, [`crate::physics::add_artificial_viscosity`]);
//! 6. Δt^{k+1} = min(CFL·h / max(c_i + |v_i|) (eq. 37–38), C_ν h²/ν, C_a √(h/max|a|));
//! 7. v^{k+½} = v^{k−½} + ½(Δt^k + Δt^{k+1}) a^k (eq. 34); ρ^{k+1} = ρ^k + Δt^{k+1} D_i with
//!    D_i = −ρ_i Σ_j (v_j − v_i)·∇N_j(x_i) (eq. 29, 35); x^{k+1} = x^k + Δt^{k+1} v̂_i with
//!    v̂_i = Σ_j v_j N_j(x_i) (eq. 36); with walls, a particle that came closer than dx/4 to a
//!    wall line is put back and its velocity towards the wall removed (a counted safeguard the
//!    paper does not state, [`Simulation::wall_corrections`]).
//!
//! Sums over neighbours use differences (v_j − v_k): equal to the plain sums because
//! Σ_j ∇N_j = 0, with round-off that does not grow with |v|/h.
//!
//! Every pass is a parallel loop over particles that writes only its own particle, so results
//! are bitwise identical for any number of threads. The variant (kernel, approximation, walls,
//! viscosity, gravity) is chosen once, in [`Simulation::new`], as a monomorphised step function.

use crate::approx::{ApproxKind, Cloud, ShapeFunctions, WeightingKind};
use crate::kernel::{Kernel, KernelKind, ScaledKernel};
use crate::mass::{solve_consistent, CgBuffers, MassOperator, MassTreatment};
use crate::math::{Tensor, Vector};
use crate::neighbors::{CellGrid, NeighborList};
use crate::par::{first_where, ROW_BLOCK};
use crate::physics::{add_artificial_viscosity, cauchy_stress, Material, PairNodes};
use crate::walls::{Slip, WallParticles, WallTreatment};
use rayon::prelude::*;

type V2 = Vector<2>;
type T2 = Tensor<2>;

/// Safety factor of the viscous limit Δt ≤ C_ν h²/ν.
pub const C_VISCOUS: f64 = 0.125;
/// Safety factor of the acceleration limit Δt ≤ C_a √(h/|a|).
pub const C_ACCEL: f64 = 0.25;
/// Clearance of the wall constraint in units of dx ([`WallParticles::keep_clear`]): fluid
/// particles start dx/2 from a wall, and one that comes closer than dx/4 is put back there.
pub const CLEARANCE: f64 = 0.25;
/// Neighbour-list skin as a fraction of the support radius.
pub const SKIN: f64 = 0.15;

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
    /// Monaghan's artificial viscosity α (–), a stabiliser the paper does not use (0 = off):
    /// a pair force on approaching neighbours, see [`crate::physics::add_artificial_viscosity`].
    pub artificial_viscosity: f64,
    pub variant: Variant,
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
    kernels: Kernels,
    // work buffers, reused every step
    grid_positions: Vec<V2>,
    nbrs: NeighborList,
    transpose: Vec<u32>,
    /// Work buffer of the transposition (rank of every node in the grid's cell order).
    rank: Vec<u32>,
    sf: ShapeFunctions<2>,
    vol: Vec<f64>,
    body_weight: Vec<f64>,
    pressure: Vec<f64>,
    stress: Vec<T2>,
    vstar: Vec<V2>,
    drho: Vec<f64>,
    vhat: Vec<V2>,
    /// Fluid particles with a wall node in their neighbour row (set at each rebuild): the only
    /// ones the clearance constraint can concern before the next rebuild, and with particle
    /// walls those whose force gets the boundary-consistency correction.
    near_wall: Vec<bool>,
    /// Row-sum masses of the fluid rows and a per-node scratch array (row-sum and consistent
    /// mass treatments).
    row_mass: Vec<f64>,
    node_scratch: Vec<f64>,
    /// The consistent mass solve: CG buffers, forces, and the previous solution (warm start).
    cg: CgBuffers,
    force: Vec<V2>,
    mass_solution: Vec<V2>,
    /// (p, ρ, v) of the dummy particles, reused every step.
    dummy_state: Vec<(f64, f64, V2)>,
    /// Neighbour-list rebuilds so far.
    pub rebuilds: u64,
    /// Rows (point × step) whose moment matrix was singular and fell back to Shepard functions,
    /// so far. Reported in the run summary.
    pub fallback_rows: u64,
    /// Fluid particle moves by the wall clearance constraint so far (particle × step): how
    /// often the wall treatment alone would have let a particle reach its wall. Reported in the
    /// run summary and the studies.
    pub wall_corrections: u64,
    /// CG iterations of the consistent mass solves so far.
    pub cg_iterations: u64,
}

impl Simulation {
    /// Builds a simulation; the variant's step function is chosen here, once.
    pub fn new(params: Params, fluid: FluidInit, walls: WallParticles) -> Self {
        let n_fluid = fluid.positions.len();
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
        let kernels = select(&params, !walls.is_empty());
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
            kernels,
            grid_positions: Vec::new(),
            nbrs: NeighborList::default(),
            transpose: Vec::new(),
            rank: Vec::new(),
            sf: ShapeFunctions::default(),
            vol: vec![0.0; n],
            body_weight: vec![0.0; n],
            pressure: vec![0.0; n],
            // the stress tensor only where there is viscosity (σ = −p I otherwise)
            stress: vec![T2::zeros(); if viscous { n } else { 0 }],
            vstar: vec![V2::zeros(); n],
            drho: vec![0.0; n],
            vhat: vec![V2::zeros(); n_fluid],
            near_wall: vec![false; n_fluid],
            row_mass: Vec::new(),
            node_scratch: Vec::new(),
            cg: CgBuffers::default(),
            force: Vec::new(),
            mass_solution: vec![V2::zeros(); n_fluid],
            dummy_state: Vec::new(),
            rebuilds: 0,
            fallback_rows: 0,
            wall_corrections: 0,
            cg_iterations: 0,
        }
    }

    /// Advances one step.
    pub fn step(&mut self) -> Result<(), StepError> {
        (self.kernels.step)(self)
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
                    self.params.material.pressure(self.rho[i])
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
        let nf = self.n_fluid;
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
            d.kinetic += 0.5 * mi * v.norm_squared();
            d.potential -= mi * g.dot(&self.pos[i]);
            d.elastic += mi * m.elastic_energy(self.rho[i]);
            d.max_speed = d.max_speed.max(v.norm());
            d.rho_min = d.rho_min.min(self.rho[i]);
            d.rho_max = d.rho_max.max(self.rho[i]);
        }
        d.momentum = [mom.x, mom.y];
        d
    }

    /// The neighbour rows of the last step (rows over fluid then wall nodes).
    pub fn neighbours(&self) -> &NeighborList {
        &self.nbrs
    }

    /// Shape functions of the last step, aligned with [`Simulation::neighbours`].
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

/// The shape-function pass of the chosen kernel and approximation.
type ShapeFn = fn(&mut ShapeFunctions<2>, f64, &[V2], &Cloud<2>, &NeighborList) -> usize;
/// The wall-state update of the chosen kernel and wall treatment.
type WallFn = fn(&mut Simulation);
/// A pass that adds pair accelerations to the fluid particles' accelerations.
type PairFn = fn(&Simulation, &mut [V2]);

/// Monomorphised pieces of a step, chosen once from the runtime variant.
#[derive(Clone, Copy)]
struct Kernels {
    step: StepFn,
    shape: ShapeFn,
    walls: WallFn,
    /// Monaghan's artificial viscosity, when the scene asks for it.
    artificial_viscosity: Option<PairFn>,
    support: f64,
}

/// The one dispatch from the runtime variant to monomorphised code: the shape-function pass per
/// kernel × approximation, the wall update per kernel × treatment, and the rest of the step per
/// walls × viscosity × gravity (so a run without walls, viscosity or gravity does not pay for
/// them, and the number of instantiations stays a sum, not a product).
fn select(params: &Params, has_walls: bool) -> Kernels {
    let v = params.variant;
    let viscous = params.material.mu > 0.0;
    let gravity = params.gravity != V2::zeros();
    let shape: ShapeFn = crate::with_kernel!(v.kernel, K => crate::with_approx!(
        v.approximation, v.weighting, A => ShapeFunctions::<2>::recompute_with_fallback::<K, A>
    ));
    let walls: WallFn = match (has_walls, v.walls) {
        (false, _) => |_| {},
        (true, WallTreatment::Dummy) => crate::with_kernel!(v.kernel, K => update_dummies::<K>),
        (true, WallTreatment::Particle) => {
            crate::with_kernel!(v.kernel, K => update_particle_walls::<K>)
        }
    };
    macro_rules! by_physics {
        ($W:ty) => {
            match (viscous, gravity) {
                (false, false) => step::<$W, false, false>,
                (false, true) => step::<$W, false, true>,
                (true, false) => step::<$W, true, false>,
                (true, true) => step::<$W, true, true>,
            }
        };
    }
    let step: StepFn = match (has_walls, v.walls) {
        (false, _) => by_physics!(NoWalls),
        (true, WallTreatment::Dummy) => by_physics!(DummyWalls),
        (true, WallTreatment::Particle) => by_physics!(ParticleWalls),
    };
    let artificial_viscosity: Option<PairFn> = (params.artificial_viscosity > 0.0)
        .then(|| crate::with_kernel!(v.kernel, K => artificial_viscosity::<K>));
    Kernels {
        step,
        shape,
        walls,
        artificial_viscosity,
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

/// The uniform part of the pressure around a node next to a particle wall, for the boundary
/// consistency correction of the force pass, from the N_i-weighted mean and the least pressure
/// of its row: the mean where the pressure varies little against it (deep in the fluid, where
/// a uniform pressure is what the correction must cancel), tending to the least one, and zero,
/// where the row reaches a free surface (p → 0 there). There the residual r_i also holds the
/// free surface's own ∮ N_i n dΓ, which the paper's traction-free surface leaves out on purpose,
/// and subtracting the mean pressure times it pushed surface particles next to a wall hard
/// enough to break the wall impact and the Wendland C2 column. The blend,
/// p_min + (p_min/p̄)(p̄ − p_min), is a limiter, not in the paper: with the mean alone the
/// column (H/dx = 40, cubic spline) had a 6.6 % L2 pressure error and the Wendland C2 column
/// and the wall impact blew up; with the least alone all ran but the error was 37 %.
fn reference_pressure(mean: f64, least: f64) -> f64 {
    let least = least.max(0.0);
    if mean > least {
        least + least / mean * (mean - least)
    } else {
        mean.max(0.0)
    }
}

/// Rebuilds the neighbour rows (support radius plus skin) and the transposed index when some
/// particle has moved more than half the skin since the last build.
fn refresh_neighbours(sim: &mut Simulation, radius: f64) {
    let skin = SKIN * radius;
    let moved = sim.grid_positions.len() == sim.pos.len()
        && sim.pos[..sim.n_fluid]
            .par_iter()
            .zip(&sim.grid_positions[..sim.n_fluid])
            .all(|(a, b)| (a - b).norm_squared() < 0.25 * skin * skin);
    if moved {
        return;
    }
    let reach = radius + skin;
    let grid = CellGrid::new(&sim.pos, reach);
    sim.nbrs.rebuild(&grid, &sim.pos, reach);
    sim.grid_positions.clone_from(&sim.pos);
    sim.nbrs
        .transpose_into(&grid, &mut sim.rank, &mut sim.transpose);
    if sim.n_walls() > 0 {
        let nf = sim.n_fluid;
        let nbrs = &sim.nbrs;
        sim.near_wall
            .par_iter_mut()
            .enumerate()
            .with_min_len(ROW_BLOCK)
            .for_each(|(i, near)| *near = nbrs.row(i).iter().any(|&k| k as usize >= nf));
    }
    sim.rebuilds += 1;
}

/// Dummy-particle state from the fluid, Adami, Hu & Adams (2012) eq. 27:
/// p_w = [Σ_f p_f W_wf + g·Σ_f ρ_f (x_w − x_f) W_wf] / Σ_f W_wf, ρ_w from the inverse of eq. 16;
/// velocity mirrored about the wall: −ṽ (no-slip) or ṽ with its normal part reversed (free-slip),
/// ṽ = Σ_f v_f W_wf / Σ_f W_wf.
fn update_dummies<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, |v, n, slip| match slip {
        Slip::NoSlip => -v,
        Slip::FreeSlip => v - n * (2.0 * v.dot(&n)),
    });
}

/// Particle walls take their pressure (and the density it implies, which sets their volume in
/// the shape functions) from the fluid each step by the dummy extrapolation above, the paper
/// leaving open how a wall particle's pressure is found. They lie on the wall line, so their
/// velocity is the wall's: at rest (no-slip) or the tangential part of ṽ (free-slip).
///
/// Evolving wall densities by continuity at the wall nodes instead (tried first) failed the
/// hydrostatic column within 0.3 s at H/dx = 40: a pressure checkerboard grew where the floor
/// meets the side walls and at the wall nodes above the free surface.
fn update_particle_walls<K: Kernel>(sim: &mut Simulation) {
    extrapolate_to_walls::<K>(sim, |v, n, slip| match slip {
        Slip::NoSlip => V2::zeros(),
        Slip::FreeSlip => v - n * v.dot(&n),
    });
}

/// Pressure, density and velocity of every wall node from the fluid around it (the sums of
/// [`update_dummies`]); `wall_velocity(ṽ, n, slip)` turns the interpolated fluid velocity ṽ
/// into the node's velocity for its treatment.
fn extrapolate_to_walls<K: Kernel>(
    sim: &mut Simulation,
    wall_velocity: impl Fn(V2, V2, Slip) -> V2 + Sync,
) {
    let kernel = ScaledKernel::<K, 2>::new(sim.params.h);
    let nf = sim.n_fluid;
    let m = sim.params.material;
    let g = sim.params.gravity;
    let (pos, nbrs, walls) = (&sim.pos, &sim.nbrs, &sim.walls);
    let (vel_f, rho_f) = (&sim.vel[..nf], &sim.rho[..nf]);
    let mut state = std::mem::take(&mut sim.dummy_state);
    (nf..pos.len())
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|w| {
            let (mut sw, mut sp, mut sr, mut sv) = (0.0, 0.0, V2::zeros(), V2::zeros());
            for &f in nbrs.row(w) {
                let f = f as usize;
                if f >= nf {
                    continue;
                }
                let r = pos[w] - pos[f];
                let wk = kernel.value(&r);
                sw += wk;
                sp += m.pressure(rho_f[f]) * wk;
                sr += r * (rho_f[f] * wk);
                sv += vel_f[f] * wk;
            }
            if sw <= 0.0 {
                return (0.0, m.rho0, V2::zeros());
            }
            // A wall does not pull on the fluid: where the extrapolation gives tension (above a
            // free surface that meets the wall) the dummy carries zero pressure, and (below,
            // in the force pass) no ghost weight.
            let p = ((sp + g.dot(&sr)) / sw).max(0.0);
            let vw = wall_velocity(sv / sw, walls.normals[w - nf], walls.slip[w - nf]);
            // a tension beyond −κ has no density: hold the wall at the most negative one
            let rho = m
                .density(p)
                .unwrap_or_else(|| m.density(-0.999 * m.kappa).unwrap());
            (p, rho, vw)
        })
        .collect_into_vec(&mut state);
    for (w, &(p, rho, v)) in (nf..sim.pos.len()).zip(&state) {
        sim.pressure[w] = p;
        sim.rho[w] = rho;
        sim.vel[w] = v;
    }
    sim.dummy_state = state;
}

fn step<W: WallModel, const VISCOUS: bool, const GRAVITY: bool>(
    sim: &mut Simulation,
) -> Result<(), StepError> {
    let h = sim.params.h;
    let radius = sim.kernels.support * h;
    let nf = sim.n_fluid;
    let m = sim.params.material;
    let g = sim.params.gravity;

    // 1. neighbours
    refresh_neighbours(sim, radius);
    // 2. walls
    (sim.kernels.walls)(sim);
    // 3. volumes, body-force weights, shape functions
    let dx2 = sim.params.dx * sim.params.dx;
    {
        let (mass, rho, pressure) = (&sim.mass, &sim.rho, &sim.pressure);
        sim.vol
            .par_iter_mut()
            .zip(&mut sim.body_weight)
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, (v, bw))| {
                *v = if i < nf || W::BOUNDARY_TERM {
                    mass[i] / rho[i]
                } else {
                    dx2
                };
                // Dummies are ghost fluid: their weight balances the hydrostatic part of their
                // extrapolated pressure gradient, so a dummy without pressure carries no weight.
                *bw = if i < nf || (W::QUADRATURE && pressure[i] > 0.0) {
                    rho[i] * *v
                } else {
                    0.0
                };
            });
    }
    let cloud = Cloud {
        positions: &sim.pos,
        volumes: &sim.vol,
    };
    sim.fallback_rows += (sim.kernels.shape)(&mut sim.sf, h, &sim.pos, &cloud, &sim.nbrs) as u64;

    // 4. pressure and stress at every node
    let nbrs = &sim.nbrs;
    let sf = &sim.sf;
    if VISCOUS {
        let half_dt = 0.5 * sim.dt_prev;
        let (vel, acc) = (&sim.vel, &sim.acc);
        sim.vstar
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, vs)| {
                *vs = if i < nf {
                    vel[i] + acc[i] * half_dt
                } else {
                    vel[i]
                }
            });
    }
    if VISCOUS {
        let (rho, vstar, wall_p) = (&sim.rho, &sim.vstar, &sim.pressure);
        let mu = m.mu;
        sim.stress
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, s)| {
                let p = if k < nf || !W::QUADRATURE {
                    m.pressure(rho[k])
                } else {
                    wall_p[k]
                };
                let mut l = T2::zeros();
                let vk = vstar[k];
                for slot in nbrs.offsets[k]..nbrs.offsets[k + 1] {
                    l += (vstar[nbrs.indices[slot] as usize] - vk) * sf.grad[slot].transpose();
                }
                *s = cauchy_stress(p, mu, &l);
            });
    } else {
        // σ = −p I: the force pass needs only p, one number per node instead of a tensor
        // (dummy walls keep the extrapolated pressure they already hold)
        let rho = &sim.rho;
        sim.pressure
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(k, p)| {
                if k < nf || !W::QUADRATURE {
                    *p = m.pressure(rho[k]);
                }
            });
    }

    // 5. forces on fluid particles, gathered over k ∈ nbr(i) through the transposed index
    {
        let (stress, pressure) = (&sim.stress, &sim.pressure);
        let (vol, bw, mass) = (&sim.vol, &sim.body_weight, &sim.mass);
        let (tr, walls, near_wall) = (&sim.transpose, &sim.walls, &sim.near_wall);
        sim.acc
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, a)| {
                let mut f = V2::zeros();
                let mut weight = 0.0;
                // particle walls, rows that hold a wall node: the divergence residual of node i
                // and the N_i-weighted mean and the least pressure around it, for the
                // consistency correction below
                let corrected = W::BOUNDARY_TERM && near_wall[i];
                let mut residual = V2::zeros();
                let (mut n_vol, mut p_bar, mut p_min) = (0.0, 0.0, f64::INFINITY);
                let row = nbrs.offsets[i]..nbrs.offsets[i + 1];
                for (&k, &s) in nbrs.indices[row.clone()].iter().zip(&tr[row]) {
                    let (k, s) = (k as usize, s as usize);
                    if W::BOUNDARY_TERM && k >= nf {
                        // eq. 33: N_i(x_k) σ_k n A_k with n the fluid's outward normal
                        let w = k - nf;
                        let nda = walls.normals[w] * (sf.n[s] * walls.measure[w]);
                        if VISCOUS {
                            f -= stress[k] * nda;
                        } else {
                            f += nda * pressure[k];
                        }
                        residual += nda;
                        continue;
                    }
                    if corrected {
                        let gv = sf.grad[s] * vol[k];
                        residual += gv;
                        let nv = sf.n[s] * vol[k];
                        // the mean normal stress −½ tr σ is p up to the viscous part
                        let p = if VISCOUS {
                            -0.5 * stress[k].trace()
                        } else {
                            pressure[k]
                        };
                        n_vol += nv;
                        p_bar += p * nv;
                        p_min = p_min.min(p);
                    }
                    if VISCOUS {
                        f -= stress[k] * sf.grad[s] * vol[k];
                    } else {
                        f += sf.grad[s] * pressure[k] * vol[k];
                    }
                    if GRAVITY {
                        weight += sf.n[s] * bw[k];
                    }
                }
                if corrected && n_vol > 0.0 {
                    // Consistency of the boundary quadrature with the domain quadrature, a
                    // correction the paper does not make (the constant case of the variationally
                    // consistent integration of Chen, Hillman & Rüter 2013, IJNME 95:387). With one
                    // layer of wall particles, r_i = Σ_k ∇N_i(x_k) V_k + Σ_w N_i(x_w) n_w A_w (n_w
                    // into the fluid) is not the zero that ∫∇N_i dΩ = ∮ N_i n dΓ demands, and a
                    // uniform pressure p pushes node i by p r_i, of order p/dx (0.12 p/(ρ dx) in
                    // the uniform-pressure patch test). Shifting the test-function gradient of i
                    // by a constant times N_i so that r_i vanishes subtracts p_ref r_i, with p_ref
                    // the uniform part of the pressure around i ([`reference_pressure`]). Applied
                    // only to nodes whose row holds a wall node: the interior keeps Σ_i f_i = 0.
                    // Nodes one hop further also see the walls through their neighbours' rows
                    // (their patch residual stays 0.005 p/(ρ dx), like dummy walls); correcting
                    // them too zeroes the patch test but reaches further into the free surface
                    // next to a wall, and the hydrostatic column failed sooner.
                    f -= residual * reference_pressure(p_bar / n_vol, p_min);
                }
                if GRAVITY {
                    f += g * weight;
                }
                *a = f / mass[i];
            });
    }

    mass_matrix(sim)?;
    if let Some(pass) = sim.kernels.artificial_viscosity {
        let mut acc = std::mem::take(&mut sim.acc);
        pass(sim, &mut acc);
        sim.acc = acc;
    }
    let (nbrs, sf) = (&sim.nbrs, &sim.sf);
    // 6. time step
    let (vel, rho, acc) = (&sim.vel, &sim.rho, &sim.acc);
    let (max_signal, max_acc) = (0..nf)
        .into_par_iter()
        .with_min_len(ROW_BLOCK)
        .map(|i| (m.sound_speed(rho[i]) + vel[i].norm(), acc[i].norm()))
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let mut dt = sim.params.cfl * h / max_signal.max(f64::MIN_POSITIVE);
    if VISCOUS {
        dt = dt.min(C_VISCOUS * h * h / m.nu());
    }
    if max_acc > 0.0 {
        dt = dt.min(C_ACCEL * (h / max_acc).sqrt());
    }
    if dt.is_nan() || dt < sim.params.dt_floor {
        let worst = (0..nf)
            .max_by(|&a, &b| acc[a].norm().total_cmp(&acc[b].norm()))
            .unwrap_or(0);
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: (nf > 0).then(|| (worst, sim.pos[worst])),
            what: format!(
                "time step {dt:.3e} s fell below the floor {:.3e} s (max |a| = {max_acc:.3e} m/s², \
                 max c + |v| = {max_signal:.3e} m/s)",
                sim.params.dt_floor
            ),
            hint: "run.dt_floor, run.cfl, or the scene's speeds against material.c0",
        });
    }
    dt = dt.min(sim.dt_cap_time - sim.time).max(0.0);

    // 7. velocities (eq. 34), then density (eq. 29, 35) and positions (eq. 36)
    let kick = 0.5 * (sim.dt_prev + dt);
    {
        let acc = &sim.acc;
        sim.vel[..nf]
            .par_iter_mut()
            .with_min_len(ROW_BLOCK)
            .zip(acc)
            .for_each(|(v, a)| *v += a * kick);
    }
    {
        let (vel, rho) = (&sim.vel, &sim.rho);
        sim.drho[..nf]
            .par_iter_mut()
            .zip(&mut sim.vhat[..])
            .with_min_len(ROW_BLOCK)
            .enumerate()
            .for_each(|(i, (d, vh))| {
                let vi = vel[i];
                let (mut div, mut v) = (0.0, V2::zeros());
                for slot in nbrs.offsets[i]..nbrs.offsets[i + 1] {
                    let vj = vel[nbrs.indices[slot] as usize];
                    div += (vj - vi).dot(&sf.grad[slot]);
                    v += vj * sf.n[slot];
                }
                *d = -rho[i] * div;
                *vh = v;
            });
    }
    sim.rho[..nf]
        .par_iter_mut()
        .zip(&sim.drho[..nf])
        .with_min_len(ROW_BLOCK)
        .for_each(|(r, d)| *r += dt * d);
    sim.pos[..nf]
        .par_iter_mut()
        .zip(&sim.vhat[..nf])
        .with_min_len(ROW_BLOCK)
        .for_each(|(x, v)| *x += v * dt);
    if W::QUADRATURE || W::BOUNDARY_TERM {
        let (clearance, band) = (CLEARANCE * sim.params.dx, radius);
        let (walls, near) = (&sim.walls, &sim.near_wall);
        sim.wall_corrections += sim.pos[..nf]
            .par_iter_mut()
            .zip(&mut sim.vel[..nf])
            .zip(near)
            .with_min_len(ROW_BLOCK)
            .map(|((x, v), &near)| u64::from(near && walls.keep_clear(x, v, clearance, band)))
            .sum::<u64>();
    }
    sim.time += dt;
    sim.dt_prev = dt;
    sim.steps += 1;

    // checks: the lowest offending index, for any thread count
    let (lo, hi) = sim.params.domain;
    let (pos, vel, rho) = (&sim.pos, &sim.vel, &sim.rho);
    let bad = first_where(nf, |i| {
        !(rho[i].is_finite()
            && rho[i] > 0.0
            && pos[i].x.is_finite()
            && pos[i].y.is_finite()
            && vel[i].x.is_finite()
            && vel[i].y.is_finite())
    });
    if let Some(i) = bad {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: format!(
                "non-finite or non-positive state (ρ = {:e}, v = ({:e}, {:e}))",
                rho[i], vel[i].x, vel[i].y
            ),
            hint: "run.cfl (smaller), method.h_over_dx, material.c0",
        });
    }
    let out = first_where(nf, |i| {
        let p = pos[i];
        p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y
    });
    if let Some(i) = out {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, pos[i])),
            what: "particle left the domain".into(),
            hint: "run.domain, or the walls (is the fluid leaking through a wall?)",
        });
    }
    Ok(())
}

/// The artificial-viscosity pass of kernel K over the current state (v^{k−½} for fluid, the
/// wall values for wall nodes).
fn artificial_viscosity<K: Kernel>(sim: &Simulation, acc: &mut [V2]) {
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

/// Replaces the lumped accelerations f_i / M_i of the force pass by the solution of the chosen
/// mass matrix (eq. 30–31, [`crate::mass`]).
fn mass_matrix(sim: &mut Simulation) -> Result<(), StepError> {
    if sim.params.variant.mass == MassTreatment::Lumped {
        return Ok(()); // the force pass already divided by M_i
    }
    let nf = sim.n_fluid;
    let op = MassOperator {
        neighbours: &sim.nbrs,
        transpose: &sim.transpose,
        n: &sim.sf.n,
        quadrature_mass: &sim.body_weight,
        n_fluid: nf,
    };
    sim.row_mass.resize(nf, 0.0);
    sim.node_scratch.resize(sim.pos.len(), 0.0);
    op.row_sums(&mut sim.node_scratch, &mut sim.row_mass);
    if let Some(i) = (0..nf).find(|&i| sim.row_mass[i].is_nan() || sim.row_mass[i] <= 0.0) {
        return Err(StepError {
            step: sim.steps,
            time: sim.time,
            particle: Some((i, sim.pos[i])),
            what: format!("row-sum mass {:e} kg is not positive", sim.row_mass[i]),
            hint: "method.mass (\"lumped\" always works), method.h_over_dx",
        });
    }
    match sim.params.variant.mass {
        MassTreatment::Lumped => unreachable!("returned above"),
        MassTreatment::RowSum => {
            let (mass, row) = (&sim.mass, &sim.row_mass);
            sim.acc
                .par_iter_mut()
                .with_min_len(ROW_BLOCK)
                .enumerate()
                .for_each(|(i, a)| *a *= mass[i] / row[i]);
        }
        MassTreatment::Consistent => {
            sim.force.clear();
            sim.force
                .extend(sim.acc.iter().zip(&sim.mass).map(|(a, m)| a * *m));
            match solve_consistent(
                &op,
                &sim.force,
                &sim.row_mass,
                &mut sim.mass_solution,
                &mut sim.cg,
            ) {
                Ok(it) => sim.cg_iterations += it as u64,
                Err(residual) => {
                    return Err(StepError {
                        step: sim.steps,
                        time: sim.time,
                        particle: None,
                        what: format!(
                            "the consistent mass solve stopped at relative residual {residual:.2e}"
                        ),
                        hint: "method.mass (\"row_sum\" or \"lumped\")",
                    })
                }
            }
            sim.acc.copy_from_slice(&sim.mass_solution);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::reference_pressure;

    /// The limiter of the particle-wall correction: the mean where the row's pressure is
    /// uniform, zero where it reaches p = 0 (a free surface) or tension, in between otherwise,
    /// and never above the mean.
    #[test]
    fn reference_pressure_is_the_mean_when_uniform_and_zero_at_a_free_surface() {
        assert_eq!(reference_pressure(1.0e4, 1.0e4), 1.0e4);
        assert_eq!(reference_pressure(500.0, 0.0), 0.0);
        assert_eq!(reference_pressure(500.0, -20.0), 0.0);
        assert_eq!(reference_pressure(-10.0, -20.0), 0.0);
        // deep in a column: p varies by ±ρ g h around the mean, the reference stays within
        // (Δp)²/p̄ of the mean
        let (mean, least) = (9.8e3, 9.8e3 - 250.0);
        let r = reference_pressure(mean, least);
        assert!(least < r && r < mean);
        assert!((mean - r - 250.0 * 250.0 / mean).abs() <= 1e3 * f64::EPSILON * mean);
    }
}
