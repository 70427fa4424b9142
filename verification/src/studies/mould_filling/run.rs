//! One run of the mould filling: the case through the one run loop, its fronts and budgets at
//! every output, the Δt-collapse judge on every step, and (when asked) the particles of every
//! output for the pictures, which are chosen after the run from its impact time.

use crate::cases::mould_filling::{measure, MouldCase, MouldState};
use crate::report::worst;
use crate::runner::{run_case, CollapseJudge, Hooks, RunRecord};
use galsph::run::Schedule;
use galsph::simulation::Simulation;
use serde::Serialize;
use std::f64::consts::PI;
use std::time::Instant;

/// Outputs every 0.1 ms.
pub const OUTPUT_INTERVAL: f64 = 1e-4;

/// A picture's particles: (x, y, |v|) in m, m, m/s.
pub type Cloud = Vec<(f64, f64, f64)>;

/// One run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct MouldRun {
    pub case: MouldCase,
    /// The variant's name in the study's tables.
    pub label: String,
    #[serde(flatten)]
    pub run: RunRecord,
    /// Free fluid particles at the end, inlet and wall particles.
    pub inlet_particles: usize,
    pub wall_particles: usize,
    /// Particle-steps per second of the run, over its mean node count (build and measures
    /// included).
    pub particle_steps_per_second: f64,
    /// The prescribed mass inflow rate ρ₀ (w/n) Σ U_k·n̂ (kg/s per metre of depth).
    pub mass_rate: f64,
    /// Mass of one layer of inlet particles across the gate, ρ₀ w dx (kg/m).
    pub layer_mass: f64,
    pub samples: Vec<MouldState>,
    /// (t, particles) at every output, when asked for.
    #[serde(skip)]
    pub clouds: Vec<(f64, Cloud)>,
}

impl MouldRun {
    /// The impact time: when the jet's front first comes within dx of the core, linearly
    /// interpolated between the outputs either side (s); NaN if it never does.
    pub fn impact_time(&self) -> f64 {
        let level = -self.case.core_radius - self.case.dx();
        let s = &self.samples;
        for k in 1..s.len() {
            let (a, b) = (&s[k - 1], &s[k]);
            if b.jet_front >= level {
                if a.jet_front.is_finite() && a.jet_front < level {
                    let f = (level - a.jet_front) / (b.jet_front - a.jet_front);
                    return a.time + f * (b.time - a.time);
                }
                return b.time;
            }
        }
        f64::NAN
    }

    /// The first output at which both fronts have gone round to the top: the wet region
    /// connected to the gate reaches within dx of the top of the cavity's axis on both sides,
    /// φ ≥ π − dx/R (s); NaN if they never meet.
    pub fn meeting_time(&self) -> f64 {
        let top = PI - self.case.dx() / self.case.radius;
        self.samples
            .iter()
            .find(|s| s.front_right >= top && s.front_left >= top)
            .map_or(f64::NAN, |s| s.time)
    }

    /// The jet front's speed before the impact: the least-squares slope of its position over
    /// the outputs from 0.2 ms after the gate opens to 0.2 ms before the impact (m/s).
    pub fn front_speed(&self) -> f64 {
        let t_imp = self.impact_time();
        let pts: Vec<(f64, f64)> = self
            .samples
            .iter()
            .filter(|s| s.time >= 2e-4 && s.time <= t_imp - 2e-4 && s.jet_front.is_finite())
            .map(|s| (s.time, s.jet_front))
            .collect();
        if pts.len() < 3 {
            return f64::NAN;
        }
        crate::report::slope(&pts)
    }

    /// The largest front asymmetry R |φ_R − φ_L| from the impact until the fronts meet (or
    /// the end) (m); NaN without an impact, or where a front is undefined in between.
    pub fn worst_asymmetry(&self) -> f64 {
        let (t0, t1) = (self.impact_time(), self.meeting_time());
        let t1 = if t1.is_nan() { f64::INFINITY } else { t1 };
        worst(
            self.samples
                .iter()
                .filter(|s| s.time >= t0 && s.time <= t1)
                .map(|s| s.asymmetry),
        )
    }

    /// The largest |A − V| / (P dx) over the outputs with fluid: the filled area A against
    /// the fluid's volume V = Σ m/ρ, over the wet region's boundary length P times dx.
    pub fn worst_filled_area(&self) -> f64 {
        let dx = self.case.dx();
        worst(
            self.samples
                .iter()
                .filter(|s| s.particles > 0)
                .map(|s| (s.filled_area - s.volume).abs() / (s.wet_boundary * dx)),
        )
    }

    /// The inlets' bookkeeping, an invariant of the code rather than a property of the flow
    /// (tested, not gated): the free fluid's mass is the injected mass to the round-off of
    /// summing the particles' masses in two orders (4 N ε), and the injected mass follows the
    /// prescribed flux ρ₀ U w t to within half a layer of inlet particles (ρ₀ w dx), the first
    /// layer crossing after dx/(2U). One line per broken invariant.
    pub fn bookkeeping_errors(&self) -> Vec<String> {
        let mut errors = Vec::new();
        let n = self.samples.last().map_or(1, |s| s.particles.max(1)) as f64;
        let account = self.worst_mass_account();
        if account.is_nan() || account > 4.0 * n * f64::EPSILON {
            errors.push(format!("fluid mass against the injected mass: {account:e}"));
        }
        let lag = self.worst_inflow_lag();
        if lag.is_nan() || lag > 0.5 + 1e3 * f64::EPSILON {
            errors.push(format!("injected mass behind the flux by {lag} layers"));
        }
        errors
    }

    /// The largest |M_fluid − M_injected| / M_injected over the outputs after the inlets let
    /// fluid in: fluid mass against the mass they let in (NaN where they let in none).
    pub fn worst_mass_account(&self) -> f64 {
        worst(
            self.samples
                .iter()
                .filter(|s| s.injected_mass > 0.0)
                .map(|s| (s.mass - s.injected_mass).abs() / s.injected_mass),
        )
    }

    /// The largest |M_injected − ρ₀ U w t| over the outputs, in layers of inlet particles
    /// (ρ₀ w dx): the injected mass against the prescribed flux; under 1 when every layer
    /// crossed when it should.
    pub fn worst_inflow_lag(&self) -> f64 {
        worst(
            self.samples
                .iter()
                .map(|s| (s.injected_mass - self.mass_rate * s.time).abs() / self.layer_mass),
        )
    }
}

/// Runs `case` to `end_time` (s); with `clouds`, keeps the particles of every output. A case
/// the scene refuses is not run.
pub fn run_mould(case: &MouldCase, end_time: f64, clouds: bool) -> MouldRun {
    let mut out = MouldRun {
        case: *case,
        label: String::new(),
        run: RunRecord::default(),
        inlet_particles: 0,
        wall_particles: 0,
        particle_steps_per_second: f64::NAN,
        mass_rate: f64::NAN,
        layer_mass: case.rho0 * case.gate_width * case.dx(),
        samples: Vec::new(),
        clouds: Vec::new(),
    };
    if let Some(reason) = case.refusal() {
        out.run.failure = Some(format!("refused: {reason}"));
        return out;
    }
    let start = Instant::now();
    let mut collapse = CollapseJudge::default();
    let schedule = Schedule {
        end_time,
        output_interval: OUTPUT_INTERVAL,
        max_steps: None,
    };
    let mut node_steps = 0.0;
    let (samples, kept, mass_rate) = (&mut out.samples, &mut out.clouds, &mut out.mass_rate);
    let (record, sim) = run_case(
        || {
            let sim = case.build();
            *mass_rate = sim.inlets().map_or(f64::NAN, |i| i.mass_rate());
            sim
        },
        &schedule,
        &mut Hooks {
            output: |s: &Simulation| {
                samples.push(measure(case, s));
                if clouds {
                    let cloud = (0..s.fluid_end())
                        .map(|i| (s.pos[i].x, s.pos[i].y, s.vel[i].norm()))
                        .collect();
                    kept.push((s.time, cloud));
                }
                Ok(())
            },
            step: |s: &Simulation, _| {
                node_steps += s.pos.len() as f64;
                collapse.judge(s)
            },
        },
    );
    let wall = start.elapsed().as_secs_f64();
    out.run = RunRecord {
        // the fluid with the inlet particles that have crossed
        particles: sim.fluid_end(),
        ..record
    };
    out.inlet_particles = sim.n_buffer();
    out.wall_particles = sim.n_walls();
    out.particle_steps_per_second = node_steps / wall;
    out
}
