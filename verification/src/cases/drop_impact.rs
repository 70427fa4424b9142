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

use crate::cases::Stabilisers;
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::{CubicSpline, KernelKind, ScaledKernel};
use galsph::mass::MassTreatment;
use galsph::neighbours::CellGrid;
use galsph::scene::{
    BoxSpec, FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene,
    WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip};
use galsph::Vector;
use rayon::prelude::*;

type V2 = Vector<2>;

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
    pub stabilisers: Stabilisers,
}

/// D/dx of the paper's 5 539 particles in this geometry.
pub const PAPER_RESOLUTION: f64 = 25.0;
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
            stabilisers: Stabilisers::recommended(),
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
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            kernel: self.kernel,
            approximation: self.approximation,
            weighting: self.weighting,
            mass: self.mass,
            ..MethodSection::new(self.dx())
        });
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

/// The fluid indicator c(x) = Σ_j V_j W(|x − x_j|, h) of a set of particles (the Shepard
/// denominator with the cubic spline at h = 1.3 dx, whatever the run's kernel, so that every
/// variant is measured alike): ≈ 1 inside the fluid, ≈ ½ at a flat free surface, below 0.3 at an
/// isolated particle, so its ½ level is a free-surface line that ignores single splashed
/// particles.
pub struct Indicator {
    kernel: ScaledKernel<CubicSpline, 2>,
    grid: CellGrid<2>,
    volume: Vec<f64>,
    /// The box c can be non-zero in: the particles' box grown by the support radius (m).
    bounds: (V2, V2),
}

/// The free-surface level of [`Indicator`].
pub const SURFACE_LEVEL: f64 = 0.5;

impl Indicator {
    /// The indicator of the particles `pos` with volumes `vol` at spacing dx.
    pub fn new(pos: &[V2], vol: &[f64], dx: f64) -> Self {
        let kernel = ScaledKernel::new(1.3 * dx);
        let radius = kernel.radius();
        let (mut lo, mut hi) = (V2::repeat(f64::INFINITY), V2::repeat(f64::NEG_INFINITY));
        for p in pos {
            (lo, hi) = (lo.inf(p), hi.sup(p));
        }
        if pos.is_empty() {
            (lo, hi) = (V2::zeros(), V2::zeros());
        }
        Self {
            kernel,
            grid: CellGrid::new(pos, radius),
            volume: vol.to_vec(),
            bounds: (lo.add_scalar(-radius), hi.add_scalar(radius)),
        }
    }

    /// c(x).
    pub fn value(&self, x: &V2) -> f64 {
        let mut c = 0.0;
        self.grid.for_each_within(x, self.kernel.radius(), |j, xj| {
            c += self.volume[j as usize] * self.kernel.value(&(x - xj));
        });
        c
    }

    /// The box the indicator can be non-zero in (m).
    pub fn bounds(&self) -> (V2, V2) {
        self.bounds
    }

    /// The highest y on the vertical line x where c ≥ ½, scanned from the top at step `dy`
    /// and refined by bisection to dy/64; None if the line never enters the fluid.
    pub fn top_along(&self, x: f64, dy: f64) -> Option<f64> {
        let (lo, hi) = self.bounds();
        let mut y = hi.y;
        let inside = |y: f64| self.value(&V2::new(x, y)) >= SURFACE_LEVEL;
        while y > lo.y {
            if inside(y - dy) {
                let (mut a, mut b) = (y - dy, y); // a inside, b outside
                for _ in 0..6 {
                    let m = 0.5 * (a + b);
                    if inside(m) {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                return Some(0.5 * (a + b));
            }
            y -= dy;
        }
        None
    }

    /// The ½-level line of c on a grid of spacing `step` (m), by marching squares: segments
    /// (m), with each crossing placed by linear interpolation along its cell edge.
    pub fn outline(&self, step: f64) -> Vec<[(f64, f64); 2]> {
        let (lo, hi) = self.bounds();
        let nx = ((hi.x - lo.x) / step).ceil() as usize + 1;
        let ny = ((hi.y - lo.y) / step).ceil() as usize + 1;
        let at = |i: usize, j: usize| V2::new(lo.x + i as f64 * step, lo.y + j as f64 * step);
        let values: Vec<f64> = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| (i, j)))
            .map(|(i, j)| self.value(&at(i, j)) - SURFACE_LEVEL)
            .collect();
        let v = |i: usize, j: usize| values[j * nx + i];
        let cross = |a: V2, b: V2, fa: f64, fb: f64| {
            let t = fa / (fa - fb);
            let p = a + (b - a) * t;
            (p.x, p.y)
        };
        let mut segments = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                // corners counter-clockwise from the lower left, and the edges between them
                let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
                let f = c.map(|(a, b)| v(a, b));
                let p = c.map(|(a, b)| at(a, b));
                let mut points = Vec::new();
                for e in 0..4 {
                    let (a, b) = (e, (e + 1) % 4);
                    if (f[a] >= 0.0) != (f[b] >= 0.0) {
                        points.push(cross(p[a], p[b], f[a], f[b]));
                    }
                }
                match points.len() {
                    2 => segments.push([points[0], points[1]]),
                    // a saddle: pair the crossings by the centre's sign
                    4 => {
                        let centre = f.iter().sum::<f64>() >= 0.0;
                        if centre == (f[0] >= 0.0) {
                            segments.push([points[0], points[3]]);
                            segments.push([points[1], points[2]]);
                        } else {
                            segments.push([points[0], points[1]]);
                            segments.push([points[2], points[3]]);
                        }
                    }
                    _ => {}
                }
            }
        }
        segments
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

    /// On a lattice block the indicator's ½ level lies within a tenth of dx of the block's
    /// edge (the lattice sites sit dx/2 inside it), and its outline closes around the block.
    #[test]
    fn the_indicator_finds_a_flat_surface() {
        let dx = 0.01;
        let pos: Vec<V2> = (0..40)
            .flat_map(|j| {
                (0..40).map(move |i| V2::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx))
            })
            .collect();
        let vol = vec![dx * dx; pos.len()];
        let c = Indicator::new(&pos, &vol, dx);
        assert!((c.value(&V2::new(0.2, 0.2)) - 1.0).abs() < 0.02);
        let top = c.top_along(0.2, 0.25 * dx).unwrap();
        assert!((top - 0.4).abs() < 0.1 * dx, "top at {top}");
        let segments = c.outline(0.5 * dx);
        // its length is the block's perimeter, to within the corners' rounding
        let length: f64 = segments
            .iter()
            .map(|[a, b]| ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt())
            .sum();
        assert!((length / 1.6 - 1.0).abs() < 0.03, "outline length {length}");
        // an isolated particle has no outline
        let one = Indicator::new(&[V2::new(1.0, 1.0)], &[dx * dx], dx);
        assert!(one.outline(0.5 * dx).is_empty() && one.top_along(1.0, 0.25 * dx).is_none());
    }
}
