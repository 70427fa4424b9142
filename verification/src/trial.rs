//! One trial of the stability map: a case's scene with a variant and a set of knobs (CFL, h/dx,
//! initial jitter, sound speed, viscosity), run through the one run loop and judged on whether
//! it completes, and if it does, its error against the case's exact or experimental reference
//! (or, for the drop impact and the mould filling, which have none, the quantities whose
//! difference to the finest run `galsph compare` takes).
//!
//! A run **completes** when it reaches its end time with
//! - no step error: no NaN or non-physical state, no particle lost from the domain, no Δt
//!   below the scene's floor (`StepError`);
//! - no Δt collapse: no step shorter than [`DT_COLLAPSE`] times the first;
//! - no penetration: no fluid particle behind a wall line, counted every step before any
//!   correction ([`galsph::simulation::Counters::penetrations`]; the mould filling's runs, which
//!   `galsph compare` runs and its study gates by this count, go on and count them);
//! - kinetic energy below twice the initial total energy (kinetic + potential above the lowest
//!   fluid particle + elastic), checked at every output (not where an inlet brings the energy
//!   in: the mould filling starts empty).
//!
//! The run stops at the first of these, so a failing trial costs only the steps up to it.

use crate::batch::floats;
use crate::runner::CollapseJudge;

use crate::cases::{h_over_dx, Case, Discretisation, Measurer, Setting, Stabilisation};
use crate::runner::{run_observed, schedule, Observer, Start};
use galsph::mass::MassTreatment;
use galsph::run::RunError;
use galsph::scene::Scene;
use galsph::simulation::Simulation;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Seed of the initial jitter (the same cloud for every variant of a case).
pub const JITTER_SEED: u64 = 2026;
/// Outputs per trial (energy checks and the dam break's front samples).
const OUTPUTS: usize = 40;

/// The knobs a trial turns away from the case's defaults.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Knobs {
    /// Courant number (the scene default when None).
    pub cfl: Option<f64>,
    /// h/dx (the studies' choice for the kernel and approximation when None).
    pub h_over_dx: Option<f64>,
    /// Initial jitter as a fraction of dx.
    pub jitter: f64,
    /// c₀ over the case's flow speed (the case's own c₀ when None).
    pub c0_factor: Option<f64>,
    /// Dynamic viscosity (Pa·s; the case's own when None).
    pub mu: Option<f64>,
    /// c₀ as a multiple of the case's own c₀ (applied after `c0_factor`): the weakly
    /// compressible model's O(Ma²) error shows as the change of the error with it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub c0_multiple: Option<f64>,
    /// The mass matrix (the case's, lumped, when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mass: Option<MassTreatment>,
    /// The stabilisers and the wall clearance (the case's, the recommended scheme, when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stabilisers: Option<Stabilisation>,
    /// κ(M) above which a row falls back to Shepard functions (the default when None).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub condition_limit: Option<f64>,
}

/// How a trial ended. It reads back from its JSON record bit for bit ([`crate::batch::floats`]).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Trial {
    /// None when the run completed; otherwise "refused: …" or why it stopped, one line.
    pub failure: Option<String>,
    /// The case's error (NaN unless the run completed): the first of `measures`, or the one a
    /// comparison chose ([`crate::compare::plan::Plan::measure`]).
    #[serde(deserialize_with = "floats::f64_or_nan")]
    pub error: f64,
    /// Every error measure of the case by name ([`CaseKind::measures`]; empty unless the run
    /// completed).
    #[serde(deserialize_with = "floats::named")]
    pub measures: Vec<(String, f64)>,
    /// Fluid particles at the end (0 when refused).
    pub particles: usize,
    pub steps: u64,
    /// Simulated time reached (s).
    #[serde(deserialize_with = "floats::f64_or_nan")]
    pub end_time: f64,
    pub fallback_rows: u64,
    /// Wall time (s), trials running two at a time: for the reader, not a benchmark.
    #[serde(deserialize_with = "floats::f64_or_nan")]
    pub wall_seconds: f64,
    /// The self-converging cases' measured quantities at every output, dimensionless (over D
    /// or R; angles in radians), by measure name: what the difference to the finest run is
    /// taken of ([`crate::report::rms_difference`]). Empty for the other cases.
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "floats::named_series"
    )]
    pub series: Vec<(String, Vec<f64>)>,
    /// Fluid particles behind a wall line, counted every step before any correction
    /// (particle × step), in a case whose runs go on past them (the mould filling, whose
    /// study gates them instead); any other case's run stops at the first.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub penetrations: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

impl Trial {
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }

    pub fn refused(&self) -> bool {
        self.failure
            .as_deref()
            .is_some_and(|f| f.starts_with("refused: "))
    }

    fn refused_because(reason: String) -> Self {
        Self {
            failure: Some(format!("refused: {reason}")),
            error: f64::NAN,
            ..Self::default()
        }
    }
}

/// The case's scene for `variant` at `setting`, with `knobs` applied (the sound-speed knob in
/// units of the case's flow speed U, m/s).
pub fn scene(setting: &Setting, variant: &Discretisation, knobs: &Knobs) -> Scene {
    case_and_scene(setting, variant, knobs).1
}

/// The case at `setting` and its scene for `variant` with `knobs` applied.
fn case_and_scene(
    setting: &Setting,
    variant: &Discretisation,
    knobs: &Knobs,
) -> (Box<dyn Case>, Scene) {
    let case = setting.case.at(setting, variant);
    let mut scene = case.scene(setting.end_time);
    apply(&mut scene, variant, knobs, case.flow_speed());
    (case, scene)
}

/// Turns `scene` into `variant`'s with `knobs` (the sound-speed knob in units of
/// `flow_speed`, m/s).
fn apply(scene: &mut Scene, variant: &Discretisation, knobs: &Knobs, flow_speed: f64) {
    scene.method.kernel = variant.kernel;
    scene.method.h_over_dx = knobs
        .h_over_dx
        .unwrap_or_else(|| h_over_dx(variant.kernel, variant.approximation));
    if let Some(cfl) = knobs.cfl {
        scene.run.cfl = cfl;
    }
    for region in &mut scene.fluids {
        region.jitter = knobs.jitter;
        region.jitter_seed = JITTER_SEED;
    }
    if let Some(f) = knobs.c0_factor {
        scene.material.c0 = Some(f * flow_speed);
        scene.material.kappa = None;
    }
    if let Some(mu) = knobs.mu {
        scene.material.mu = Some(mu);
    }
    if let (Some(m), Some(c0)) = (knobs.c0_multiple, scene.material.c0) {
        scene.material.c0 = Some(m * c0);
    }
    if let Some(mass) = knobs.mass {
        scene.method = scene.method.clone().with_mass(mass);
    }
    if let Some(s) = knobs.stabilisers {
        scene.method = s.apply(scene.method.clone());
        scene.safeguards.wall_clearance = s.clearance;
    }
    if let Some(limit) = knobs.condition_limit {
        scene.safeguards.condition_limit = limit;
    }
}

/// Kinetic and total (kinetic + potential above `datum` + elastic) energy of the fluid (J/m),
/// from [`Simulation::diagnostics`] with its potential (measured from y = 0) moved to `datum`.
fn energies(sim: &Simulation, datum: f64) -> (f64, f64) {
    let d = sim.diagnostics();
    let potential = d.potential + d.mass * sim.params.gravity.y * datum;
    (d.kinetic, d.kinetic + potential + d.elastic)
}

/// The judge of a trial: the energy bound at every output, the penetration and Δt-collapse
/// judges at every step.
struct Judge {
    /// The total energy at t = 0 above `datum`; no bound where an inlet brings the energy in.
    bound: Option<f64>,
    datum: f64,
    stop_at_penetration: bool,
    collapse: CollapseJudge,
}

impl Judge {
    fn output(&self, s: &Simulation) -> Result<(), String> {
        let (kinetic, _) = energies(s, self.datum);
        match self.bound {
            Some(e0) if kinetic > 2.0 * e0 => Err(format!(
                "kinetic energy {kinetic:.3e} J/m exceeds twice the initial total energy \
                 {e0:.3e} J/m at t = {:.4e} s",
                s.time
            )),
            _ => Ok(()),
        }
    }

    fn step(&mut self, s: &Simulation) -> Result<(), String> {
        if self.stop_at_penetration && s.counts.penetrations > 0 {
            return Err(format!(
                "a fluid particle behind a wall at step {} (t = {:.4e} s)",
                s.steps, s.time
            ));
        }
        self.collapse.judge(s)
    }
}

/// A trial's observer: the case's measurer, then the judge.
struct TrialObserver<'a> {
    measurer: Box<dyn Measurer + 'a>,
    judge: Judge,
}

impl Observer for TrialObserver<'_> {
    fn output(&mut self, s: &Simulation) -> Result<(), String> {
        self.measurer.output(s);
        self.judge.output(s)
    }

    fn step(&mut self, s: &Simulation, _next_output: f64) -> Result<(), String> {
        self.judge.step(s)
    }
}

/// Whether energy comes into the scene's fluid from outside: through an inlet, a wall sliding
/// along itself, or a body force along a periodic axis (whose potential energy has no datum).
fn driven(scene: &Scene) -> bool {
    let along_period = scene.run.periodic.is_some_and(|p| {
        (p.x.is_some() && scene.gravity[0] != 0.0) || (p.y.is_some() && scene.gravity[1] != 0.0)
    });
    !scene.inlets.is_empty() || scene.walls.iter().any(|w| w.velocity != [0.0, 0.0]) || along_period
}

/// Runs one trial.
pub fn run_trial(setting: &Setting, variant: &Discretisation, knobs: &Knobs) -> Trial {
    let start = Instant::now();
    let (case, scene) = case_and_scene(setting, variant, knobs);
    // an inlet, a sliding wall or a body force along a periodic axis brings energy in (the
    // mould starts empty, the channels start from rest): no runaway bound from t = 0
    let energy_bound = !driven(&scene);
    let mut sim = match scene.build() {
        Ok(sim) => sim,
        Err(e) => return Trial::refused_because(e.to_string()),
    };
    if let Err(e) = case.initial_state(&mut sim) {
        return Trial::refused_because(e);
    }
    // potential energy above the lowest fluid particle at t = 0
    let datum = sim.pos[..sim.n_fluid]
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    let (_, e0) = energies(&sim, datum);
    let stop_at_penetration = setting.case.stops_at_penetration();
    let mut observer = TrialObserver {
        measurer: case.measurer(&sim),
        judge: Judge {
            bound: energy_bound.then_some(e0),
            datum,
            stop_at_penetration,
            collapse: CollapseJudge::default(),
        },
    };
    let sched = schedule(setting.end_time, OUTPUTS, None);
    let result = run_observed(&mut sim, &sched, Start::default(), &mut observer);
    let failure = result.err().map(|e| match e {
        RunError::Step { error, .. } => error.to_string(),
        RunError::Output(msg) => msg,
    });
    let measured = observer.measurer.finish(&sim, failure.is_none());
    let error = measured.measures.first().map_or(f64::NAN, |m| m.1);
    Trial {
        failure,
        error,
        measures: measured
            .measures
            .into_iter()
            .map(|(name, value)| (name.to_string(), value))
            .collect(),
        particles: sim.n_fluid,
        steps: sim.steps,
        end_time: sim.time,
        fallback_rows: sim.counts.fallback_rows,
        wall_seconds: start.elapsed().as_secs_f64(),
        series: setting
            .case
            .measures()
            .iter()
            .zip(measured.series)
            .map(|(m, v)| (m.0.to_string(), v))
            .collect(),
        penetrations: if stop_at_penetration {
            0
        } else {
            sim.counts.penetrations
        },
    }
}
