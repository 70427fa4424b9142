//! The Taylor–Green vortex on the unit periodic square: u = −U e^{−8π²t/Re} cos 2πx sin 2πy,
//! v = U e^{−8π²t/Re} sin 2πx cos 2πy, p = −¼ρU² e^{−16π²t/Re}(cos 4πx + cos 4πy), an exact
//! solution of the incompressible Navier–Stokes equations (eq. 14–15 with ∇·v = 0). The
//! kinetic energy decays as e^{−16π²t/Re}, by viscosity alone: what a scheme's stabilisers add
//! to that decay is their numerical dissipation.

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use crate::report::slope;
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, Mode, PeriodicSpec, RunSection,
    Scene,
};
use galsph::simulation::Simulation;
use galsph::Vector;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The flow speed U (m/s), the period L (m) and the density ρ₀ (kg/m³).
pub const U: f64 = 1.0;
pub const RHO0: f64 = 1.0;
/// c₀ = 10 U (the issue's, Ma = 0.1).
pub const C0: f64 = 10.0 * U;

/// `galsph compare`'s Reynolds number and end time (s): the study's convergence runs.
pub const COMPARE_REYNOLDS: f64 = 100.0;
pub const COMPARE_END: f64 = 2.0;

/// The error measures of `galsph compare`, the first the default.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "decay_rate",
        "relative error of the kinetic energy's decay rate (least squares of ln KE over the \
         outputs)",
    ),
    (
        "l1_velocity",
        "L1 error of the speed |v| at the end over the mean exact speed (PySPH's measure)",
    ),
    (
        "l2_velocity",
        "L2 velocity error at the end over the exact amplitude",
    ),
];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "The decay-rate error is a magnitude: a scheme whose numerical \
    dissipation offsets another error (a too slow decay from a coarse viscous term) can be \
    small at one resolution by chance, so read a variant's line, not one point.";

/// One run of the vortex.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct TaylorGreen {
    /// Particles per period (dx = 1/n m).
    pub n: usize,
    /// Re = UL/ν.
    pub reynolds: f64,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub stabilisers: Stabilisation,
    /// The region's jitter (a fraction of dx; 0: the lattice).
    pub jitter: f64,
}

impl TaylorGreen {
    /// The recommended scheme on the lattice with linear MLS and the cubic spline.
    pub fn new(n: usize, reynolds: f64) -> Self {
        Self {
            n,
            reynolds,
            kernel: KernelKind::CubicSpline,
            approximation: ApproxKind::MlsLinear,
            weighting: galsph::scene::defaults::weighting(),
            stabilisers: Stabilisation::recommended(),
            jitter: 0.0,
        }
    }

    /// The case of `galsph compare` with `n` particles per period (Re = 100).
    pub fn study(n: f64, d: &Discretisation) -> Self {
        Self {
            kernel: d.kernel,
            approximation: d.approximation,
            weighting: d.weighting,
            ..Self::new(n.round() as usize, COMPARE_REYNOLDS)
        }
    }

    pub fn dx(&self) -> f64 {
        1.0 / self.n as f64
    }

    /// The exact velocity decay rate 8π²/Re (1/s); the kinetic energy's is twice it.
    pub fn decay_rate(&self) -> f64 {
        8.0 * PI * PI / self.reynolds
    }

    /// The exact velocity at x, time t.
    pub fn exact_velocity(&self, x: Vector<2>, t: f64) -> Vector<2> {
        let f = U * (-self.decay_rate() * t).exp();
        Vector::<2>::new(
            -f * (TAU * x.x).cos() * (TAU * x.y).sin(),
            f * (TAU * x.x).sin() * (TAU * x.y).cos(),
        )
    }

    /// The scene, run to `end_time` (s): the velocity as two sine modes (cos a sin b =
    /// ½[sin(a + b) − sin(a − b)]), the exact pressure as two cosine modes, the densities from it
    /// by eq. 16.
    pub fn scene(&self, end_time: f64) -> Scene {
        let run = RunSection {
            periodic: Some(PeriodicSpec {
                x: Some([0.0, 1.0]),
                y: Some([0.0, 1.0]),
            }),
            ..RunSection::new(end_time, end_time)
        };
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            kernel: self.kernel,
            approximation: self.approximation,
            weighting: self.weighting,
            ..MethodSection::new(self.dx())
        });
        let velocity = |k: [f64; 2], a: [f64; 2]| Mode {
            wavevector: k,
            velocity: a.map(|c| c * U),
            ..Default::default()
        };
        let pressure = |k: [f64; 2]| Mode {
            wavevector: k,
            phase: FRAC_PI_2,
            pressure: -0.25 * RHO0 * U * U,
            ..Default::default()
        };
        let modes = vec![
            velocity([TAU, TAU], [-0.5, 0.5]),
            velocity([TAU, -TAU], [0.5, 0.5]),
            pressure([2.0 * TAU, 0.0]),
            pressure([0.0, 2.0 * TAU]),
        ];
        let nu = U / self.reynolds;
        Scene::new(run, method, MaterialSection::new(RHO0, C0, RHO0 * nu))
            .with_gravity([0.0, 0.0])
            .with_fluid(FluidRegion {
                initial_density: Some(InitialDensity::Reference),
                modes,
                jitter: self.jitter,
                jitter_seed: 1,
                ..FluidRegion::rectangle([0.0, 0.0], [1.0, 1.0])
            })
    }

    /// The kinetic energy ½ Σ M|v|² (J per metre of depth).
    pub fn kinetic(sim: &Simulation) -> f64 {
        (0..sim.n_fluid)
            .map(|i| 0.5 * sim.mass[i] * sim.vel[i].norm_squared())
            .sum()
    }

    /// The L2 velocity error against the exact field at the particles, relative to the exact
    /// amplitude U e^{−8π²t/Re}: √(Σ M|v − v_e|² / Σ M) / (U e^{−8π²t/Re}). The leap-frog's v
    /// is v^{k−½}, so the exact field is taken half a step back.
    pub fn velocity_error(&self, sim: &Simulation) -> f64 {
        let t = sim.time - 0.5 * sim.dt_prev;
        let (mut e, mut m) = (0.0, 0.0);
        for i in 0..sim.n_fluid {
            e += sim.mass[i] * (sim.vel[i] - self.exact_velocity(sim.pos[i], t)).norm_squared();
            m += sim.mass[i];
        }
        (e / m).sqrt() / (U * (-self.decay_rate() * t).exp())
    }

    /// PySPH's L1 error of the speed (its `taylor_green` example's post-processing): the mean
    /// over the particles of ||v| − |v_e|| over the mean |v_e|, v_e half a step back.
    pub fn speed_l1_error(&self, sim: &Simulation) -> f64 {
        let t = sim.time - 0.5 * sim.dt_prev;
        let (mut e, mut m) = (0.0, 0.0);
        for i in 0..sim.n_fluid {
            let exact = self.exact_velocity(sim.pos[i], t).norm();
            e += (sim.vel[i].norm() - exact).abs();
            m += exact;
        }
        e / m
    }
}

/// PySPH 1.0b2's runs of its own `taylor_green` example (Re = 100, to t = 2 s, one thread),
/// measured with galsph's decay rate and PySPH's L1 error by `benchmarks/peers/pysph/measure.py`
/// (provenance in `references/taylor_green/README.md`), embedded at compile time.
const PYSPH: &str = include_str!("../../../references/taylor_green/pysph_1.0b2.csv");

/// One PySPH run of the vortex.
#[derive(Clone, Debug, serde::Serialize)]
pub struct PeerRun {
    /// "edac", "tvf" or "wcsph".
    pub scheme: String,
    /// Particles per period.
    pub nx: usize,
    pub particles: usize,
    pub steps: usize,
    /// |λ − λ_exact|/λ_exact of the kinetic energy's decay rate, and the signed value.
    pub decay_rate_error: f64,
    pub signed_decay_rate_error: f64,
    /// PySPH's L1 speed error at t = 2 s.
    pub l1_velocity: f64,
    /// PySPH's own 'Run took' (s), without its setup.
    pub wall_seconds: f64,
}

/// PySPH's runs of the vortex ([`PYSPH`]).
pub fn pysph_runs() -> Vec<PeerRun> {
    PYSPH
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').map(str::trim).collect();
            let num = |k: usize| -> f64 { f[k].parse().expect("a number in pysph_1.0b2.csv") };
            PeerRun {
                scheme: f[0].to_string(),
                nx: num(1) as usize,
                particles: num(2) as usize,
                steps: num(3) as usize,
                decay_rate_error: num(4),
                signed_decay_rate_error: num(5),
                l1_velocity: num(6),
                wall_seconds: num(7),
            }
        })
        .collect()
}

/// The kinetic-energy decay rate (1/s) of `kinetic`, (t, KE) samples: the least-squares slope
/// of −ln KE over the samples after t = 0.
pub fn fitted_decay_rate(kinetic: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = kinetic
        .iter()
        .filter(|(t, k)| *t > 0.0 && *k > 0.0 && k.is_finite())
        .map(|&(t, k)| (t, k.ln()))
        .collect();
    -slope(&pts)
}

impl Case for TaylorGreen {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene(end_time)
    }

    /// U, the vortex's amplitude at t = 0.
    fn flow_speed(&self) -> f64 {
        U
    }

    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(Decay {
            case: self,
            kinetic: Vec::new(),
        })
    }
}

/// The kinetic energy at every output; the decay rate and the velocity errors at the end.
struct Decay<'a> {
    case: &'a TaylorGreen,
    kinetic: Vec<(f64, f64)>,
}

impl Measurer for Decay<'_> {
    fn output(&mut self, sim: &Simulation) {
        self.kinetic.push((sim.time, TaylorGreen::kinetic(sim)));
    }

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let exact = 2.0 * self.case.decay_rate();
        let rate = fitted_decay_rate(&self.kinetic);
        Measured {
            measures: vec![
                ("decay_rate", ((rate - exact) / exact).abs()),
                ("l1_velocity", self.case.speed_l1_error(sim)),
                ("l2_velocity", self.case.velocity_error(sim)),
            ],
            series: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene's modes give the exact field at t = 0 at every particle, and the pressure
    /// modes the exact pressure through the densities (eq. 16 inverted).
    #[test]
    fn the_initial_state_is_the_exact_field() {
        let case = TaylorGreen::new(16, 100.0);
        let sim = case.scene(1.0).build().unwrap();
        let m = sim.params.material;
        for i in 0..sim.n_fluid {
            let x = sim.pos[i];
            let v = case.exact_velocity(x, 0.0);
            assert!((sim.vel[i] - v).norm() <= 8.0 * f64::EPSILON, "{i}");
            let p = -0.25 * RHO0 * U * U * ((2.0 * TAU * x.x).cos() + (2.0 * TAU * x.y).cos());
            let scale = RHO0 * C0 * C0;
            assert!(
                (m.pressure(sim.rho[i]) - p).abs() <= 100.0 * f64::EPSILON * scale,
                "{i}"
            );
        }
        assert_eq!(sim.n_fluid, 256);
        // the exact field has no error in either measure
        assert!(case.speed_l1_error(&sim) <= 16.0 * f64::EPSILON);
        assert!(case.velocity_error(&sim) <= 16.0 * f64::EPSILON);
    }

    /// The fitted rate is that of an exact exponential (to round-off of the fit), and moves
    /// with a sample that is off it.
    #[test]
    fn the_fitted_decay_rate_is_the_exponential_rate() {
        let rate = 16.0 * PI * PI / 100.0;
        let mut samples: Vec<(f64, f64)> = (0..=20)
            .map(|k| {
                let t = 0.1 * k as f64;
                (t, 0.25 * (-rate * t).exp())
            })
            .collect();
        let fitted = fitted_decay_rate(&samples);
        assert!(
            (fitted - rate).abs() <= 64.0 * f64::EPSILON * rate,
            "{fitted}"
        );
        samples[20].1 *= 1.1;
        assert!(fitted_decay_rate(&samples) < rate - 1e-3);
    }

    /// PySPH's runs are read from the reference file, one per scheme and resolution.
    #[test]
    fn the_pysph_reference_has_each_scheme_at_each_resolution() {
        let runs = pysph_runs();
        for scheme in ["edac", "tvf", "wcsph"] {
            for nx in [20, 40, 80] {
                let r: Vec<&PeerRun> = runs
                    .iter()
                    .filter(|r| r.scheme == scheme && r.nx == nx)
                    .collect();
                assert_eq!(r.len(), 1, "{scheme} nx = {nx}");
                assert_eq!(r[0].particles, nx * nx);
                assert_eq!(r[0].decay_rate_error, r[0].signed_decay_rate_error.abs());
            }
        }
    }
}
