//! The one runner every study uses for a case at one resolution: build the simulation, run it
//! on a schedule through [`galsph::run::run`], hand every output state to the case's observer,
//! catch a failure, time it, and collect the counters every run reports (neighbour rebuilds, CG
//! iterations, and how often each safeguard acted, with the wall penetrations counted before any
//! correction: [`galsph::simulation::Counters`]). A study adds only what its case
//! measures.

use galsph::run::{run, Schedule};
use galsph::simulation::{Counters, Simulation};
use serde::Serialize;
use std::time::Instant;

/// How a run ended and what it cost, the same for every case.
#[derive(Clone, Debug, Default, Serialize)]
pub struct RunRecord {
    /// Fluid particles.
    pub particles: usize,
    pub steps: u64,
    /// Simulated time reached (s).
    pub end_time: f64,
    /// None when the run reached its end; otherwise the step error, one line.
    pub failure: Option<String>,
    /// Rebuilds, CG iterations, and how often each safeguard acted, with the wall
    /// penetrations counted before any correction.
    #[serde(flatten)]
    pub counters: Counters,
    /// Wall-clock time of build and run (s).
    pub wall_seconds: f64,
}

impl RunRecord {
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }

    /// "ok", "failed: …", or "refused: …" for a case the scene does not run, for tables.
    pub fn status(&self) -> String {
        match &self.failure {
            None => "ok".into(),
            Some(f) if f.starts_with("refused: ") => f.clone(),
            Some(f) => format!("failed: {f}"),
        }
    }

    /// Wall clearance moves per particle-step (0 without walls or without a step).
    pub fn wall_corrections_per_particle_step(&self) -> f64 {
        let n = self.particles as f64 * self.steps as f64;
        if n > 0.0 {
            self.counters.wall_corrections as f64 / n
        } else {
            0.0
        }
    }
}

/// Builds a simulation with `build`, runs it on `schedule`, and calls `observe` with the state
/// at t = 0, at every output time and at the end (the run loop's outputs). Returns the record
/// and the final (or last good, on failure) simulation for end-state measures.
pub fn run_case(
    build: impl FnOnce() -> Simulation,
    schedule: &Schedule,
    observe: impl FnMut(&Simulation),
) -> (RunRecord, Simulation) {
    run_case_with_steps(build, schedule, observe, |_| {})
}

/// [`run_case`] that also calls `on_step` with the state after every step (after that step's
/// output, if it lands on one).
pub fn run_case_with_steps(
    build: impl FnOnce() -> Simulation,
    schedule: &Schedule,
    mut observe: impl FnMut(&Simulation),
    on_step: impl FnMut(&Simulation),
) -> (RunRecord, Simulation) {
    let start = Instant::now();
    let mut sim = build();
    let result = run(
        &mut sim,
        schedule,
        false,
        |s| {
            observe(s);
            Ok::<(), String>(())
        },
        on_step,
    );
    let record = RunRecord {
        particles: sim.n_fluid,
        steps: sim.steps,
        end_time: sim.time,
        failure: result.err().map(|e| e.describe()),
        counters: sim.counters(),
        wall_seconds: start.elapsed().as_secs_f64(),
    };
    (record, sim)
}

/// A schedule to `end_time` (s) with `outputs` equal output intervals.
pub fn schedule(end_time: f64, outputs: usize, max_steps: Option<u64>) -> Schedule {
    Schedule {
        end_time,
        output_interval: end_time / outputs as f64,
        max_steps,
    }
}
