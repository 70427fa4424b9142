//! The one run loop of the harness. [`run_observed`] steps a simulation on a schedule through
//! [`galsph::run::run_resumable`] and hands every output and every step to an [`Observer`]:
//! the outputs it records, the judge that stops it. [`run_case`] adds what every study run
//! reports: it builds the simulation, times the run, and collects the counters (neighbour
//! rebuilds, CG iterations, and how often each safeguard acted, with the wall penetrations
//! counted before any correction: [`galsph::simulation::Counters`]). The studies, the stability
//! trial, `compare` and `galsph run` all run through here.

use galsph::run::{run_resumable, RunError, Schedule};
use galsph::simulation::{Counters, Simulation};
use serde::Serialize;
use std::time::Instant;

/// Receives one line per finished unit of work of a study, from whichever thread finished it.
pub type Progress<'a> = &'a (dyn Fn(&str) + Sync);

/// What a run hands its states to.
pub trait Observer {
    /// The state at t = 0 (unless resumed), at every output time and at the end. An error stops
    /// the run.
    fn output(&mut self, _sim: &Simulation) -> Result<(), String> {
        Ok(())
    }
    /// The state after every step (after that step's output, if it lands on one), with the
    /// next output time. An error stops the run: the judge of a run's health.
    fn step(&mut self, _sim: &Simulation, _next_output: f64) -> Result<(), String> {
        Ok(())
    }
}

/// An [`Observer`] of two closures: `output(sim)` and `step(sim, next_output)`.
pub struct Hooks<O, S> {
    pub output: O,
    pub step: S,
}

impl<O, S> Observer for Hooks<O, S>
where
    O: FnMut(&Simulation) -> Result<(), String>,
    S: FnMut(&Simulation, f64) -> Result<(), String>,
{
    fn output(&mut self, sim: &Simulation) -> Result<(), String> {
        (self.output)(sim)
    }
    fn step(&mut self, sim: &Simulation, next_output: f64) -> Result<(), String> {
        (self.step)(sim, next_output)
    }
}

/// An observer that records every output with `output` and judges nothing.
pub fn each_output(output: impl FnMut(&Simulation)) -> impl Observer {
    watch(output, |_| {})
}

/// An observer that records every output with `output` and every step with `step`, and judges
/// nothing.
pub fn watch(
    mut output: impl FnMut(&Simulation),
    mut step: impl FnMut(&Simulation),
) -> impl Observer {
    Hooks {
        output: move |s: &Simulation| {
            output(s);
            Ok(())
        },
        step: move |s: &Simulation, _| {
            step(s);
            Ok(())
        },
    }
}

/// How a run starts: fresh or resumed, and whether a failed step keeps the state before it.
#[derive(Clone, Copy, Debug, Default)]
pub struct Start {
    /// The next output time of an interrupted run ([`galsph::run::run_resumable`]).
    pub resume: Option<f64>,
    /// Keep the state before each step, for [`RunError::Step`]'s `last_good`.
    pub keep_last_good: bool,
}

/// Runs `sim` on `schedule`, handing its states to `observer`.
pub fn run_observed(
    sim: &mut Simulation,
    schedule: &Schedule,
    start: Start,
    observer: &mut dyn Observer,
) -> Result<(), RunError<String>> {
    let observer = std::cell::RefCell::new(observer);
    run_resumable(
        sim,
        schedule,
        start.resume,
        start.keep_last_good,
        |s| observer.borrow_mut().output(s),
        |s, next| observer.borrow_mut().step(s, next),
    )
}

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

    /// "ok (1200 steps, 3.4 s)", "failed: … (…)": a progress line's tail.
    pub fn summary(&self) -> String {
        format!(
            "{} ({} steps, {:.1} s)",
            self.status(),
            self.steps,
            self.wall_seconds
        )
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

/// Builds a simulation with `build`, runs it on `schedule` through [`run_observed`], and
/// returns the record and the final (or last good, on failure) simulation for end-state
/// measures.
pub fn run_case(
    build: impl FnOnce() -> Simulation,
    schedule: &Schedule,
    observer: &mut dyn Observer,
) -> (RunRecord, Simulation) {
    let start = Instant::now();
    let mut sim = build();
    let result = run_observed(&mut sim, schedule, Start::default(), observer);
    let record = RunRecord {
        particles: sim.n_fluid,
        steps: sim.steps,
        end_time: sim.time,
        // an observer's stop reads "output failed: …" here (the reports' wording so far)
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

/// A step shorter than this fraction of the first step is a Δt collapse.
pub const DT_COLLAPSE: f64 = 0.01;

/// The Δt-collapse judge of a run: the first full step's Δt, and every later step against it.
#[derive(Clone, Copy, Debug, Default)]
pub struct CollapseJudge {
    first: Option<f64>,
}

impl CollapseJudge {
    /// Judges the step that led to `sim`'s state. A step cut short to land on an output time
    /// (or the end: [`Simulation::dt_cap_time`]) is neither judged nor taken as the first.
    pub fn judge(&mut self, sim: &Simulation) -> Result<(), String> {
        let capped = (sim.time - sim.dt_cap_time).abs() <= 1e-12 * sim.time.abs().max(1e-300);
        if capped {
            return Ok(());
        }
        let first = *self.first.get_or_insert(sim.dt_prev);
        if sim.dt_prev < DT_COLLAPSE * first {
            return Err(format!(
                "Δt collapse: Δt = {:.3e} s at step {} (t = {:.4e} s), the first step's {:.3e} s",
                sim.dt_prev, sim.steps, sim.time, first
            ));
        }
        Ok(())
    }
}
