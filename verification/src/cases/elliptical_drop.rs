//! Monaghan's (1994) elliptical drop: a circular drop of radius R without gravity or walls,
//! initial velocity v = (−A₀x, A₀y). The exact solution is an affine flow: the drop stays an
//! ellipse with semi-axes a (along x) and b = R²/a, x(t) = (a/R)x₀, y(t) = (b/R)y₀, with
//! da/dt = −A a, dA/dt = A²(a⁴ − R⁴)/(a⁴ + R⁴), a(0) = R, A(0) = A₀.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::{
    BoxSpec, FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene,
};
use galsph::simulation::Simulation;
use galsph::Vector;

/// The end of the runs (s): t = 0.0076 s, the time of Monaghan's (1994) figure.
pub const END_TIME: f64 = 0.0076;

/// The error measures, the first the default.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "b_moments",
        "relative error of b (second moments) at the end",
    ),
    (
        "b_extreme",
        "relative error of b (extreme particle) at the end",
    ),
];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "The error is a magnitude: one that changes sign as the \
    resolution changes can be small at one resolution by chance, so read a variant's line, not \
    one point.";

/// Parameters of the case (SI).
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct DropCase {
    /// Drop radius R (m).
    pub radius: f64,
    /// Initial stretching rate A₀ (1/s).
    pub a0: f64,
    pub rho0: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    pub dx: f64,
    pub h_over_dx: f64,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub mass: MassTreatment,
    /// Start from the exact pressure p = ρ₀A₀²(R² − r²)/2 (with the matching Tait density)
    /// instead of p = 0.
    pub exact_initial_pressure: bool,
    /// The stabilisers (no walls: the wall clearance plays no part).
    pub stabilisers: Stabilisation,
}

impl DropCase {
    /// The configuration: R = 1 m, A₀ = 100 1/s, ρ₀ = 1000 kg/m³, c₀ = 1400 m/s, the
    /// recommended stabilisers.
    pub fn monaghan(dx: f64, approximation: ApproxKind, weighting: WeightingKind) -> Self {
        Self {
            radius: 1.0,
            a0: 100.0,
            rho0: 1000.0,
            c0: 1400.0,
            dx,
            h_over_dx: crate::cases::h_over_dx(KernelKind::CubicSpline, approximation),
            approximation,
            weighting,
            mass: MassTreatment::Lumped,
            exact_initial_pressure: false,
            stabilisers: Stabilisation::recommended(),
        }
    }

    /// The scene of the case (run to `end_time`, s).
    pub fn scene(&self, end_time: f64) -> Scene {
        let (lo, hi) = (-10.0 * self.radius, 10.0 * self.radius);
        let run = RunSection {
            domain: Some(BoxSpec {
                min: [lo, lo],
                max: [hi, hi],
            }),
            ..RunSection::new(end_time, end_time)
        };
        let method = self.stabilisers.apply(
            MethodSection {
                h_over_dx: self.h_over_dx,
                approximation: self.approximation,
                weighting: self.weighting,
                ..MethodSection::new(self.dx)
            }
            .with_mass(self.mass),
        );
        let drop = FluidRegion {
            initial_density: Some(InitialDensity::Reference),
            velocity_gradient: [[-self.a0, 0.0], [0.0, self.a0]],
            ..FluidRegion::circle([0.0, 0.0], self.radius)
        };
        Scene::new(run, method, MaterialSection::new(self.rho0, self.c0, 0.0))
            .with_gravity([0.0, 0.0])
            .with_fluid(drop)
    }

    /// Why the scene refuses this case (a combination it does not run), if it does.
    pub fn refusal(&self) -> Option<String> {
        self.scene(1.0).validate().err().map(|e| e.to_string())
    }

    /// The simulation at t = 0.
    pub fn build(&self, end_time: f64) -> Simulation {
        let mut sim = self
            .scene(end_time)
            .build()
            .expect("the drop scene is valid");
        if self.exact_initial_pressure {
            let m = sim.params.material;
            for i in 0..sim.n_fluid {
                let r2 = sim.pos[i].norm_squared();
                let p = 0.5 * self.rho0 * self.a0 * self.a0 * (self.radius.powi(2) - r2);
                sim.rho[i] = m.density(p).expect("positive pressure");
                sim.mass[i] = sim.rho[i] * self.dx * self.dx;
            }
        }
        sim
    }
}

/// (a, b, A) of the exact solution at time t, by classical RK4 with `steps` steps on
/// da/dt = −A a, db/dt = A b, dA/dt = A²(a⁴ − R⁴)/(a⁴ + R⁴). b is integrated on its own, so
/// a·b = R² (incompressibility) is a check of the integration, not an identity.
pub fn exact_axes(radius: f64, a0: f64, t: f64, steps: usize) -> (f64, f64, f64) {
    let r4 = radius.powi(4);
    let f = |y: [f64; 3]| {
        let [a, b, big_a] = y;
        [
            -big_a * a,
            big_a * b,
            big_a * big_a * (a.powi(4) - r4) / (a.powi(4) + r4),
        ]
    };
    let dt = t / steps as f64;
    let mut y = [radius, radius, a0];
    let axpy =
        |y: [f64; 3], k: [f64; 3], h: f64| [y[0] + h * k[0], y[1] + h * k[1], y[2] + h * k[2]];
    for _ in 0..steps {
        let k1 = f(y);
        let k2 = f(axpy(y, k1, 0.5 * dt));
        let k3 = f(axpy(y, k2, 0.5 * dt));
        let k4 = f(axpy(y, k3, dt));
        for c in 0..3 {
            y[c] += dt / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
    }
    (y[0], y[1], y[2])
}

/// Metrics of a drop state against the exact solution; lengths in m, position errors in dx.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct DropMetrics {
    pub time: f64,
    pub a_exact: f64,
    pub b_exact: f64,
    /// Semi-axes from the second moments, R·√(⟨x²⟩/⟨x₀²⟩): exact for the exact affine flow of
    /// the same particles (removes the lattice's own moment error).
    pub a_moments: f64,
    pub b_moments: f64,
    /// Semi-axes from the extreme particles, R·max|y|/max|y₀|.
    pub a_extreme: f64,
    pub b_extreme: f64,
    /// Raw measures: 2√⟨y²⟩ and max|y| (the latter is short of b by about dx/2 on a lattice).
    pub b_moments_raw: f64,
    pub b_extreme_raw: f64,
    pub rel_err_b_moments: f64,
    pub rel_err_b_extreme: f64,
    pub rel_err_a_moments: f64,
    /// rms and max distance of the particles from their exact positions, in units of dx (a
    /// Lagrangian measure: with particle shifting the particles are not material points, and
    /// this measures the shift as much as the flow).
    pub rms_position_error_dx: f64,
    pub max_position_error_dx: f64,
    /// rms of |v_i − v(x_i)| over A₀R, with the exact velocity field v(x) = (−A x, A y) at the
    /// particles' positions (an Eulerian measure, valid with or without shifting).
    pub rms_velocity_error: f64,
}

/// Measures `sim` (positions `pos`) against the exact flow of the initial positions `x0`.
pub fn measure(case: &DropCase, x0: &[Vector<2>], sim: &Simulation) -> DropMetrics {
    let n = sim.n_fluid;
    let pos = &sim.pos[..n];
    let (a, b, big_a) = exact_axes(case.radius, case.a0, sim.time, 20_000);
    let mean =
        |f: &dyn Fn(&Vector<2>) -> f64, p: &[Vector<2>]| p.iter().map(f).sum::<f64>() / n as f64;
    let cx = mean(&|p| p.x, pos);
    let cy = mean(&|p| p.y, pos);
    let mxx = mean(&|p| (p.x - cx).powi(2), pos);
    let myy = mean(&|p| (p.y - cy).powi(2), pos);
    let mxx0 = mean(&|p| p.x * p.x, x0);
    let myy0 = mean(&|p| p.y * p.y, x0);
    let r = case.radius;
    let a_m = r * (mxx / mxx0).sqrt();
    let b_m = r * (myy / myy0).sqrt();
    let max_abs = |p: &[Vector<2>], k: usize| p.iter().map(|q| q[k].abs()).fold(0.0, f64::max);
    let a_e = r * max_abs(pos, 0) / max_abs(x0, 0);
    let b_e = r * max_abs(pos, 1) / max_abs(x0, 1);
    let (mut s2, mut emax, mut v2) = (0.0f64, 0.0f64, 0.0f64);
    for (p, v) in pos.iter().zip(&sim.vel[..n]) {
        v2 += (v - Vector::<2>::new(-big_a * p.x, big_a * p.y)).norm_squared();
    }
    for (p, q) in pos.iter().zip(x0) {
        let exact = Vector::<2>::new(a / r * q.x, b / r * q.y);
        let e = (p - exact).norm();
        s2 += e * e;
        emax = emax.max(e);
    }
    DropMetrics {
        time: sim.time,
        a_exact: a,
        b_exact: b,
        a_moments: a_m,
        b_moments: b_m,
        a_extreme: a_e,
        b_extreme: b_e,
        b_moments_raw: 2.0 * myy.sqrt(),
        b_extreme_raw: max_abs(pos, 1),
        rel_err_b_moments: (b_m - b).abs() / b,
        rel_err_b_extreme: (b_e - b).abs() / b,
        rel_err_a_moments: (a_m - a).abs() / a,
        rms_position_error_dx: (s2 / n as f64).sqrt() / case.dx,
        max_position_error_dx: emax / case.dx,
        rms_velocity_error: (v2 / n as f64).sqrt() / (case.a0 * r),
    }
}

impl DropCase {
    /// The case of the stability map and `galsph compare` at dx = `resolution` (m); the
    /// kernel is the scene's, set by the caller.
    pub fn study(resolution: f64, d: &Discretisation) -> Self {
        Self::monaghan(resolution, d.approximation, d.weighting)
    }
}

impl Case for DropCase {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene(end_time)
    }

    /// A₀R, the initial speed at the drop's rim.
    fn flow_speed(&self) -> f64 {
        self.a0 * self.radius
    }

    fn measurer(&self, start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(Semiaxis {
            case: self,
            x0: start.pos[..start.n_fluid].to_vec(),
        })
    }
}

/// The semi-axis b against the exact solution at the end.
struct Semiaxis<'a> {
    case: &'a DropCase,
    x0: Vec<Vector<2>>,
}

impl Measurer for Semiaxis<'_> {
    fn output(&mut self, _sim: &Simulation) {}

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let m = measure(self.case, &self.x0, sim);
        Measured {
            measures: vec![
                ("b_moments", m.rel_err_b_moments),
                ("b_extreme", m.rel_err_b_extreme),
            ],
            series: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_solution_matches_monaghans_value_and_conserves_area() {
        let (a, b, _) = exact_axes(1.0, 100.0, 0.0076, 20_000);
        // Monaghan (1994): b = 1.9445 m at t = 0.0076 s (quoted to 4 decimals)
        assert!((b - 1.9445).abs() < 5e-5, "b = {b}");
        // incompressible: a·b = R², to the integration's accuracy
        assert!((a * b - 1.0).abs() < 1e-12, "a·b = {}", a * b);
        // fourth order: 10 times fewer steps still agree to ~1e-4·(dt A)^4
        let (_, b_coarse, _) = exact_axes(1.0, 100.0, 0.0076, 2_000);
        assert!((b - b_coarse).abs() < 1e-9, "{b} vs {b_coarse}");
    }
}
