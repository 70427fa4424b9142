//! A standing gravity wave in a closed tank (issue #47): water of depth h in a tank of length
//! L between free-slip walls, the first sloshing mode η = a cos(kx) sin(ωt), k = π/L, under
//! gravity, viscous. Linear theory gives the frequency exactly, ω² = g k tanh(kh), and the
//! viscous damping of the amplitude, e^{−γt} with γ = 2νk² (Lamb, *Hydrodynamics*, §348: the
//! dissipation 2μ∫e:e of the potential flow over its energy; with free-slip walls and bottom no
//! boundary layer adds to it, for any depth).
//!
//! The run starts at the phase where the surface is flat (η = 0) and the pressure hydrostatic,
//! the densities the weakly compressible fluid's own equilibrium (dp/dz = −ρg, eq. 16; not
//! eq. 17's, so that the column itself is at rest as the rotating flows' start is their own
//! steady state), with the potential flow's velocity u = ∇φ, φ = (aω / (k sinh kh)) cosh(ky)
//! cos(kx), y up from the bottom, set by [`Case::initial_state`] (a scene's `[[fluid.modes]]`
//! cannot say cosh). The wave is measured by the fluid's horizontal centre of mass, which
//! linear theory puts at x̄ − L/2 = −2a sin(ωt) e^{−γt} / (k² L h): a sum over every particle,
//! so a particle's noise does not reach it. Its zero crossings give ω, its peaks γ.
//!
//! L = 1 m, h = 0.5 m (kh = π/2), a = 0.01 m (ka = 0.031, a/h = 2 %), ρ₀ = 1000 kg/m³,
//! ν = 1e-3 m²/s, chosen before any run so that viscous theory's amplitude falls by e in about
//! 43 periods: a 50-period run sees a decay that is the fluid's, not a tuning of the scheme.
//! c₀ = 10 √(gh); the weakly compressible fluid's own frequency differs from the incompressible
//! theory by O(gh/c₀²) = 1 %·O(1).

use crate::cases::{Case, Discretisation, Measured, Measurer, Stabilisation};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene, WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment};
use galsph::Vector;
use serde::Serialize;
use std::f64::consts::PI;

/// Tank length L (m).
pub const LENGTH: f64 = 1.0;
/// Still water depth h (m).
pub const DEPTH: f64 = 0.5;
/// The wave's amplitude a (m).
pub const AMPLITUDE: f64 = 0.01;
/// Density (kg/m³).
pub const RHO0: f64 = 1000.0;
/// Gravity (m/s²).
pub const G: f64 = 9.81;
/// The kinematic viscosity ν (m²/s).
pub const NU: f64 = 1e-3;
/// Periods of the runs of `galsph compare`.
pub const PERIODS: f64 = 50.0;
/// Outputs per period (the centre of mass is sampled at each).
pub const OUTPUTS_PER_PERIOD: usize = 32;

/// The wavenumber k = π/L (rad/m).
pub fn wavenumber() -> f64 {
    PI / LENGTH
}

/// Linear theory's angular frequency ω = √(g k tanh kh) (rad/s).
pub fn omega() -> f64 {
    let k = wavenumber();
    (G * k * (k * DEPTH).tanh()).sqrt()
}

/// One period 2π/ω (s).
pub fn period() -> f64 {
    2.0 * PI / omega()
}

/// The sound speed 10 √(gh) (m/s).
pub fn c0() -> f64 {
    10.0 * (G * DEPTH).sqrt()
}

/// The error measures, the first the default.
pub const MEASURES: &[(&str, &str)] = &[
    (
        "frequency",
        "|ω_h/ω − 1|, ω² = gk tanh kh of linear theory, ω_h from the centre of mass's zero crossings",
    ),
    (
        "damping",
        "|γ_h/γ − 1|, γ = 2νk² of viscous theory, γ_h the decay rate of the centre of mass's peaks",
    ),
    (
        "amplitude",
        "|A_h/A − 1| of the centre of mass's first peak against linear theory's",
    ),
];

/// What the error measures do and do not say.
pub const ERROR_NOTE: &str = "Linear theory is exact as a/h → 0 and c₀ → ∞: at a/h = 2 % and \
    c₀ = 10√(gh) it leaves O((ka)²) and O(gh/c₀²) in the frequency, a fraction of a percent. \
    The damping is the fluid's (ν = 1e-3 m²/s) plus whatever the scheme adds or takes.";

/// The standing wave at one resolution.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct StandingWave {
    /// h/dx.
    pub n: f64,
    /// The wave's amplitude a (m): [`AMPLITUDE`], or 0 for still water (the particles' own
    /// motion, the noise the wave is measured above).
    pub amplitude: f64,
    /// The kinematic viscosity (m²/s): [`NU`], or 0 for the scheme's own damping.
    pub nu: f64,
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    pub walls: WallTreatment,
    pub stabilisers: Stabilisation,
    /// Whether the run keeps the energy budget.
    pub energy_budget: bool,
}

impl StandingWave {
    /// The wave at h/dx = `n` with discretisation `d`, ν = [`NU`] and the recommended scheme.
    pub fn study(n: f64, d: &Discretisation) -> Self {
        Self {
            n,
            amplitude: AMPLITUDE,
            nu: NU,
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

    /// Viscous theory's amplitude decay rate γ = 2νk² (1/s).
    pub fn decay_rate(&self) -> f64 {
        2.0 * self.nu * wavenumber().powi(2)
    }

    /// Linear theory's centre of mass offset x̄ − L/2 (m) at time `t`.
    pub fn exact_offset(&self, t: f64) -> f64 {
        -2.0 * self.amplitude * (omega() * t).sin() * (-self.decay_rate() * t).exp()
            / (wavenumber().powi(2) * LENGTH * DEPTH)
    }

    /// The potential flow's velocity at `x` (m/s) at t = 0.
    pub fn exact_velocity(&self, x: Vector<2>) -> Vector<2> {
        let k = wavenumber();
        let s = self.amplitude * omega() / (k * DEPTH).sinh();
        Vector::<2>::new(
            -s * (k * x.y).cosh() * (k * x.x).sin(),
            s * (k * x.y).sinh() * (k * x.x).cos(),
        )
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
        let top = 2.0 * DEPTH;
        Scene::new(
            run,
            method,
            MaterialSection::new(RHO0, c0(), RHO0 * self.nu),
        )
        .with_gravity([0.0, -G])
        .with_safeguards(self.stabilisers.safeguards())
        .with_fluid(FluidRegion {
            surface_level: Some(DEPTH),
            initial_density: Some(InitialDensity::Equilibrium),
            ..FluidRegion::rectangle([0.0, 0.0], [LENGTH, DEPTH])
        })
        .with_wall(
            WallSpec::polyline(
                vec![[0.0, top], [0.0, 0.0], [LENGTH, 0.0], [LENGTH, top]],
                Side::Left,
            )
            .with_slip(Slip::FreeSlip),
        )
    }
}

impl Case for StandingWave {
    fn scene(&self, end_time: f64) -> Scene {
        self.scene_with_outputs(end_time, period() / OUTPUTS_PER_PERIOD as f64)
    }

    /// The potential flow's largest speed at t = 0, aω / tanh(kh) at a = [`AMPLITUDE`].
    fn flow_speed(&self) -> f64 {
        AMPLITUDE * omega() / (wavenumber() * DEPTH).tanh()
    }

    fn measurer(&self, _start: &Simulation) -> Box<dyn Measurer + '_> {
        Box::new(WaveMeasurer {
            case: *self,
            samples: Vec::new(),
        })
    }

    fn initial_state(&self, sim: &mut Simulation) -> Result<(), String> {
        for i in 0..sim.n_fluid {
            sim.vel[i] = self.exact_velocity(sim.pos[i]);
        }
        Ok(())
    }
}

/// The fluid's horizontal centre of mass minus L/2 (m).
pub fn offset(sim: &Simulation) -> f64 {
    let n = sim.n_fluid;
    let (mut mx, mut m) = (0.0, 0.0);
    for i in 0..n {
        mx += sim.mass[i] * sim.pos[i].x;
        m += sim.mass[i];
    }
    mx / m - 0.5 * LENGTH
}

/// The fraction of the first peak below which a peak is taken as the wave's end: past it the
/// record is the particles' noise, not a wave (viscous theory keeps 31 % over 50 periods).
pub const NOISE_FLOOR: f64 = 0.05;

/// What the centre of mass's record says of the wave.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Fit {
    /// The angular frequency from the first to the last zero crossing (rad/s).
    pub omega: f64,
    /// The amplitude's decay rate, a least-squares line through ln |peak| (1/s).
    pub decay_rate: f64,
    /// The first peak's |x̄ − L/2| (m).
    pub first_peak: f64,
    /// The mean |peak| of the last fifth of the peaks over that of the first fifth.
    pub late_over_early: f64,
    /// Half periods counted.
    pub half_periods: usize,
    /// The time of the last peak counted (s): the record's end, or where its peaks fell below
    /// [`NOISE_FLOOR`] of the first.
    pub measured_until: f64,
}

/// The zero crossings of `samples` (t, x̄ − L/2) by linear interpolation, and the peaks
/// (t, |x̄ − L/2|) between them, each the vertex of the parabola through the largest |sample|
/// between two crossings and its neighbours (the first between t = 0 and the first
/// crossing), both cut where a peak first falls below [`NOISE_FLOOR`] of the first.
pub fn crossings_and_peaks(samples: &[(f64, f64)]) -> (Vec<f64>, Vec<(f64, f64)>) {
    let mut crossings = Vec::new();
    for w in samples.windows(2) {
        let ((t0, y0), (t1, y1)) = (w[0], w[1]);
        if y0 != 0.0 && y1 != 0.0 && y0.signum() != y1.signum() {
            crossings.push(t0 + (t1 - t0) * y0 / (y0 - y1));
        } else if y1 == 0.0 {
            crossings.push(t1);
        }
    }
    let mut peaks: Vec<(f64, f64)> = Vec::new();
    let mut bounds = vec![0.0];
    bounds.extend(&crossings);
    for b in bounds.windows(2) {
        let Some(j) = (0..samples.len())
            .filter(|&j| samples[j].0 > b[0] && samples[j].0 < b[1])
            .max_by(|&a, &b| samples[a].1.abs().total_cmp(&samples[b].1.abs()))
        else {
            continue;
        };
        if j == 0 || j + 1 >= samples.len() {
            continue;
        }
        let (ya, yb, yc) = (samples[j - 1].1, samples[j].1, samples[j + 1].1);
        let dt = samples[j].0 - samples[j - 1].0;
        let curvature = ya - 2.0 * yb + yc;
        let (shift, peak) = if curvature == 0.0 {
            (0.0, yb)
        } else {
            let s = 0.5 * (ya - yc) / curvature;
            (s, yb - 0.25 * (ya - yc) * s)
        };
        peaks.push((samples[j].0 + shift * dt, peak.abs()));
    }
    if let Some(&(_, first)) = peaks.first() {
        if let Some(k) = peaks.iter().position(|p| p.1 < NOISE_FLOOR * first) {
            let end = peaks[k].0;
            peaks.truncate(k);
            crossings.retain(|&t| t < end);
        }
    }
    (crossings, peaks)
}

/// The frequency, decay rate and peaks of `samples` (t, x̄ − L/2) over
/// [`crossings_and_peaks`]' record; NaN where it has fewer than two crossings or peaks.
pub fn fit(samples: &[(f64, f64)]) -> Fit {
    let (crossings, peaks) = crossings_and_peaks(samples);
    let omega = if crossings.len() >= 2 {
        PI * (crossings.len() - 1) as f64 / (crossings[crossings.len() - 1] - crossings[0])
    } else {
        f64::NAN
    };
    let decay_rate = if peaks.len() >= 2 {
        let n = peaks.len() as f64;
        let (st, sy) = peaks
            .iter()
            .fold((0.0, 0.0), |(a, b), &(t, p)| (a + t, b + p.ln()));
        let (mt, my) = (st / n, sy / n);
        let (num, den) = peaks.iter().fold((0.0, 0.0), |(a, b), &(t, p)| {
            (a + (t - mt) * (p.ln() - my), b + (t - mt).powi(2))
        });
        -num / den
    } else {
        f64::NAN
    };
    let fifth = (peaks.len() / 5).max(1);
    let mean = |s: &[(f64, f64)]| s.iter().map(|p| p.1).sum::<f64>() / s.len() as f64;
    let late_over_early = if peaks.len() >= 2 {
        mean(&peaks[peaks.len() - fifth..]) / mean(&peaks[..fifth])
    } else {
        f64::NAN
    };
    Fit {
        omega,
        decay_rate,
        first_peak: peaks.first().map_or(f64::NAN, |p| p.1),
        late_over_early,
        half_periods: crossings.len().saturating_sub(1),
        measured_until: peaks.last().map_or(f64::NAN, |p| p.0),
    }
}

/// Linear theory's first peak of |x̄ − L/2| (m), at ωt = π/2 less the decay's phase shift.
pub fn exact_first_peak(case: &StandingWave) -> f64 {
    let (w, g) = (omega(), case.decay_rate());
    // d/dt [sin(ωt) e^{−γt}] = 0 at tan(ωt) = ω/γ
    let t = (w / g.max(f64::MIN_POSITIVE)).atan() / w;
    case.exact_offset(t).abs()
}

/// The measures of a fit against `case`'s linear theory, in [`MEASURES`]' order.
pub fn measures(case: &StandingWave, f: &Fit) -> [f64; 3] {
    [
        (f.omega / omega() - 1.0).abs(),
        (f.decay_rate / case.decay_rate() - 1.0).abs(),
        (f.first_peak / exact_first_peak(case) - 1.0).abs(),
    ]
}

/// The measurer: the centre of mass at every output.
struct WaveMeasurer {
    case: StandingWave,
    samples: Vec<(f64, f64)>,
}

impl Measurer for WaveMeasurer {
    fn output(&mut self, sim: &Simulation) {
        self.samples.push((sim.time, offset(sim)));
    }

    fn finish(self: Box<Self>, _sim: &Simulation, completed: bool) -> Measured {
        if !completed {
            return Measured::default();
        }
        let m = measures(&self.case, &fit(&self.samples));
        Measured {
            measures: MEASURES.iter().map(|x| x.0).zip(m).collect(),
            series: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit reads back the frequency, decay rate and first peak of linear theory's own
    /// record, sampled as a run samples it: the measure of the scheme is not the fit's error.
    #[test]
    fn the_fit_reads_linear_theory_back() {
        let case = StandingWave::study(10.0, &Discretisation::scene_defaults());
        // a sampling interval that does not divide the half period, so that no sample lands
        // on a crossing
        let dt = period() / (OUTPUTS_PER_PERIOD as f64 - 0.7);
        let samples: Vec<(f64, f64)> = (0..=(20 * OUTPUTS_PER_PERIOD))
            .map(|j| (j as f64 * dt, case.exact_offset(j as f64 * dt)))
            .collect();
        let f = fit(&samples);
        let m = measures(&case, &f);
        // 20.4 periods: the crossings at T/2 … 20 T
        assert_eq!(f.half_periods, 39, "{f:?}");
        // the sampling's own error: crossings by linear interpolation of a damped sine,
        // peaks by parabolas through 31.3 samples a period (measured: 4.7e-7, 3.0e-6, 9.1e-6),
        // far below the 1 % the gates judge
        assert!(m[0] < 1e-5, "{m:?}");
        assert!(m[1] < 1e-4, "{m:?}");
        assert!(m[2] < 1e-4, "{m:?}");
        assert!(f.late_over_early < 1.0);
        // a wave damped to the noise floor is measured up to it: γ = 0.35 ω / π puts a peak
        // every half period e^{−0.35} below the last, the tenth at e^{−3.15} = 0.043 of the
        // first, below the floor, so nine peaks count and the nine crossings before the tenth
        let fast = StandingWave {
            nu: 0.35 * omega() / (2.0 * PI * wavenumber().powi(2)),
            ..case
        };
        let damped: Vec<(f64, f64)> = samples
            .iter()
            .map(|&(t, _)| (t, fast.exact_offset(t)))
            .collect();
        let (c, p) = crossings_and_peaks(&damped);
        assert_eq!((c.len(), p.len()), (9, 9), "{c:?} {p:?}");
        let df = fit(&damped);
        assert!(
            (df.decay_rate / fast.decay_rate() - 1.0).abs() < 1e-3,
            "{df:?}"
        );
        // a growing record is read as growing
        let growing: Vec<(f64, f64)> = samples
            .iter()
            .map(|&(t, y)| (t, y * (0.1 * t).exp()))
            .collect();
        let g = fit(&growing);
        assert!(g.decay_rate < 0.0 && g.late_over_early > 1.0, "{g:?}");
    }

    /// At t = 0 the velocity is divergence-free and meets the surface's kinematic condition:
    /// u_y(x, h) = aω cos kx.
    #[test]
    fn the_initial_velocity_is_the_potential_flow() {
        let k = wavenumber();
        let case = StandingWave::study(10.0, &Discretisation::scene_defaults());
        let x = Vector::<2>::new(0.3, DEPTH);
        let u = case.exact_velocity(x);
        let rel = (u.y - AMPLITUDE * omega() * (k * x.x).cos()).abs() / (AMPLITUDE * omega());
        assert!(rel < 8.0 * f64::EPSILON, "{rel}");
        let e = 1e-5;
        let p = Vector::<2>::new(0.41, 0.23);
        let div = (case.exact_velocity(p + Vector::<2>::new(e, 0.0)).x
            - case.exact_velocity(p - Vector::<2>::new(e, 0.0)).x
            + case.exact_velocity(p + Vector::<2>::new(0.0, e)).y
            - case.exact_velocity(p - Vector::<2>::new(0.0, e)).y)
            / (2.0 * e);
        // central differences: O(e²k³ aω) truncation plus round-off aω ε / e
        assert!(div.abs() < 1e-8 * AMPLITUDE * omega() * k, "{div}");
    }
}
