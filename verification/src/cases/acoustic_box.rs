//! Standing acoustic waves in a box: x ∈ [0, L] between free-slip walls, periodic across the
//! box (y, a period of [`WIDTH_CELLS`] spacings, so that the mode is one-dimensional and the
//! box thin), no gravity, inviscid. The initial state is at rest with the pressure
//! p = ε ρ₀ c₀² cos(k x), k = nπ/L (the densities from it by eq. 16 inverted), whose linear
//! solution p = ε ρ₀ c₀² cos(k x) cos(c₀ k t) oscillates at ω = c₀ k.
//!
//! The lattice analysis ([`predicted_ratio`]): on the regular lattice the Galerkin gradient of
//! eq. 29 and 32 acts on a Fourier mode as multiplication by Ĝ(k) = Σ_j ∂N_j/∂x(x_i) sin(k
//! (x_j − x_i)) and the interpolation as N̂(k) = Σ_j N_j(x_i) cos(k (x_j − x_i)). The lumped
//! masses then give ω_h = c₀ Ĝ, the consistent matrix m = Nᵀ Q N the symbol M N̂², the mixed
//! mass M((1 − α) + α N̂²) and the row sums, on a regular lattice, M again, so
//! ω_h / (c₀ k) = Ĝ / (k √((1 − α) + α N̂²)). The leap-frog (eq. 34) then turns ω_h into
//! ω_Δt = (2/Δt) asin(ω_h Δt / 2). Symmetric SPH's gradient symbol is its kernel sum
//! Σ_j V_j ∂W(x_i − x_j)/∂x_i sin(k (x_j − x_i)).

use crate::cases::{Measured, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::{
    BoxSpec, FluidRegion, MaterialSection, MethodSection, Mode, PeriodicSpec, RunSection, Scene,
    WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip};
use galsph::{
    with_approx, with_kernel, Approximation, CellGrid, Cloud, Kernel, NeighbourList, ScaledKernel,
    ShapeFunctions, Vector,
};
use std::f64::consts::{FRAC_PI_2, PI};

/// The box's length L (m), its density ρ₀ (kg/m³) and sound speed c₀ (m/s).
pub const LENGTH: f64 = 1.0;
pub const RHO0: f64 = 1000.0;
pub const C0: f64 = 10.0;
/// The relative density amplitude ε (the velocity amplitude is ε c₀: Ma = ε).
pub const EPSILON: f64 = 1e-4;
/// The box's width across, in lattice spacings (the period in y).
pub const WIDTH_CELLS: usize = 8;

/// One run of the box.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct AcousticBox {
    /// L/dx.
    pub cells: usize,
    /// The mode number n (k = nπ/L).
    pub mode: usize,
    /// Periods of the mode the run lasts.
    pub periods: f64,
    pub kernel: KernelKind,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub mass: MassTreatment,
    pub stabilisers: Stabilisation,
    /// Free-slip walls at x = 0 and L (k = nπ/L), or periodic in x too (k = 2nπ/L, no wall).
    pub walls: bool,
}

impl AcousticBox {
    /// Linear MLS W_V, cubic spline, lumped masses, the paper's scheme (inviscid, no
    /// stabiliser): the discretisation whose dispersion the analysis predicts.
    pub fn new(cells: usize, mode: usize) -> Self {
        Self {
            cells,
            mode,
            periods: 4.0,
            kernel: KernelKind::CubicSpline,
            approximation: ApproxKind::MlsLinear,
            weighting: WeightingKind::Volume,
            mass: MassTreatment::Lumped,
            stabilisers: Stabilisation::paper(),
            walls: true,
        }
    }

    pub fn dx(&self) -> f64 {
        LENGTH / self.cells as f64
    }

    /// k = nπ/L (1/m).
    pub fn wavenumber(&self) -> f64 {
        let half_waves = if self.walls { 1.0 } else { 2.0 };
        half_waves * self.mode as f64 * PI / LENGTH
    }

    /// k·dx.
    pub fn kdx(&self) -> f64 {
        self.wavenumber() * self.dx()
    }

    /// The mode's exact period 2π/(c₀k) (s).
    pub fn period(&self) -> f64 {
        2.0 * PI / (C0 * self.wavenumber())
    }

    pub fn end_time(&self) -> f64 {
        self.periods * self.period()
    }

    /// The scene.
    pub fn scene(&self) -> Scene {
        let (dx, width) = (self.dx(), WIDTH_CELLS as f64 * self.dx());
        let run = RunSection {
            periodic: Some(PeriodicSpec {
                x: (!self.walls).then_some([0.0, LENGTH]),
                y: Some([0.0, width]),
            }),
            domain: Some(BoxSpec {
                min: [-0.5 * LENGTH, -width],
                max: [1.5 * LENGTH, 2.0 * width],
            }),
            ..RunSection::new(self.end_time(), self.end_time())
        };
        let method = self.stabilisers.apply(
            MethodSection {
                h_over_dx: crate::cases::h_over_dx(self.kernel, self.approximation),
                kernel: self.kernel,
                approximation: self.approximation,
                weighting: self.weighting,
                ..MethodSection::new(dx)
            }
            .with_mass(self.mass),
        );
        let pressure = Mode {
            wavevector: [self.wavenumber(), 0.0],
            phase: FRAC_PI_2,
            pressure: EPSILON * RHO0 * C0 * C0,
            ..Default::default()
        };
        let wall = |x: f64, side: Side| {
            WallSpec::polyline(vec![[x, -width], [x, 2.0 * width]], side).with_slip(Slip::FreeSlip)
        };
        let scene = Scene::new(run, method, MaterialSection::new(RHO0, C0, 0.0))
            .with_gravity([0.0, 0.0])
            .with_safeguards(self.stabilisers.safeguards())
            .with_fluid(FluidRegion {
                modes: vec![pressure],
                ..FluidRegion::rectangle([0.0, 0.0], [LENGTH, width])
            });
        if self.walls {
            scene
                .with_wall(wall(0.0, Side::Right))
                .with_wall(wall(LENGTH, Side::Left))
        } else {
            scene
        }
    }

    /// The mode's amplitude in the pressure over ε ρ₀ c₀²: the least-squares projection of the
    /// fluid's pressure on cos(k x), Σ V_i p_i cos(k x_i) / Σ V_i cos²(k x_i) / (ε ρ₀ c₀²).
    pub fn amplitude(&self, sim: &Simulation) -> f64 {
        let (k, m) = (self.wavenumber(), sim.params.material);
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..sim.n_fluid {
            let (v, c) = (sim.mass[i] / sim.rho[i], (k * sim.pos[i].x).cos());
            num += v * m.pressure(sim.rho[i]) * c;
            den += v * c * c;
        }
        num / den / (EPSILON * RHO0 * C0 * C0)
    }

    /// The lattice analysis of this discretisation at its k·dx, with the run's mean Δt: the
    /// predicted ω / (c₀ k).
    pub fn predicted_ratio(&self, dt: f64) -> f64 {
        let (g, n) = lattice_symbols(
            self.kernel,
            self.approximation,
            self.weighting,
            crate::cases::h_over_dx(self.kernel, self.approximation),
            self.kdx(),
        );
        let alpha = self.mass.alpha();
        let spatial = g / self.kdx() / ((1.0 - alpha) + alpha * n * n).sqrt();
        let omega_h = spatial * C0 * self.wavenumber();
        let x = 0.5 * omega_h * dt;
        if x < 1.0 {
            2.0 * x.asin() / dt / (C0 * self.wavenumber())
        } else {
            f64::NAN // beyond the leap-frog's stability limit
        }
    }
}

/// The symbols (Ĝ dx, N̂) at k·dx = `kdx` of an approximation on the regular lattice of unit
/// spacing, at its centre particle (a lattice wide enough that no row reaches its edge).
pub fn lattice_symbols(
    kernel: KernelKind,
    approximation: ApproxKind,
    weighting: WeightingKind,
    h_over_dx: f64,
    kdx: f64,
) -> (f64, f64) {
    lattice_symbols_2d(kernel, approximation, weighting, h_over_dx, [kdx, 0.0])
}

/// [`lattice_symbols`] for the wavevector k·dx = `kdx` (2D): Ĝ along x and N̂. At (π, π), the
/// lattice's checkerboard, N̂² is the consistent mass's symbol over the lumped one: how little
/// mass m gives the particle-scale mode.
pub fn lattice_symbols_2d(
    kernel: KernelKind,
    approximation: ApproxKind,
    weighting: WeightingKind,
    h_over_dx: f64,
    kdx: [f64; 2],
) -> (f64, f64) {
    let half = (kernel.support() * h_over_dx).ceil() as i64 + 2;
    let positions: Vec<Vector<2>> = (-half..=half)
        .flat_map(|j| (-half..=half).map(move |i| Vector::<2>::new(i as f64, j as f64)))
        .collect();
    let centre = positions.len() / 2;
    let h = h_over_dx;
    with_kernel!(kernel, K => {
        if approximation.is_symmetric_sph() {
            let w = ScaledKernel::<K, 2>::new(h);
            let (mut g, mut n) = (0.0, 0.0);
            for p in &positions {
                let (value, grad_i) = w.value_gradient(&(positions[centre] - p));
                let phase = kdx[0] * p.x + kdx[1] * p.y;
                g += grad_i.x * phase.sin();
                n += value * phase.cos();
            }
            (g, n)
        } else {
            with_approx!(approximation, weighting, A => symbols_of::<K, A>(&positions, centre, h, kdx))
        }
    })
}

fn symbols_of<K: Kernel, A: Approximation<2>>(
    positions: &[Vector<2>],
    centre: usize,
    h: f64,
    kdx: [f64; 2],
) -> (f64, f64) {
    let radius = K::SUPPORT * h;
    let grid = CellGrid::new(positions, radius);
    let point = [positions[centre]];
    let nbrs = NeighbourList::query(&grid, &point, radius);
    let volumes = vec![1.0; positions.len()];
    let cloud = Cloud {
        positions,
        volumes: &volumes,
        periodic: Default::default(),
    };
    let sf = ShapeFunctions::compute::<K, A>(h, &point, &cloud, &nbrs)
        .expect("the regular lattice's row is regular");
    let (mut g, mut n) = (0.0, 0.0);
    for (slot, &j) in nbrs.indices.iter().enumerate() {
        let s = positions[j as usize] - positions[centre];
        let phase = kdx[0] * s.x + kdx[1] * s.y;
        g += sf.grad[slot].x * phase.sin();
        n += sf.n[slot] * phase.cos();
    }
    (g, n)
}

/// The frequency and damping of a sampled oscillation a(t) ≈ A e^{−γt} cos(ωt + φ): ω from a
/// least-squares line through its zero crossings (linear interpolation between samples, exact
/// to third order in the sample spacing at a crossing), γ from a least-squares line through
/// ln |a| at its extrema (a parabola through the three samples around each). None with fewer
/// than three crossings.
pub fn fit_oscillation(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    let mut crossings = Vec::new();
    for w in samples.windows(2) {
        let ((t0, a0), (t1, a1)) = (w[0], w[1]);
        if a0 != 0.0 && a0.signum() != a1.signum() && a1 != 0.0 {
            crossings.push(t0 + (t1 - t0) * a0 / (a0 - a1));
        } else if a1 == 0.0 {
            crossings.push(t1);
        }
    }
    if crossings.len() < 3 {
        return None;
    }
    let pts: Vec<(f64, f64)> = crossings
        .iter()
        .enumerate()
        .map(|(i, &t)| (i as f64, t))
        .collect();
    let half_period = crate::report::slope(&pts);
    let omega = PI / half_period;
    // the extrema between consecutive crossings
    let mut peaks = Vec::new();
    for w in crossings.windows(2) {
        let inside: Vec<usize> = (1..samples.len() - 1)
            .filter(|&i| samples[i].0 > w[0] && samples[i].0 < w[1])
            .collect();
        let Some(&i) = inside
            .iter()
            .max_by(|&&a, &&b| samples[a].1.abs().total_cmp(&samples[b].1.abs()))
        else {
            continue;
        };
        let (y0, y1, y2) = (
            samples[i - 1].1.abs(),
            samples[i].1.abs(),
            samples[i + 1].1.abs(),
        );
        let curvature = y0 - 2.0 * y1 + y2;
        let shift = if curvature < 0.0 {
            (0.5 * (y0 - y2) / curvature).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let peak = y1 - 0.25 * (y0 - y2) * shift;
        let t = samples[i].0 + shift * 0.5 * (samples[i + 1].0 - samples[i - 1].0);
        if peak > 0.0 {
            peaks.push((t, peak.ln()));
        }
    }
    let gamma = if peaks.len() >= 2 {
        -crate::report::slope(&peaks)
    } else {
        f64::NAN
    };
    Some((omega, gamma))
}

/// What a run of the box measured.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Oscillation {
    /// ω/(c₀k) − 1, measured.
    pub phase_error: f64,
    /// The lattice analysis's ω/(c₀k) − 1 at the run's mean Δt.
    pub predicted_phase_error: f64,
    /// γ/ω: the damping per radian (γ from the extrema's envelope).
    pub damping: f64,
    /// The mean Δt (s).
    pub dt: f64,
}

/// The measurer: the amplitude after every step, the fit at the end.
pub struct Probe<'a> {
    pub case: &'a AcousticBox,
    pub samples: Vec<(f64, f64)>,
}

impl Probe<'_> {
    pub fn record(&mut self, sim: &Simulation) -> Result<(), String> {
        let a = self.case.amplitude(sim);
        if !a.is_finite() || a.abs() > 100.0 {
            return Err(format!(
                "the mode's amplitude reached {a:.3e} times its initial one at t = {:.4e} s",
                sim.time
            ));
        }
        self.samples.push((sim.time, a));
        Ok(())
    }

    pub fn finish(&self, sim: &Simulation) -> Option<Oscillation> {
        let (omega, gamma) = fit_oscillation(&self.samples)?;
        let dt = sim.time / sim.steps.max(1) as f64;
        let exact = C0 * self.case.wavenumber();
        Some(Oscillation {
            phase_error: omega / exact - 1.0,
            predicted_phase_error: self.case.predicted_ratio(dt) - 1.0,
            damping: gamma / omega,
            dt,
        })
    }
}

/// The measures of `Measured` form (for the harness's tables).
pub fn measured(o: &Oscillation) -> Measured {
    Measured {
        measures: vec![("phase_error", o.phase_error.abs()), ("damping", o.damping)],
        series: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit returns the frequency and damping of an exact damped cosine, sampled coarsely.
    #[test]
    fn the_fit_recovers_a_damped_cosine() {
        let (omega, gamma) = (2.0 * PI * 3.0, 0.4);
        let samples: Vec<(f64, f64)> = (0..=400)
            .map(|i| {
                let t = i as f64 * 0.005;
                (t, (-gamma * t).exp() * (omega * t).cos())
            })
            .collect();
        let (w, g) = fit_oscillation(&samples).unwrap();
        assert!((w / omega - 1.0).abs() < 1e-5, "{w}");
        assert!((g / gamma - 1.0).abs() < 2e-2, "{g}");
        // a signal without crossings has no frequency
        assert!(fit_oscillation(&[(0.0, 1.0), (1.0, 0.5), (2.0, 0.2)]).is_none());
    }

    /// Linear MLS reproduces the continuum at small k·dx (Ĝ dx → k dx, N̂ → 1) and its lumped
    /// error's leading term is negative and quadratic. Symmetric SPH's kernel sum is not
    /// first-order consistent on the lattice: its Ĝ/k tends to a constant 1 % above 1 at
    /// h = 1.3 dx (a phase error that no refinement at fixed h/dx removes), and departs from it
    /// quadratically.
    #[test]
    fn lattice_symbols_tend_to_the_continuum() {
        for approx in [ApproxKind::MlsLinear, ApproxKind::SymmetricSph] {
            let at = |kdx: f64| {
                lattice_symbols(
                    KernelKind::CubicSpline,
                    approx,
                    WeightingKind::Volume,
                    1.3,
                    kdx,
                )
            };
            let e = |kdx: f64| at(kdx).0 / kdx - 1.0;
            let e0 = e(1e-3);
            if approx.is_symmetric_sph() {
                assert!(e0 > 0.005 && e0 < 0.02, "{e0}");
            } else {
                assert!(e0.abs() < 1e-6, "{e0}");
                assert!((at(1e-3).1 - 1.0).abs() < 1e-6);
            }
            let (e1, e2) = (e(0.1) - e0, e(0.2) - e0);
            assert!(e1 < 0.0 && e2 < 0.0, "{approx:?}: {e1} {e2}");
            let order = (e2 / e1).log2();
            assert!((order - 2.0).abs() < 0.1, "{approx:?}: order {order}");
        }
    }

    /// The scene starts at rest with the cosine pressure, whose projection is 1.
    #[test]
    fn the_initial_state_is_the_mode() {
        let case = AcousticBox::new(16, 2);
        let sim = case.scene().build().unwrap();
        assert_eq!(sim.n_fluid, 16 * WIDTH_CELLS);
        assert!(sim.vel[..sim.n_fluid].iter().all(|v| v.norm() == 0.0));
        let a = case.amplitude(&sim);
        // the projection of p(ρ(p)) is 1 to the EOS inversion's round-off and O(ε)
        assert!((a - 1.0).abs() < 10.0 * EPSILON, "{a}");
    }
}
