//! Flows in rigid rotation, steady with exact solutions (issue #47): v = ω ẑ × x, no gravity,
//! R = 1 m, ω = 1 rad/s, c₀ = 10 ωR (ωR/c₀ = 0.1), inviscid.
//!
//! - **The free drop** ([`Flow::Drop`]): a circle of fluid held together by tension alone, no
//!   walls. Steady in the rotating frame: its radius and angular momentum are constant and
//!   p = ρ₀ω²(r² − R²)/2 ≤ 0 (the centripetal acceleration −ω²x is −∇p/ρ₀).
//! - **The tank** ([`Flow::Tank`]): the fluid fills a circular free-slip wall of radius R.
//!   Steady: L constant and p = ρ₀ω²r²/2 + const, rising to the wall.
//!
//! The pressures above are the incompressible flow's. The weakly compressible fluid's own
//! steady state, which the scheme discretises (eq. 16 with ρ a = −∇p), has dp/ρ = ω² r dr:
//! its enthalpy c₀²((ρ/ρ₀)^{γ−1} − 1)/(γ − 1) is ω²(r² − r₀²)/2, r₀ = R for the drop (p = 0 at
//! its surface) and 0 for the tank ([`RotationCase::exact_density`]); it differs from the
//! incompressible pressure by O((ωR/c₀)²). Both start from it (each particle's mass ρ dx²),
//! so that the steady state is the initial state and anything that moves is the scheme's. In
//! a turn T = 2π/ω an exact scheme changes neither L nor the kinetic energy.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::physics::Material;
use galsph::scene::{
    BoxSpec, FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene,
    WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallMirror, WallPressure, WallTreatment};
use galsph::Vector;
use serde::Serialize;
use std::f64::consts::PI;

/// Radius of the drop and of the tank (m).
pub const RADIUS: f64 = 1.0;
/// Angular velocity (rad/s).
pub const OMEGA: f64 = 1.0;
/// Density (kg/m³).
pub const RHO0: f64 = 1000.0;
/// Sound speed (m/s): ωR/c₀ = 0.1.
pub const C0: f64 = 10.0;
/// Turns of the runs of `galsph compare` and the study.
pub const TURNS: f64 = 3.0;

/// One turn (s).
pub fn period() -> f64 {
    2.0 * PI / OMEGA
}

/// The error measures of the drop, the first the default.
pub const DROP_MEASURES: &[(&str, &str)] = &[
    (
        "angular_momentum",
        "the worst |L(t) − L(0)| / L(0) per turn elapsed (a turn at least)",
    ),
    (
        "radius",
        "the worst |R(t) − R(0)| / dx, R = √(2⟨|x − x̄|²⟩) the second-moment radius",
    ),
    (
        "pressure",
        "the pressure's L2 error at the end over ρ₀ω²R²/2",
    ),
];

/// The error measures of the tank, the first the default.
pub const TANK_MEASURES: &[(&str, &str)] = &[
    (
        "angular_momentum",
        "the worst |L(t) − L(0)| / L(0) per turn elapsed (a turn at least)",
    ),
    (
        "pressure",
        "the pressure's L2 error at the end over ρ₀ω²R²/2, the mean of both removed",
    ),
    ("kinetic_energy", "|K(end) − K(0)| / K(0)"),
];

/// What the error measures do and do not say.
pub const ERROR_NOTE: &str = "A flow in rigid rotation is steady: every measure is zero for \
    an exact scheme, so each is the scheme's error alone, and none of them is a tuning target.";

/// Which rotating flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Flow {
    Drop,
    Tank,
}

impl Flow {
    pub fn name(self) -> &'static str {
        match self {
            Flow::Drop => "free rotating drop",
            Flow::Tank => "tank in rigid rotation",
        }
    }
}

/// A rotating flow at one resolution.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RotationCase {
    pub flow: Flow,
    /// R/dx.
    pub n: f64,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    pub walls: WallTreatment,
    pub stabilisers: Stabilisation,
    /// Whether the run keeps the energy budget (each stabiliser's work, the wall's work).
    pub energy_budget: bool,
    /// How the fluid velocity is carried to the tank's wall nodes, and the fluid acceleration
    /// its pressure extrapolation takes (the scene's defaults unless a variant says).
    pub wall_mirror: WallMirror,
    pub wall_pressure: WallPressure,
}

impl RotationCase {
    /// `flow` at R/dx = `n` with the discretisation `d` and the recommended scheme.
    pub fn study(flow: Flow, n: f64, d: &Discretisation) -> Self {
        Self {
            flow,
            n,
            approximation: d.approximation,
            weighting: d.weighting,
            kernel: d.kernel,
            walls: d.walls,
            stabilisers: Stabilisation::recommended(),
            energy_budget: false,
            wall_mirror: WallMirror::default(),
            wall_pressure: WallPressure::default(),
        }
    }

    pub fn dx(&self) -> f64 {
        RADIUS / self.n
    }

    /// The density of the weakly compressible steady state of `material` at distance `r`
    /// from the centre (kg/m³): ρ₀(1 + (γ − 1) ω²(r² − r₀²) / (2c₀²))^{1/(γ−1)}.
    pub fn exact_density(&self, material: &Material, r: f64) -> f64 {
        let r0 = match self.flow {
            Flow::Drop => RADIUS,
            Flow::Tank => 0.0,
        };
        let g = material.gamma;
        let c2 = g * material.kappa / material.rho0;
        let enthalpy = 0.5 * OMEGA * OMEGA * (r * r - r0 * r0);
        material.rho0 * (1.0 + (g - 1.0) * enthalpy / c2).powf(1.0 / (g - 1.0))
    }

    /// The pressure of that steady state (Pa), eq. 16 of [`Self::exact_density`].
    pub fn exact_pressure(&self, material: &Material, r: f64) -> f64 {
        material.pressure(self.exact_density(material, r))
    }

    /// The pressure scale ρ₀ω²R²/2 (Pa).
    pub fn pressure_scale() -> f64 {
        0.5 * RHO0 * (OMEGA * RADIUS).powi(2)
    }

    /// The scene, run to `end_time` (s) with outputs every `output_interval`.
    pub fn scene_with_outputs(&self, end_time: f64, output_interval: f64) -> Scene {
        let half = match self.flow {
            Flow::Drop => 4.0 * RADIUS,
            Flow::Tank => 1.5 * RADIUS,
        };
        let run = RunSection {
            domain: Some(BoxSpec {
                min: [-half, -half],
                max: [half, half],
            }),
            energy_budget: self.energy_budget,
            ..RunSection::new(end_time, output_interval)
        };
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            approximation: self.approximation,
            weighting: self.weighting,
            kernel: self.kernel,
            walls: self.walls,
            wall_mirror: self.wall_mirror,
            wall_pressure: self.wall_pressure,
            ..MethodSection::new(self.dx())
        });
        // the tank's lattice stops half a spacing inside its wall (a site on the wall line is
        // refused); the drop's surface is at R
        let fluid_radius = match self.flow {
            Flow::Drop => RADIUS,
            Flow::Tank => RADIUS - 0.5 * self.dx(),
        };
        let fluid = FluidRegion {
            initial_density: Some(InitialDensity::Reference),
            velocity_gradient: [[0.0, -OMEGA], [OMEGA, 0.0]],
            ..FluidRegion::circle([0.0, 0.0], fluid_radius)
        };
        let scene = Scene::new(run, method, MaterialSection::new(RHO0, C0, 0.0))
            .with_gravity([0.0, 0.0])
            .with_safeguards(self.stabilisers.safeguards())
            .with_fluid(fluid);
        match self.flow {
            Flow::Drop => scene,
            Flow::Tank => scene.with_wall(
                WallSpec::circle([0.0, 0.0], RADIUS, Side::Inside).with_slip(Slip::FreeSlip),
            ),
        }
    }
}

impl Case for RotationCase {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene_with_outputs(end_time, period() / 8.0)
    }

    fn flow_speed(&self) -> f64 {
        OMEGA * RADIUS
    }

    fn measurer(&self, start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(RotationMeasurer {
            case: *self,
            history: vec![State::of(start)],
        })
    }

    fn initial_state(&self, sim: &mut Simulation) -> Result<(), String> {
        let m = sim.params.material;
        let dx = self.dx();
        for i in 0..sim.n_fluid {
            sim.rho[i] = self.exact_density(&m, sim.pos[i].norm());
            if sim.rho[i].is_nan() || sim.rho[i] <= 0.0 {
                return Err(format!(
                    "no density holds the rotation at r = {} m (c₀ too small for ωR)",
                    sim.pos[i].norm()
                ));
            }
            sim.mass[i] = sim.rho[i] * dx * dx;
        }
        Ok(())
    }
}

/// What a rotating flow's state is measured by.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct State {
    /// s
    pub time: f64,
    /// Angular momentum about the centre of mass (kg m²/s per m of depth).
    pub angular_momentum: f64,
    /// Kinetic energy (J/m).
    pub kinetic: f64,
    /// The second-moment radius √(2⟨|x − x̄|²⟩) (m), the radius of a uniform disc.
    pub radius: f64,
    /// The largest distance of a fluid particle from the centre (m).
    pub max_radius: f64,
    /// The pressure's L2 error over ρ₀ω²R²/2 (the tank's with both means removed).
    pub pressure_error: f64,
}

impl State {
    /// The state of `sim` (its fluid particles).
    pub fn of(sim: &Simulation) -> Self {
        let n = sim.n_fluid;
        let (pos, vel, mass) = (&sim.pos[..n], &sim.vel[..n], &sim.mass[..n]);
        let total: f64 = mass.iter().sum();
        let centre = pos
            .iter()
            .zip(mass)
            .fold(Vector::<2>::zeros(), |a, (x, m)| a + x * *m)
            / total;
        let drift = vel
            .iter()
            .zip(mass)
            .fold(Vector::<2>::zeros(), |a, (v, m)| a + v * *m)
            / total;
        let (mut l, mut k, mut r2, mut rmax) = (0.0, 0.0, 0.0, 0.0f64);
        for i in 0..n {
            let (d, u) = (pos[i] - centre, vel[i] - drift);
            l += mass[i] * d.perp(&u);
            k += 0.5 * mass[i] * vel[i].norm_squared();
            r2 += mass[i] * d.norm_squared();
            rmax = rmax.max(pos[i].norm());
        }
        Self {
            time: sim.time,
            angular_momentum: l,
            kinetic: k,
            radius: (2.0 * r2 / total).sqrt(),
            max_radius: rmax,
            pressure_error: f64::NAN,
        }
    }
}

/// The drifts of `states` from the first: the worst |L(t) − L(0)| / L(0) per turn elapsed (a
/// turn at least), and the worst |R(t) − R(0)| in units of `dx`.
pub fn worst_drifts(states: &[State], dx: f64) -> (f64, f64) {
    let Some(start) = states.first() else {
        return (f64::NAN, f64::NAN);
    };
    states.iter().fold((0.0f64, 0.0f64), |(l, r), s| {
        let dl = (s.angular_momentum - start.angular_momentum).abs() / start.angular_momentum.abs();
        (
            l.max(dl / (s.time / period()).max(1.0)),
            r.max((s.radius - start.radius).abs() / dx),
        )
    })
}

/// The measurer of a rotating flow: the state at every output.
struct RotationMeasurer {
    case: RotationCase,
    history: Vec<State>,
}

/// The pressure's L2 error of `sim` against `case`'s exact pressure, over ρ₀ω²R²/2; for the
/// tank with the mean of each removed (its constant is the fluid's mass's, not the flow's).
pub fn pressure_error(case: &RotationCase, sim: &Simulation) -> f64 {
    let n = sim.n_fluid;
    let p = sim.pressures();
    let exact: Vec<f64> = (0..n)
        .map(|i| case.exact_pressure(&sim.params.material, sim.pos[i].norm()))
        .collect();
    let (mean_p, mean_e) = match case.flow {
        Flow::Drop => (0.0, 0.0),
        Flow::Tank => (
            p[..n].iter().sum::<f64>() / n as f64,
            exact.iter().sum::<f64>() / n as f64,
        ),
    };
    let sq: f64 = (0..n)
        .map(|i| ((p[i] - mean_p) - (exact[i] - mean_e)).powi(2))
        .sum();
    (sq / n as f64).sqrt() / RotationCase::pressure_scale()
}

impl Measurer for RotationMeasurer {
    fn output(&mut self, sim: &Simulation) {
        let mut s = State::of(sim);
        s.pressure_error = pressure_error(&self.case, sim);
        self.history.push(s);
    }

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let end = pressure_error(&self.case, sim);
        let (l_per_turn, radius_dx) = worst_drifts(&self.history, self.case.dx());
        let k0 = self.history[0].kinetic;
        let measures = match self.case.flow {
            Flow::Drop => vec![
                ("angular_momentum", l_per_turn),
                ("radius", radius_dx),
                ("pressure", end),
            ],
            Flow::Tank => {
                let k = State::of(sim).kinetic;
                vec![
                    ("angular_momentum", l_per_turn),
                    ("pressure", end),
                    ("kinetic_energy", (k - k0).abs() / k0),
                ]
            }
        };
        Measured {
            measures,
            series: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// At t = 0 the exact pressure's force balances the centripetal acceleration −ω²x: the
    /// Galerkin pressure force (the paper's scheme, nothing else acting) of the interior
    /// particles, more than two kernel supports from the surface or the wall, is −ω²x to an
    /// error that falls under refinement. A start with the wrong pressure (p = 0, or the
    /// wrong sign) misses it by ω²R, and one with the incompressible pressure by 1.6e-3 ω²R
    /// at every resolution (the O((ωR/c₀)²) difference of the two steady states).
    #[test]
    fn the_exact_pressure_holds_the_rotation_at_t0() {
        let d = Discretisation {
            approximation: ApproxKind::MlsLinear,
            weighting: WeightingKind::Volume,
            kernel: KernelKind::CubicSpline,
            walls: WallTreatment::Dummy,
        };
        for flow in [Flow::Drop, Flow::Tank] {
            let errors: Vec<f64> = [10.0, 20.0]
                .iter()
                .map(|&n| {
                    let case = RotationCase {
                        stabilisers: Stabilisation::paper(),
                        ..RotationCase::study(flow, n, &d)
                    };
                    let mut sim = case.scene(1.0).build().unwrap();
                    case.initial_state(&mut sim).unwrap();
                    let a = sim.accelerations().unwrap();
                    let support = 2.0 * sim.params.h;
                    let interior: Vec<usize> = (0..sim.n_fluid)
                        .filter(|&i| sim.pos[i].norm() < RADIUS - 2.0 * support)
                        .collect();
                    let sq: f64 = interior
                        .iter()
                        .map(|&i| (a[i] + sim.pos[i] * OMEGA * OMEGA).norm_squared())
                        .sum();
                    (sq / interior.len() as f64).sqrt() / (OMEGA * OMEGA * RADIUS)
                })
                .collect();
            // measured: 3.9e-5 and 1.45e-5 (order 1.4) for both flows
            assert!(
                errors[1] < 0.5 * errors[0] && errors[1] < 1e-4,
                "{flow:?}: rms |a + ω²x| / ω²R = {errors:?}"
            );
        }
    }
}
