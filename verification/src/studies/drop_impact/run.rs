//! One run of the fluid–fluid impact: the case through the one run loop, with its budgets and
//! shape metrics at every output, the Δt-collapse judge on every step, and its pictures.

use crate::cases::drop_impact::{measure, outline, ImpactCase, ImpactShape, DETAIL_TIME};
use crate::runner::{run_case, CollapseJudge, Hooks, RunRecord};
use galsph::run::Schedule;
use galsph::simulation::{Diagnostics, Dissipation, Simulation};
use serde::Serialize;
use std::time::Instant;

/// Outputs every 0.4 ms, so that t = 0.0396 s (the paper's Figure 3) and the pictures' times
/// are outputs.
pub const OUTPUT_INTERVAL: f64 = 0.0004;

/// The budgets and the shape of one output.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Sample {
    pub shape: ImpactShape,
    /// Kinetic, potential and elastic energy (J/m).
    pub kinetic: f64,
    pub potential: f64,
    pub elastic: f64,
    /// What viscosity and each stabiliser took out since t = 0 (J/m).
    pub dissipation: Dissipation,
    /// (K + P + E + dissipated)(t) − (K + P + E)(0), over the initial kinetic energy.
    pub energy_closure: f64,
    /// |P(t) − P(0) − M g t| over |P(0)|: linear momentum against the body force's impulse.
    pub momentum_error: f64,
    /// Mass over the initial mass, less 1.
    pub mass_error: f64,
}

/// A picture's particles: (x, y, |v|) in m, m, m/s.
pub type Cloud = Vec<(f64, f64, f64)>;

/// One run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct ImpactRun {
    pub case: ImpactCase,
    #[serde(flatten)]
    pub run: RunRecord,
    pub drop_particles: usize,
    /// Particle-steps per second of the run (build and measures included).
    pub particle_steps_per_second: f64,
    pub samples: Vec<Sample>,
    /// (t, particles as (x, y, |v|)) at the pictures' times, when asked for.
    #[serde(skip)]
    pub pictures: Vec<(f64, Cloud)>,
    /// The free-surface outline at [`DETAIL_TIME`], when asked for.
    #[serde(skip)]
    pub outline: Vec<[(f64, f64); 2]>,
}

impl ImpactRun {
    /// The last sample (at the end time for a completed run).
    pub fn last(&self) -> Option<&Sample> {
        self.samples.last()
    }

    /// The worst momentum error over the outputs (NaN without any).
    pub fn worst_momentum_error(&self) -> f64 {
        // NaN for no samples, and for a NaN in any (f64::max would drop it)
        crate::report::worst(self.samples.iter().map(|s| s.momentum_error))
    }
}

/// The pictures' times (s): six stages and the paper's detail.
pub const PICTURE_TIMES: [f64; 7] = [0.0, 0.01, 0.02, 0.03, DETAIL_TIME, 0.04, 0.05];

fn energy(d: &Diagnostics) -> f64 {
    d.kinetic + d.potential + d.elastic
}

/// Runs `case` to `end_time` (s); with `pictures`, keeps the particles at [`PICTURE_TIMES`]
/// and the outline at [`DETAIL_TIME`]. A case the scene refuses is not run.
pub fn run_impact(case: &ImpactCase, end_time: f64, pictures: bool) -> ImpactRun {
    let mut out = ImpactRun {
        case: *case,
        run: RunRecord::default(),
        drop_particles: 0,
        particle_steps_per_second: f64::NAN,
        samples: Vec::new(),
        pictures: Vec::new(),
        outline: Vec::new(),
    };
    if let Some(reason) = case.refusal() {
        out.run.failure = Some(format!("refused: {reason}"));
        return out;
    }
    let start = Instant::now();
    let n_drop = case.drop_particles();
    let mut collapse = CollapseJudge::default();
    let schedule = Schedule {
        end_time,
        output_interval: OUTPUT_INTERVAL,
        max_steps: None,
    };
    let (samples, pics, outl) = (&mut out.samples, &mut out.pictures, &mut out.outline);
    // the state at t = 0, the first output
    let mut d0: Option<Diagnostics> = None;
    let (record, sim) = run_case(
        || case.build(),
        &schedule,
        &mut Hooks {
            output: |s: &Simulation| {
                let d = s.diagnostics();
                let d0 = *d0.get_or_insert(d);
                let p0 = (d0.momentum[0].powi(2) + d0.momentum[1].powi(2)).sqrt();
                let g = s.params.gravity;
                let dissipation = d.dissipation.unwrap_or_default();
                let impulse = [d0.mass * g.x * s.time, d0.mass * g.y * s.time];
                let dp = (d.momentum[0] - d0.momentum[0] - impulse[0])
                    .hypot(d.momentum[1] - d0.momentum[1] - impulse[1]);
                samples.push(Sample {
                    shape: measure(case, s, n_drop),
                    kinetic: d.kinetic,
                    potential: d.potential,
                    elastic: d.elastic,
                    dissipation,
                    energy_closure: (energy(&d) + dissipation.total() - energy(&d0)) / d0.kinetic,
                    momentum_error: dp / p0,
                    mass_error: d.mass / d0.mass - 1.0,
                });
                if pictures && PICTURE_TIMES.iter().any(|t| (t - s.time).abs() < 1e-9) {
                    let cloud = (0..s.n_fluid)
                        .map(|i| (s.pos[i].x, s.pos[i].y, s.vel[i].norm()))
                        .collect();
                    pics.push((s.time, cloud));
                }
                if pictures && (s.time - DETAIL_TIME).abs() < 1e-9 {
                    *outl = outline(case, s);
                }
                Ok(())
            },
            step: |s: &Simulation, _| collapse.judge(s),
        },
    );
    let wall = start.elapsed().as_secs_f64();
    out.run = record;
    out.drop_particles = n_drop;
    out.particle_steps_per_second = sim.n_fluid as f64 * sim.steps as f64 / wall;
    out
}
