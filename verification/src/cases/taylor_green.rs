//! The Taylor–Green vortex on the unit periodic square: u = −U e^{−8π²t/Re} cos 2πx sin 2πy,
//! v = U e^{−8π²t/Re} sin 2πx cos 2πy, p = −¼ρU² e^{−16π²t/Re}(cos 4πx + cos 4πy), an exact
//! solution of the incompressible Navier–Stokes equations (eq. 14–15 with ∇·v = 0). The
//! kinetic energy decays as e^{−16π²t/Re}, by viscosity alone: what a scheme's stabilisers add
//! to that decay is their numerical dissipation.

use crate::cases::Stabilisation;
use galsph::approx::ApproxKind;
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

/// One run of the vortex.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct TaylorGreen {
    /// Particles per period (dx = 1/n m).
    pub n: usize,
    /// Re = UL/ν.
    pub reynolds: f64,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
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
            stabilisers: Stabilisation::recommended(),
            jitter: 0.0,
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
    }
}
