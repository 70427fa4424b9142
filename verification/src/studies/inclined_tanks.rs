//! `galsph report inclined_tanks`: water at rest in tanks with one inclined side
//! ([`crate::cases::inclined_tank`]) at 30°, 45° and 60°, and at 90° (the same tank with a
//! vertical side, the lattice-aligned control), for 10 s with every scene default. The exact
//! solution is rest. Each run records its kinetic energy after every step, counts the fluid
//! particle-steps behind a wall (before any correction) and keeps the energy budget, so that
//! the walls' work on the fluid is measured. None of these tanks tuned a default: every gate
//! is held out.

use crate::cases::inclined_tank::{kinetic_over_mgh, pressure_error, InclinedTank, END_TIME};
use crate::cases::{Discretisation, Stabilisation};
use crate::report::{fmt_num, worst, Curve, Gate, Level, ParticlePlot, Plot, Table, XyPlot};
use crate::runner::{run_case, schedule, watch, RunRecord};
use crate::studies::hydrostatic::kinetic_quarter_ratio;
use crate::studies::{Progress, Study};
use galsph::physics::DensityDiffusionForm;
use rayon::prelude::*;
use serde::Serialize;

/// KE/(M g H) throughout (issue #47's gate).
pub const KINETIC_LIMIT: f64 = 1e-6;
/// The pressure's L2 error over ρ₀gH at the end.
pub const PRESSURE_LIMIT: f64 = 0.01;
/// The inclined sides' angles (degrees); 90° is the control.
pub const ANGLES: [f64; 3] = [30.0, 45.0, 60.0];
const CONTROL: f64 = 90.0;
const RECOMMENDED: &str = "recommended";
const HYDROSTATIC_DIFFUSION: &str = "hydrostatic δ-SPH form";
/// Outputs per second (the pressure error and the particle pictures).
const OUTPUTS_PER_SECOND: f64 = 10.0;

#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// H/dx.
    pub resolution: f64,
    /// Simulated time (s).
    pub end_time: f64,
    /// Steps of the 90° control, the still column's long run, where it runs past
    /// `end_time` (a million with `--full`).
    pub control_steps: Option<u64>,
}

/// KE/(M g H) of the still column throughout (issue #47's gate).
pub const COLUMN_KINETIC_LIMIT: f64 = 1e-8;

/// One tank's run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct TankRun {
    pub case: InclinedTank,
    /// "recommended", or the variant's label.
    pub variant: &'static str,
    pub run: RunRecord,
    /// The largest KE/(M g H) over every step.
    pub peak_kinetic: f64,
    /// The time-weighted mean KE over the last quarter of the run over that over the third
    /// (the hydrostatic study's measure of growth).
    pub quarter_ratio: f64,
    /// KE/(M g H) at the end.
    pub end_kinetic: f64,
    /// The time of the peak (s).
    pub peak_time: f64,
    /// The pressure's L2 error over ρ₀gH at the end.
    pub pressure_error: f64,
    /// The walls' work on the fluid over M g H (the budget's W; 0 for a wall at rest).
    pub wall_work: f64,
    /// Fluid particle-steps behind a wall, counted before any correction.
    pub penetrations: u64,
    /// (t, KE/(M g H)) after every step, thinned to at most 2 000 points (not in
    /// metrics.json: the plots have it).
    #[serde(skip)]
    pub kinetic: Vec<(f64, f64)>,
    /// The fluid particles at the end, (x, y, |v|) (for the picture).
    #[serde(skip)]
    pub particles: Vec<(f64, f64, f64)>,
}

/// Runs `case` for `end_time` seconds or `max_steps` steps, whichever comes first.
pub fn run(
    case: InclinedTank,
    variant: &'static str,
    end_time: f64,
    max_steps: Option<u64>,
) -> TankRun {
    let outputs = (end_time * OUTPUTS_PER_SECOND).round().max(1.0) as usize;
    let scene = case.scene_with_outputs(end_time, end_time / outputs as f64);
    let start = scene.build().expect("the inclined tank's scene is valid");
    let mgh = start.diagnostics().mass
        * crate::cases::inclined_tank::G
        * crate::cases::inclined_tank::DEPTH;
    let mut kinetic = vec![(0.0, kinetic_over_mgh(&start))];
    let (record, sim) = run_case(
        || start,
        &schedule(end_time, outputs, max_steps),
        &mut watch(|_| {}, |s| kinetic.push((s.time, kinetic_over_mgh(s)))),
    );
    let (peak_time, peak_kinetic) = kinetic.iter().copied().fold(
        (0.0, f64::NEG_INFINITY),
        |a, b| if b.1 > a.1 { b } else { a },
    );
    let end_kinetic = kinetic.last().map_or(f64::NAN, |k| k.1);
    let quarter_ratio = kinetic_quarter_ratio(&kinetic, kinetic.last().map_or(0.0, |k| k.0));
    let stride = (kinetic.len() / 2000).max(1);
    let thinned = kinetic.iter().step_by(stride).copied().collect();
    let d = sim.diagnostics();
    TankRun {
        case,
        variant,
        peak_kinetic,
        quarter_ratio,
        end_kinetic,
        peak_time,
        pressure_error: pressure_error(&sim),
        wall_work: d.wall_work.unwrap_or(f64::NAN) / mgh,
        penetrations: record.counters.penetrations,
        particles: (0..sim.n_fluid)
            .map(|i| (sim.pos[i].x, sim.pos[i].y, sim.vel[i].norm()))
            .collect(),
        kinetic: thinned,
        run: record,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<TankRun>,
}

impl Runs {
    /// The recommended scheme's inclined tanks (not the control), by angle.
    pub fn inclined(&self) -> Vec<&TankRun> {
        self.runs
            .iter()
            .filter(|r| r.case.angle_deg != CONTROL && r.variant == RECOMMENDED)
            .collect()
    }

    /// The 90° control's run.
    pub fn control(&self) -> Option<&TankRun> {
        self.runs
            .iter()
            .find(|r| r.case.angle_deg == CONTROL && r.variant == RECOMMENDED)
    }
}

pub struct InclinedTanks;

impl Study for InclinedTanks {
    const NAME: &'static str = "inclined_tanks";
    const ABOUT: &'static str =
        "water at rest in tanks with a side inclined at 30°, 45°, 60° (and 90°): kinetic energy, particles behind the wall, pressure";
    const TITLE: &'static str = "Water at rest beside an inclined wall";
    const SUMMARY: &'static str = "Water 0.5 m deep at rest in a tank with a vertical wall, a \
        0.5 m flat bottom and a free-slip side inclined at 30°, 45° or 60° to the horizontal, \
        whose dummy walls are not aligned with the particle lattice, and the same tank with a \
        vertical side (90°) as the lattice-aligned control; every scene default (eq. 17's \
        densities, the recommended scheme, dummy walls, CFL 0.2), no relaxation of the \
        particles before t = 0. The exact solution is rest with p = ρ₀g(H − y): each run \
        measures how far it moves from it, its kinetic energy after every step, the fluid \
        particle-steps behind a wall, the pressure error at the end and the walls' work. With \
        --full the control runs a million steps, the still column's long run. The 45° tank \
        runs again with the density diffusion's hydrostatic form, which leaves the \
        stratification alone. No tank tuned a default: every gate is held out.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        let (resolution, end_time, control_steps) = match level {
            Level::Quick => (8.0, 2.0, None),
            Level::Default => (20.0, END_TIME, None),
            Level::Full => (20.0, END_TIME, Some(1_000_000)),
        };
        Config {
            resolution,
            end_time,
            control_steps,
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let d = Discretisation::scene_defaults();
        let mut jobs: Vec<(f64, &'static str, Stabilisation)> = ANGLES
            .iter()
            .chain(&[CONTROL])
            .map(|&angle| (angle, RECOMMENDED, Stabilisation::recommended()))
            .collect();
        // the density diffusion in the form that leaves the hydrostatic density alone, on the
        // middle angle: whether the gradient form's diffusion of the stratification is what
        // moves the water
        jobs.push((
            ANGLES[1],
            HYDROSTATIC_DIFFUSION,
            Stabilisation::recommended().with(|s| {
                if let Some(x) = s.density_diffusion.as_mut() {
                    x.form = DensityDiffusionForm::Hydrostatic;
                }
            }),
        ));
        let runs = jobs
            .into_par_iter()
            .map(|(angle, variant, stabilisers)| {
                let case = InclinedTank {
                    energy_budget: true,
                    stabilisers,
                    ..InclinedTank::study(angle, cfg.resolution, &d)
                };
                let long = cfg
                    .control_steps
                    .filter(|_| angle == CONTROL && variant == RECOMMENDED);
                let r = match long {
                    // the control's long run: its steps, whatever time they take (Δt is
                    // about 0.2 h / c₀ = 2.9e-4 s at H/dx = 20)
                    Some(steps) => run(case, variant, 1e-3 * steps as f64, Some(steps)),
                    None => run(case, variant, cfg.end_time, None),
                };
                progress(&format!("{angle}°, {variant}: {}", r.run.summary()));
                r
            })
            .collect();
        Runs { runs }
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let rs = runs.inclined();
        let complete = rs.len() == ANGLES.len() && rs.iter().all(|r| r.run.completed());
        let judged = |r: &TankRun, x: f64| if r.run.completed() { x } else { f64::NAN };
        let control = runs.control();
        let of_control =
            |f: &dyn Fn(&TankRun) -> f64| control.map_or(f64::NAN, |r| judged(r, f(r)));
        let control_run = match cfg.control_steps {
            Some(n) => format!("{n} steps"),
            None => format!("{} s", fmt_num(cfg.end_time)),
        };
        vec![
            Gate::at_most(
                format!("the 90° control, a still column, {control_run}: the largest KE/(M g H) after any step"),
                of_control(&|r| r.peak_kinetic),
                COLUMN_KINETIC_LIMIT,
            ),
            Gate::at_most(
                format!("the 90° control, {control_run}: mean KE of the last quarter over the third's (not growing)"),
                of_control(&|r| r.quarter_ratio),
                1.0,
            ),
            Gate::at_least(
                format!(
                    "{} s complete at every angle (1 = yes)",
                    fmt_num(cfg.end_time)
                ),
                f64::from(u8::from(complete)),
                1.0,
            ),
            Gate::at_most(
                "the largest KE/(M g H) after any step, every angle",
                worst(rs.iter().map(|r| judged(r, r.peak_kinetic))),
                KINETIC_LIMIT,
            ),
            Gate::at_most(
                "fluid particle-steps behind a wall, every angle",
                worst(rs.iter().map(|r| judged(r, r.penetrations as f64))),
                0.0,
            ),
            Gate::at_most(
                "the pressure's L2 error over ρ₀gH at the end, every angle",
                worst(rs.iter().map(|r| judged(r, r.pressure_error))),
                PRESSURE_LIMIT,
            ),
        ]
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        let mut t = Table::new([
            "side",
            "variant",
            "particles",
            "steps",
            "status",
            "max KE/(M g H)",
            "at t (s)",
            "KE/(M g H) at the end",
            "last quarter / third",
            "particle-steps behind a wall",
            "pressure L2 error",
            "walls' work / (M g H)",
        ]);
        for r in &runs.runs {
            t.row([
                if r.case.angle_deg == CONTROL {
                    "90° (control)".to_string()
                } else {
                    format!("{}°", r.case.angle_deg)
                },
                r.variant.to_string(),
                r.run.particles.to_string(),
                r.run.steps.to_string(),
                r.run.status(),
                fmt_num(r.peak_kinetic),
                fmt_num(r.peak_time),
                fmt_num(r.end_kinetic),
                fmt_num(r.quarter_ratio),
                r.penetrations.to_string(),
                fmt_num(r.pressure_error),
                fmt_num(r.wall_work),
            ]);
        }
        format!(
            "## Setup\n\nH = 0.5 m, B = 0.5 m, ρ₀ = 1000 kg/m³, g = 9.81 m/s², c₀ = {} m/s, \
             inviscid; H/dx = {}, linear MLS W_V, cubic spline, h = 1.3 dx, dummy free-slip \
             walls, lumped mass, CFL 0.2, {} s. The fluid starts on the square lattice inside \
             the tank, at rest, with eq. 17's densities.{}\n\n## The tanks\n\n{}",
            fmt_num(InclinedTank::c0()),
            cfg.resolution,
            fmt_num(cfg.end_time),
            cfg.control_steps.map_or(String::new(), |n| format!(
                " The 90° control, a still column, runs {n} steps instead (its long run)."
            )),
            t.to_markdown()
        )
    }

    fn plots(_cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let label = |r: &TankRun| {
            if r.case.angle_deg == CONTROL {
                "90° (control)".to_string()
            } else {
                format!("{}°", r.case.angle_deg)
            }
        };
        let mut plots = vec![Plot::Xy(XyPlot {
            stem: "kinetic_energy".into(),
            title: "KE/(M g H) after every step".into(),
            x_label: "t (s)".into(),
            y_label: "KE / (M g H)".into(),
            curves: runs
                .runs
                .iter()
                .map(|r| Curve {
                    label: if r.variant == RECOMMENDED {
                        label(r)
                    } else {
                        format!("{}, {}", label(r), r.variant)
                    },
                    points: r.kinetic.clone(),
                    dots: false,
                })
                .collect(),
            log_y: true,
            equal_aspect: false,
        })];
        for r in runs.inclined() {
            plots.push(Plot::Particles(ParticlePlot {
                stem: format!("particles_{}", r.case.angle_deg),
                title: format!("the fluid at the end, {} side", label(r)),
                value_label: "|v| (m/s)".into(),
                particles: r.particles.clone(),
                overlays: vec![("wall".into(), r.case.wall_points())],
                range: None,
            }));
        }
        plots
    }
}
