//! Channel flows between two no-slip walls at y = 0 and y = H, periodic in x: plane Poiseuille
//! flow driven by a body force g along x, u = g y (H − y)/(2ν) at steady state, and plane
//! Couette flow driven by the top wall sliding at U, u = U y/H. Both start from rest; the
//! start-up is the series solution of the diffusion equation u_t = ν u_yy with those boundary
//! conditions (separation of variables, sine modes sin(kπy/H) decaying as e^{−k²π²νt/H²}).

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, PeriodicSpec, RunSection, Scene,
    WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment};
use std::f64::consts::PI;

/// The channel's height H (m), density ρ₀ (kg/m³) and kinematic viscosity ν (m²/s).
pub const HEIGHT: f64 = 1.0;
pub const RHO0: f64 = 1.0;
pub const NU: f64 = 0.1;
/// The largest steady velocity of both flows (m/s): Re = U_max H/ν = 10.
pub const U_MAX: f64 = 1.0;
/// c₀ = 10 U_max.
pub const C0: f64 = 10.0 * U_MAX;
/// The period along x in lattice spacings (at least the two support radii the scene needs).
pub const PERIOD_DX: usize = 8;
/// Terms of the start-up series (the k-th decays as e^{−k²π²νt/H²}; k ≤ 200 leaves far less
/// than round-off at the times the study measures).
const SERIES_TERMS: usize = 200;

/// The error measure of `galsph compare` (Poiseuille flow, run to its settling time).
pub const MEASURES: &[(&str, &str)] = &[(
    "profile_l2",
    "L2 error of u(y) against the exact profile at the end over U_max (Poiseuille flow)",
)];

/// What the error measure does and does not say.
pub const ERROR_NOTE: &str = "The profile is taken at the settling time, when the start-up \
    series is within 1e-4 of the parabola: the error is the steady profile's, set by the \
    viscous term and the no-slip wall condition.";

/// Which channel flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// Body-force driven between walls at rest.
    Poiseuille,
    /// The top wall sliding at U_max, no body force.
    Couette,
}

/// One run of a channel flow.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct ChannelCase {
    pub flow: Channel,
    /// Particles across the channel (dx = H/n).
    pub n: usize,
    pub walls: WallTreatment,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub stabilisers: Stabilisation,
}

impl ChannelCase {
    /// Linear MLS, the cubic spline, the recommended scheme, dummy walls.
    pub fn new(flow: Channel, n: usize) -> Self {
        Self {
            flow,
            n,
            walls: WallTreatment::Dummy,
            kernel: KernelKind::CubicSpline,
            approximation: ApproxKind::MlsLinear,
            weighting: galsph::scene::defaults::weighting(),
            stabilisers: Stabilisation::recommended(),
        }
    }

    /// The case of `galsph compare`: Poiseuille flow with `n` particles across the channel.
    pub fn study(n: f64, d: &Discretisation) -> Self {
        Self {
            walls: d.walls,
            kernel: d.kernel,
            approximation: d.approximation,
            weighting: d.weighting,
            ..Self::new(Channel::Poiseuille, n.round() as usize)
        }
    }

    pub fn dx(&self) -> f64 {
        HEIGHT / self.n as f64
    }

    /// The body force along x (m/s²): g = 8 ν U_max/H² for Poiseuille flow, 0 for Couette.
    pub fn body_force(&self) -> f64 {
        match self.flow {
            Channel::Poiseuille => 8.0 * NU * U_MAX / (HEIGHT * HEIGHT),
            Channel::Couette => 0.0,
        }
    }

    /// The steady velocity u(y) (m/s).
    pub fn steady(&self, y: f64) -> f64 {
        match self.flow {
            Channel::Poiseuille => self.body_force() * y * (HEIGHT - y) / (2.0 * NU),
            Channel::Couette => U_MAX * y / HEIGHT,
        }
    }

    /// The start-up velocity u(y, t) from rest (m/s): the steady profile less its sine series,
    /// each mode decaying at k²π²ν/H².
    pub fn exact(&self, y: f64, t: f64) -> f64 {
        let mut u = self.steady(y);
        for k in 1..=SERIES_TERMS {
            let kf = k as f64;
            // the sine coefficients of the steady profile on (0, H)
            let b = match self.flow {
                Channel::Poiseuille if k % 2 == 1 => {
                    4.0 * self.body_force() * HEIGHT * HEIGHT / (NU * (kf * PI).powi(3))
                }
                Channel::Poiseuille => 0.0,
                Channel::Couette => 2.0 * U_MAX * if k % 2 == 1 { 1.0 } else { -1.0 } / (kf * PI),
            };
            u -= b * (kf * PI * y / HEIGHT).sin() * (-(kf * PI / HEIGHT).powi(2) * NU * t).exp();
        }
        u
    }

    /// The time by which the slowest start-up mode has decayed to 1e-4 of its start (s).
    pub fn settling_time(&self) -> f64 {
        (1e4f64).ln() * HEIGHT * HEIGHT / (PI * PI * NU)
    }

    /// The scene, run to `end_time` (s).
    pub fn scene(&self, end_time: f64) -> Scene {
        let dx = self.dx();
        let length = PERIOD_DX as f64 * dx;
        let run = RunSection {
            periodic: Some(PeriodicSpec {
                x: Some([0.0, length]),
                y: None,
            }),
            ..RunSection::new(end_time, end_time)
        };
        let method = self.stabilisers.apply(MethodSection {
            h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
            kernel: self.kernel,
            approximation: self.approximation,
            weighting: self.weighting,
            walls: self.walls,
            ..MethodSection::new(dx)
        });
        // walls past both ends of the period, so that the nodes inside it are the whole layer
        let reach = 4.0 * dx;
        let wall = |y: f64, fluid: Side, velocity: [f64; 2]| WallSpec {
            slip: Slip::NoSlip,
            velocity,
            ..WallSpec::polyline(vec![[-reach, y], [length + reach, y]], fluid)
        };
        let top_velocity = match self.flow {
            Channel::Poiseuille => [0.0, 0.0],
            Channel::Couette => [U_MAX, 0.0],
        };
        Scene::new(run, method, MaterialSection::new(RHO0, C0, RHO0 * NU))
            .with_gravity([self.body_force(), 0.0])
            .with_fluid(FluidRegion {
                initial_density: Some(InitialDensity::Reference),
                ..FluidRegion::rectangle([0.0, 0.0], [length, HEIGHT])
            })
            .with_wall(wall(0.0, Side::Left, [0.0, 0.0]))
            .with_wall(wall(HEIGHT, Side::Right, top_velocity))
    }

    /// The L2 error of the x velocity against u(y, t), relative to U_max, over the fluid
    /// particles (v is v^{k−½}: the exact profile is taken half a step back).
    pub fn profile_error(&self, sim: &Simulation) -> f64 {
        let t = sim.time - 0.5 * sim.dt_prev;
        let n = sim.n_fluid;
        let e: f64 = (0..n)
            .map(|i| (sim.vel[i].x - self.exact(sim.pos[i].y, t)).powi(2))
            .sum();
        (e / n as f64).sqrt() / U_MAX
    }
}

impl Case for ChannelCase {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene(end_time)
    }

    /// U_max, the steady profile's largest velocity.
    fn flow_speed(&self) -> f64 {
        U_MAX
    }

    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(Profile(self))
    }
}

/// The profile error at the end.
struct Profile<'a>(&'a ChannelCase);

impl Measurer for Profile<'_> {
    fn output(&mut self, _sim: &Simulation) {}

    fn finish(self: Box<Self>, sim: &Simulation, completed: bool) -> Measured {
        Measured {
            measures: if completed {
                vec![("profile_l2", self.0.profile_error(sim))]
            } else {
                Vec::new()
            },
            series: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The start-up series is 0 at t = 0 inside the channel (to its truncation) and the
    /// steady profile once settled; the steady profiles meet their wall conditions.
    #[test]
    fn the_series_starts_from_rest_and_settles_on_the_steady_profile() {
        for flow in [Channel::Poiseuille, Channel::Couette] {
            let case = ChannelCase::new(flow, 20);
            for k in 1..20 {
                let y = k as f64 / 20.0;
                // the truncated sine series of a profile with a jump (Couette at y = H)
                // converges as 1/K away from it: its error at t = 0 is below 2/(Kπ(H − y))
                let bound = 2.0 / (SERIES_TERMS as f64 * PI * (HEIGHT - y));
                assert!(case.exact(y, 0.0).abs() < bound, "{flow:?} {y}");
                let settled = case.exact(y, 3.0 * case.settling_time());
                assert!((settled - case.steady(y)).abs() < 1e-10, "{flow:?} {y}");
            }
            assert!(case.steady(0.0).abs() < 1e-15);
        }
        let p = ChannelCase::new(Channel::Poiseuille, 20);
        assert!((p.steady(0.5 * HEIGHT) - U_MAX).abs() < 1e-12);
        assert!(p.steady(HEIGHT).abs() < 1e-15);
    }
}
