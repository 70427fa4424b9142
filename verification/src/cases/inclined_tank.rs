//! Water at rest in a tank with one inclined side (issue #47): a vertical wall at x = 0, a flat
//! bottom of length B, and a free-slip side rising from (B, 0) at angle θ to the horizontal (a
//! sloping beach or dam face), water of depth H under gravity, every scene default (eq. 17's
//! densities, dummy walls). The exact solution is rest, p = ρ₀g(H − y), whatever θ.
//!
//! The inclined side is not aligned with the particle lattice: the lattice sites inside the
//! fluid (those at least dx/2 from it, normal to it, as the axis-aligned walls' are) stop at
//! distances from it between dx/2 and about 3dx/2 that vary along it, and the dummy nodes
//! behind it are mirrored across it, so the fluid next to it is not the lattice the axis-aligned
//! walls see. Nothing relaxes the particles to the wall before t = 0 (no scene option does
//! yet): what the run shows is what a user's scene gets.
//!
//! H = 0.5 m, B = 0.5 m, ρ₀ = 1000 kg/m³, g = 9.81 m/s², c₀ = 10 √(gH), inviscid.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene, WallSpec};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment};
use serde::Serialize;

/// Water depth H (m).
pub const DEPTH: f64 = 0.5;
/// Length of the flat bottom B (m).
pub const BOTTOM: f64 = 0.5;
/// Density (kg/m³).
pub const RHO0: f64 = 1000.0;
/// Gravity (m/s²).
pub const G: f64 = 9.81;
/// The simulated time of the study's runs (s).
pub const END_TIME: f64 = 10.0;

/// The error measures, the first the default.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "kinetic_energy",
        "the largest KE/(M g H) over the run's outputs (0 at rest)",
    ),
    (
        "pressure",
        "the pressure's L2 error at the end over ρ₀gH, against ρ₀g(H − y)",
    ),
    (
        "penetrations",
        "fluid particle-steps behind a wall over the run (counted before any correction)",
    ),
];

/// What the error measures do and do not say.
pub const ERROR_NOTE: &str = "Water at rest is an exact solution at every angle: every \
    measure is zero for an exact scheme, so each is the scheme's error next to a wall that is \
    not aligned with the lattice, and none of them is a tuning target.";

/// A tank with an inclined side at one resolution and angle.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct InclinedTank {
    /// The inclined side's angle to the horizontal (degrees, in (0, 90]).
    pub angle_deg: f64,
    /// H/dx.
    pub n: f64,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    pub walls: WallTreatment,
    pub stabilisers: Stabilisation,
    /// Whether the run keeps the energy budget.
    pub energy_budget: bool,
}

impl InclinedTank {
    /// The tank at `angle_deg` and H/dx = `n` with discretisation `d` and the recommended
    /// scheme.
    pub fn study(angle_deg: f64, n: f64, d: &Discretisation) -> Self {
        Self {
            angle_deg,
            n,
            approximation: d.approximation,
            weighting: d.weighting,
            kernel: d.kernel,
            walls: d.walls,
            stabilisers: Stabilisation::recommended(),
            energy_budget: false,
        }
    }

    pub fn dx(&self) -> f64 {
        DEPTH / self.n
    }

    /// c₀ = 10 √(gH) (m/s).
    pub fn c0() -> f64 {
        10.0 * (G * DEPTH).sqrt()
    }

    /// The horizontal run of the inclined side over a rise of `y` (m).
    fn run_over(&self, y: f64) -> f64 {
        y / self.angle_deg.to_radians().tan()
    }

    /// The scene, run to `end_time` (s) with outputs every `output_interval`.
    pub fn scene_with_outputs(&self, end_time: f64, output_interval: f64) -> Scene {
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            approximation: self.approximation,
            weighting: self.weighting,
            kernel: self.kernel,
            walls: self.walls,
            ..MethodSection::new(self.dx())
        });
        let run = RunSection {
            energy_budget: self.energy_budget,
            ..RunSection::new(end_time, output_interval)
        };
        // the fluid's sloping edge half a spacing inside the wall, normal to it, less a
        // round-off margin, so that the sites at dx/2 from it count as inside (the axis-aligned
        // walls' sites are dx/2 from them, and at 90° this tank is their column) and none
        // lies on the wall line (the scene refuses one)
        let inset = (0.5 - 1e-9) * self.dx() / self.angle_deg.to_radians().sin();
        Scene::new(run, method, MaterialSection::new(RHO0, Self::c0(), 0.0))
            .with_gravity([0.0, -G])
            .with_safeguards(self.stabilisers.safeguards())
            .with_fluid(FluidRegion {
                surface_level: Some(DEPTH),
                ..FluidRegion::polygon(vec![
                    [0.0, 0.0],
                    [BOTTOM - inset, 0.0],
                    [BOTTOM - inset + self.run_over(DEPTH), DEPTH],
                    [0.0, DEPTH],
                ])
            })
            .with_wall(
                WallSpec::polyline(
                    self.wall_points().iter().map(|p| [p.0, p.1]).collect(),
                    Side::Left,
                )
                .with_slip(Slip::FreeSlip),
            )
    }

    /// The wall's polyline (m): down the vertical wall, along the bottom, up the inclined
    /// side, each side 1.5 H high.
    pub fn wall_points(&self) -> Vec<(f64, f64)> {
        let top = 1.5 * DEPTH;
        vec![
            (0.0, top),
            (0.0, 0.0),
            (BOTTOM, 0.0),
            (BOTTOM + self.run_over(top), top),
        ]
    }
}

/// KE/(M g H) of the fluid.
pub fn kinetic_over_mgh(sim: &Simulation) -> f64 {
    let n = sim.n_fluid;
    let (mut k, mut m) = (0.0, 0.0);
    for i in 0..n {
        k += 0.5 * sim.mass[i] * sim.vel[i].norm_squared();
        m += sim.mass[i];
    }
    k / (m * G * DEPTH)
}

/// The pressure's L2 error over ρ₀gH against ρ₀g(H − y), over the fluid particles.
pub fn pressure_error(sim: &Simulation) -> f64 {
    let n = sim.n_fluid;
    let p = sim.pressures();
    let sq: f64 = (0..n)
        .map(|i| (p[i] - RHO0 * G * (DEPTH - sim.pos[i].y)).powi(2))
        .sum();
    (sq / n as f64).sqrt() / (RHO0 * G * DEPTH)
}

impl Case for InclinedTank {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene_with_outputs(end_time, 0.05)
    }

    /// √(gH), the shallow-water wave speed.
    fn flow_speed(&self) -> f64 {
        (G * DEPTH).sqrt()
    }

    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(RestMeasurer { peak: 0.0 })
    }
}

/// The measurer: the largest KE/(M g H) at the outputs.
struct RestMeasurer {
    peak: f64,
}

impl Measurer for RestMeasurer {
    fn output(&mut self, sim: &Simulation) {
        self.peak = self.peak.max(kinetic_over_mgh(sim));
    }

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        Measured {
            measures: vec![
                ("kinetic_energy", self.peak),
                ("pressure", pressure_error(sim)),
                ("penetrations", sim.counters().penetrations as f64),
            ],
            series: Vec::new(),
        }
    }
}
