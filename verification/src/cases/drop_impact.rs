//! The paper's fluid–fluid impact (§4, Figures 1–3): a circular drop of water falls at 2 m/s
//! onto a mass of water at rest, ρ₀ = 1000 kg/m³, μ = 0.5 Pa·s, 5 539 particles in all. The
//! paper's Figure 1 (the dimensions) is not available; the geometry here is a reconstruction
//! consistent with its text, every number with its reason in `references/drop_impact/README.md`.
//!
//! By default the pool has free surfaces all round and there is no gravity: the paper says the
//! example shows the method "in the absence of boundary distortions", and a pool without walls
//! under gravity would fall freely, which in its own frame is the same flow without gravity. The
//! other reading, a pool in a tank under gravity, is the option [`Pool::Tank`].
//!
//! There is no exact solution; the study measures conservation budgets, shape metrics
//! ([`measure`]) and their self-convergence.

pub use crate::cases::indicator::{Indicator, SURFACE_LEVEL};
use crate::cases::{Case, Discretisation, Measurer, Series, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::{
    BoxSpec, FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene,
    WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip};
use rayon::prelude::*;

/// How the pool is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Pool {
    /// Free surfaces all round, no gravity (the default).
    Free,
    /// Floor and side walls at the pool's edges (dummy particles, free slip), g = 9.81 m/s².
    Tank,
}

/// Parameters of the case (SI).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ImpactCase {
    /// Drop diameter D (m).
    pub diameter: f64,
    /// Drop speed U (m/s), downwards.
    pub speed: f64,
    /// Gap between the drop's lowest point and the pool's surface at t = 0 (m).
    pub gap: f64,
    /// Pool width and depth (m); the undisturbed surface is y = 0, the pool centred on x = 0.
    pub pool_width: f64,
    pub pool_depth: f64,
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Dynamic viscosity (Pa·s).
    pub mu: f64,
    /// D/dx.
    pub resolution: f64,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub mass: MassTreatment,
    pub pool: Pool,
    pub stabilisers: Stabilisation,
}

/// D/dx of the paper's 5 539 particles in this geometry.
pub const PAPER_RESOLUTION: f64 = 25.0;
/// The end of the runs (s): 10 ms past the paper's detail at 0.0396 s, when the crater has
/// opened (the fluid on the axis falls below the undisturbed surface at about 0.04 s).
pub const END_TIME: f64 = 0.05;

/// The error measures, the first the default: each against the variant's finest run.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "drop_penetration",
        "RMS difference of the drop's penetration to the variant's finest run over the \
         outputs, over D",
    ),
    (
        "crater_depth",
        "RMS difference of the crater depth to the variant's finest run over the outputs, \
         over D",
    ),
    (
        "crown_height",
        "RMS difference of the crown height to the variant's finest run over the outputs, \
         over D",
    ),
];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "There is no exact or experimental reference: the error is each \
    run's difference to the same variant's finest run (RMS over the outputs, over the drop's \
    diameter D), which is the reference and has no error of its own, so a line has one point \
    fewer than the resolutions, and its order is that of the difference between runs. A \
    variant can converge to the wrong answer: compare the variants' finest runs in \
    metrics.json (`series`) too. `--measure crater_depth` and `--measure crown_height` are \
    the other measures.";
/// The time of the paper's Figure 3 (s).
pub const DETAIL_TIME: f64 = 0.0396;

impl ImpactCase {
    /// The reconstruction: D = 0.05 m, U = 2 m/s, gap 0.2 D (impact at t = 5 ms), pool
    /// 4.8 D × 1.68 D, c₀ = 20 m/s (10 U), at D/dx = `resolution`, linear MLS (W_V), cubic
    /// spline, lumped masses, free pool, the recommended stabilisers.
    pub fn paper(resolution: f64) -> Self {
        let d = 0.05;
        Self {
            diameter: d,
            speed: 2.0,
            gap: 0.2 * d,
            pool_width: 4.8 * d,
            pool_depth: 1.68 * d,
            rho0: 1000.0,
            c0: 20.0,
            mu: 0.5,
            resolution,
            kernel: KernelKind::CubicSpline,
            approximation: ApproxKind::MlsLinear,
            weighting: WeightingKind::Volume,
            mass: MassTreatment::Lumped,
            pool: Pool::Free,
            stabilisers: Stabilisation::recommended(),
        }
    }

    pub fn dx(&self) -> f64 {
        self.diameter / self.resolution
    }

    /// The time the drop reaches the undisturbed surface at its initial speed (s).
    pub fn impact_time(&self) -> f64 {
        self.gap / self.speed
    }

    /// The scene (its end time is the schedule's, not the scene's). The drop is the first
    /// fluid region, so its particles come first ([`ImpactCase::drop_particles`]).
    pub fn scene(&self) -> Scene {
        let (w, depth, r) = (self.pool_width, self.pool_depth, 0.5 * self.diameter);
        let run = RunSection {
            domain: Some(BoxSpec {
                min: [-2.0 * w, -depth - w],
                max: [2.0 * w, w],
            }),
            energy_budget: true,
            ..RunSection::new(1.0, 1.0)
        };
        let method = self.stabilisers.apply(
            MethodSection {
                h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
                kernel: self.kernel,
                approximation: self.approximation,
                weighting: self.weighting,
                ..MethodSection::new(self.dx())
            }
            .with_mass(self.mass),
        );
        let drop = FluidRegion {
            initial_density: Some(InitialDensity::Reference),
            velocity: [0.0, -self.speed],
            ..FluidRegion::circle([0.0, self.gap + r], r)
        };
        let pool = FluidRegion::rectangle([-0.5 * w, -depth], [0.5 * w, 0.0]);
        let scene = Scene::new(
            run,
            method,
            MaterialSection::new(self.rho0, self.c0, self.mu),
        )
        .with_safeguards(self.stabilisers.safeguards())
        .with_fluid(drop)
        .with_fluid(pool);
        match self.pool {
            Pool::Free => scene.with_gravity([0.0, 0.0]),
            Pool::Tank => {
                let (x, top) = (0.5 * w, 2.0 * self.diameter);
                scene.with_gravity([0.0, -9.81]).with_wall(
                    WallSpec::polyline(
                        vec![[-x, top], [-x, -depth], [x, -depth], [x, top]],
                        Side::Left,
                    )
                    .with_slip(Slip::FreeSlip),
                )
            }
        }
    }

    /// Why the scene refuses this case, if it does.
    pub fn refusal(&self) -> Option<String> {
        self.scene().validate().err().map(|e| e.to_string())
    }

    /// The number of drop particles (the first ones) of the built scene.
    pub fn drop_particles(&self) -> usize {
        let only_drop = Scene {
            fluids: vec![self.scene().fluids[0].clone()],
            ..self.scene()
        };
        only_drop
            .build()
            .map(|s| s.n_fluid)
            .expect("the drop scene is valid")
    }

    /// The simulation at t = 0.
    pub fn build(&self) -> Simulation {
        self.scene().build().expect("the impact scene is valid")
    }
}

/// Shape metrics of one state (m; depths positive below the undisturbed surface y = 0).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct ImpactShape {
    pub time: f64,
    /// Depth of the free surface on the axis below y = 0: the top of the fluid indicator's
    /// ½ level on x = 0 (0 while the fluid on the axis still reaches above y = 0).
    pub crater_depth: f64,
    /// Height of the pool fluid's ½ level above y = 0, the highest point of its indicator
    /// over the pool's width (the crown, or splash; single splashed particles do not count).
    pub crown_height: f64,
    /// Depth of the drop's lowest particle below y = 0 (negative before the impact).
    pub drop_penetration: f64,
}

/// Measures the shape of `sim`'s state, the first `n_drop` fluid particles being the drop.
pub fn measure(case: &ImpactCase, sim: &Simulation, n_drop: usize) -> ImpactShape {
    let nf = sim.n_fluid;
    let dx = case.dx();
    let vol: Vec<f64> = (0..nf).map(|i| sim.mass[i] / sim.rho[i]).collect();
    let all = Indicator::new(&sim.pos[..nf], &vol, dx);
    let pool = Indicator::new(&sim.pos[n_drop..nf], &vol[n_drop..], dx);
    let step = 0.25 * dx;
    let crater = all.top_along(0.0, step).map_or(0.0, |y| (-y).max(0.0));
    // the crown: the highest ½ level of the pool's indicator on vertical lines across the pool
    let half = 0.5 * case.pool_width + case.diameter;
    let lines = (2.0 * half / (0.5 * dx)).ceil() as usize;
    let crown = (0..=lines)
        .into_par_iter()
        .filter_map(|k| pool.top_along(-half + k as f64 * 0.5 * dx, step))
        .reduce(|| f64::NEG_INFINITY, f64::max);
    let lowest = sim.pos[..n_drop]
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    ImpactShape {
        time: sim.time,
        crater_depth: crater,
        crown_height: crown,
        drop_penetration: -lowest,
    }
}

/// The fluid's free-surface outline of `sim`'s state (segments, m): the ½ level of the fluid
/// indicator, on a grid of dx/2.
pub fn outline(case: &ImpactCase, sim: &Simulation) -> Vec<[(f64, f64); 2]> {
    let nf = sim.n_fluid;
    let vol: Vec<f64> = (0..nf).map(|i| sim.mass[i] / sim.rho[i]).collect();
    Indicator::new(&sim.pos[..nf], &vol, case.dx()).outline(0.5 * case.dx())
}

impl ImpactCase {
    /// The case of the stability map and `galsph compare` at D/dx = `resolution`: the
    /// reconstruction of the paper's parameters.
    pub fn study(resolution: f64, d: &Discretisation) -> Self {
        ImpactCase {
            approximation: d.approximation,
            weighting: d.weighting,
            kernel: d.kernel,
            ..ImpactCase::paper(resolution)
        }
    }
}

impl Case for ImpactCase {
    fn scene(&self, _end_time: f64) -> Scene {
        self.scene()
    }

    /// The drop's impact speed.
    fn flow_speed(&self) -> f64 {
        self.speed
    }

    /// The drop's penetration, the crater depth and the crown height over D.
    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        let n_drop = self.drop_particles();
        Box::new(Series::new(move |sim: &Simulation| {
            let m = measure(self, sim, n_drop);
            [m.drop_penetration, m.crater_depth, m.crown_height].map(|x| x / self.diameter)
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's resolution gives its 5 539 particles within 1 %, and the drop comes first.
    #[test]
    fn the_paper_resolution_has_the_papers_particle_count() {
        let case = ImpactCase::paper(PAPER_RESOLUTION);
        let sim = case.build();
        let n = sim.n_fluid as f64;
        assert!((n / 5539.0 - 1.0).abs() < 0.01, "{n} particles");
        let n_drop = case.drop_particles();
        assert!(sim.pos[..n_drop].iter().all(|p| p.y > 0.0));
        assert!(sim.pos[n_drop..sim.n_fluid].iter().all(|p| p.y < 0.0));
        assert_eq!(sim.n_walls(), 0);
    }

    /// The example scene file is the case at the paper's resolution: the same particles, the
    /// same state, the same parameters.
    #[test]
    fn the_scene_file_is_the_case() {
        let file =
            galsph::scene::Scene::from_toml(include_str!("../../../scenes/drop_impact.toml"))
                .unwrap()
                .build()
                .unwrap();
        let case = ImpactCase::paper(PAPER_RESOLUTION).build();
        assert_eq!(file.pos, case.pos);
        assert_eq!(file.vel, case.vel);
        assert_eq!(file.rho, case.rho);
        assert_eq!(file.mass, case.mass);
        assert_eq!(format!("{:?}", file.params), format!("{:?}", case.params));
    }
}
