//! Hydrostatic column: water of depth H at rest in an open tank of width L, densities from
//! eq. 17, gravity on from t = 0. Exact solution p = ρ₀g(H − z), v = 0.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene, WallSpec};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment};

/// The error measures, the first the default.
pub const MEASURES: &[(&str, &str)] = &[("l2_pressure", "L2 pressure error over ρ₀gH at the end")];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "The exact pressure does not depend on c₀; the error here is the \
    discretisation's (the free surface's quadrature error and the particle-scale modes the \
    stabilisers damp).";

/// Parameters of the case (SI).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ColumnCase {
    /// Depth H (m).
    pub depth: f64,
    /// Tank width L (m).
    pub width: f64,
    /// H/dx.
    pub resolution: usize,
    pub rho0: f64,
    pub g: f64,
    /// c₀ = 10·√(gH) by default (m/s).
    pub c0: f64,
    pub approximation: ApproxKind,
    /// The MLS weighting (the scene's default, W_V, unless a study sets it).
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    pub walls: WallTreatment,
    /// The stabilisers and the wall clearance.
    pub stabilisers: Stabilisation,
    /// The mass matrix (eq. 30–31; lumped unless a study's variant row sets it).
    pub mass: MassTreatment,
}

impl ColumnCase {
    /// The configuration: H = 1 m, L = 1 m, ρ₀ = 1000 kg/m³, g = 9.81 m/s², γ = 7,
    /// c₀ = 10√(gH), inviscid, free-slip walls, the recommended stabilisers.
    pub fn standard(
        resolution: usize,
        approximation: ApproxKind,
        kernel: KernelKind,
        walls: WallTreatment,
    ) -> Self {
        Self {
            depth: 1.0,
            width: 1.0,
            resolution,
            rho0: 1000.0,
            g: 9.81,
            c0: 10.0 * (9.81f64 * 1.0).sqrt(),
            approximation,
            weighting: galsph::scene::defaults::WEIGHTING,
            kernel,
            walls,
            stabilisers: Stabilisation::recommended(),
            mass: MassTreatment::Lumped,
        }
    }

    pub fn dx(&self) -> f64 {
        self.depth / self.resolution as f64
    }

    /// The simulation at t = 0.
    pub fn build(&self) -> Simulation {
        self.scene().build().expect("the column scene is valid")
    }

    /// The scene of the case (its end time is the schedule's, not the scene's).
    pub fn scene(&self) -> Scene {
        let method = self.stabilisers.apply(
            MethodSection {
                h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
                kernel: self.kernel,
                approximation: self.approximation,
                weighting: self.weighting,
                walls: self.walls,
                ..MethodSection::new(self.dx())
            }
            .with_mass(self.mass),
        );
        let (w, d, top) = (self.width, self.depth, 1.5 * self.depth);
        Scene::new(
            RunSection::new(1.0, 1.0),
            method,
            MaterialSection::new(self.rho0, self.c0, 0.0),
        )
        .with_gravity([0.0, -self.g])
        .with_safeguards(self.stabilisers.safeguards())
        .with_fluid(FluidRegion {
            surface_level: Some(d),
            ..FluidRegion::rectangle([0.0, 0.0], [w, d])
        })
        .with_wall(
            WallSpec::polyline(vec![[0.0, top], [0.0, 0.0], [w, 0.0], [w, top]], Side::Left)
                .with_slip(Slip::FreeSlip),
        )
    }
}

/// The fluid's kinetic energy per unit mass over g·H, Σ ½ M_i |v_i|² / (Σ M_i g H): the
/// column's [`ColumnMetrics::kinetic_per_mass_over_gh`] ([`measure`] takes it from here), cheap
/// enough for every step.
pub fn kinetic_per_mass_over_gh(case: &ColumnCase, sim: &Simulation) -> f64 {
    let fluid = 0..sim.n_fluid;
    let kin: f64 = fluid
        .clone()
        .map(|i| 0.5 * sim.mass[i] * sim.vel[i].norm_squared())
        .sum();
    let mass: f64 = sim.mass[fluid].iter().sum();
    kin / mass / (case.g * case.depth)
}

/// Metrics of a column state (pressures relative to ρ₀gH).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ColumnMetrics {
    pub time: f64,
    pub step: u64,
    pub l2_pressure: f64,
    pub linf_pressure: f64,
    /// The same over particles more than 2h from the walls and the initial surface.
    pub l2_pressure_interior: f64,
    pub linf_pressure_interior: f64,
    /// Kinetic energy per unit mass over g·H.
    pub kinetic_per_mass_over_gh: f64,
    /// Highest fluid particle now minus at t = 0, over H.
    pub surface_drift: f64,
    /// Bottom pressure from the lowest row, extrapolated to z = 0, over (weight / width).
    pub bottom_pressure_ratio: f64,
    /// Fluid particles outside the tank (behind a wall).
    pub penetrations: usize,
    /// Total fluid mass (kg/m).
    pub mass: f64,
}

/// Measures `sim` against the exact hydrostatic profile; `top0` is the initial highest z.
pub fn measure(case: &ColumnCase, sim: &Simulation, top0: f64) -> ColumnMetrics {
    let n = sim.n_fluid;
    let p = sim.pressures();
    let scale = case.rho0 * case.g * case.depth;
    let two_h = 2.0 * sim.params.h;
    let (mut e2, mut n2, mut emax, mut ei2, mut ni2, mut eimax) =
        (0.0, 0.0, 0.0f64, 0.0, 0.0, 0.0f64);
    let (mut mass, mut top) = (0.0, f64::NEG_INFINITY);
    let (mut bottom_sum, mut bottom_n) = (0.0, 0usize);
    let mut penetrations = 0;
    let dx = case.dx();
    #[allow(clippy::needless_range_loop)] // i indexes positions, velocities, masses and p
    for i in 0..n {
        let x = sim.pos[i];
        let exact = case.rho0 * case.g * (case.depth - x.y);
        let e = p[i] - exact;
        e2 += e * e;
        n2 += exact * exact;
        emax = emax.max(e.abs());
        let interior =
            x.x > two_h && x.x < case.width - two_h && x.y > two_h && x.y < case.depth - two_h;
        if interior {
            ei2 += e * e;
            ni2 += exact * exact;
            eimax = eimax.max(e.abs());
        }
        mass += sim.mass[i];
        top = top.max(x.y);
        if x.y < dx {
            bottom_sum += p[i] + case.rho0 * case.g * x.y;
            bottom_n += 1;
        }
        if x.x < 0.0 || x.x > case.width || x.y < 0.0 {
            penetrations += 1;
        }
    }
    let weight_per_width = mass * case.g / case.width;
    ColumnMetrics {
        time: sim.time,
        step: sim.steps,
        l2_pressure: (e2 / n2).sqrt(),
        linf_pressure: emax / scale,
        l2_pressure_interior: (ei2 / ni2.max(f64::MIN_POSITIVE)).sqrt(),
        linf_pressure_interior: eimax / scale,
        kinetic_per_mass_over_gh: kinetic_per_mass_over_gh(case, sim),
        surface_drift: (top - top0) / case.depth,
        bottom_pressure_ratio: if bottom_n > 0 {
            bottom_sum / bottom_n as f64 / weight_per_width
        } else {
            f64::NAN
        },
        penetrations,
        mass,
    }
}

impl ColumnCase {
    /// The case of the stability map and `galsph compare` at H/dx = `resolution`.
    pub fn study(resolution: f64, d: &Discretisation) -> Self {
        ColumnCase {
            weighting: d.weighting,
            ..ColumnCase::standard(
                resolution.round() as usize,
                d.approximation,
                d.kernel,
                d.walls,
            )
        }
    }
}

impl Case for ColumnCase {
    fn scene(&self, _end_time: f64) -> Scene {
        self.scene()
    }

    /// √(gH), the shallow-water wave speed of the column.
    fn flow_speed(&self) -> f64 {
        (self.g * self.depth).sqrt()
    }

    fn measurer(&self, start: &Simulation) -> Box<dyn Measurer + '_> {
        let top0 = start.pos[..start.n_fluid]
            .iter()
            .map(|p| p.y)
            .fold(f64::NEG_INFINITY, f64::max);
        Box::new(Pressure { case: self, top0 })
    }
}

/// The pressure against the exact profile at the end.
struct Pressure<'a> {
    case: &'a ColumnCase,
    top0: f64,
}

impl Measurer for Pressure<'_> {
    fn output(&mut self, _sim: &Simulation) {}

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let m = measure(self.case, sim, self.top0);
        Measured {
            measures: vec![("l2_pressure", m.l2_pressure)],
            series: Vec::new(),
        }
    }
}
