//! The paper's fluid–fluid impact (`galsph report drop_impact`, §4, Figures 1–3): conservation
//! budgets, shape metrics and their self-convergence, variants at the paper's resolution, and
//! pictures like its Figure 2. The case and its reconstructed geometry are in
//! [`crate::cases::drop_impact`].

/// The report's prose (`drop_impact.md`).
const PROSE: Template = Template(include_str!("drop_impact.md"));

pub mod run;

use crate::cases::drop_impact::{ImpactCase, Pool, DETAIL_TIME, PAPER_RESOLUTION};
use crate::cases::Stabilisation;
use crate::report::{
    col, fmt_num, self_convergence_series, self_convergence_table, table_of, Column, Curve, Gate,
    Level, LogLogPlot, ParticlePlot, Plot, SelfConvergence, Template, XyPlot,
};
use crate::studies::safeguard_share::safeguard_gates;
use crate::studies::{Progress, Study};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use rayon::prelude::*;
use run::{run_impact, ImpactRun, Sample};
use serde::Serialize;

pub use crate::cases::drop_impact::END_TIME;

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// D/dx of the self-convergence runs, coarsest first (the finest is the reference).
    pub resolutions: Vec<f64>,
    /// End time of every run (s).
    pub end_time: f64,
    /// (approximation, weighting, kernel) run at the paper's resolution.
    pub variants: Vec<(ApproxKind, WeightingKind, KernelKind)>,
    /// Mass treatments besides the lumped one, with linear MLS (W_V).
    pub masses: Vec<MassTreatment>,
    /// The metrics whose self-convergence is gated.
    pub gated_convergence: Vec<&'static str>,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        use ApproxKind::*;
        use KernelKind::*;
        use WeightingKind::*;
        // every approximation but the Galerkin-form classic SPH with the cubic spline, and
        // linear MLS (W_V) with every kernel; --full adds every approximation (the Galerkin-form
        // classic SPH too) with every kernel: the report's 20-minute budget
        let approximations = [
            (SymmetricSph, Volume),
            (ClassicSph, Volume),
            (CorrectedSph, Volume),
            (MlsLinear, Kernel),
            (MlsLinear, Volume),
            (MlsQuadratic, Volume),
        ];
        let kernels = [CubicSpline, QuinticSpline, WendlandC2];
        let every: Vec<_> = kernels
            .iter()
            .flat_map(|&k| approximations.iter().map(move |&(a, w)| (a, w, k)))
            .collect();
        let variants: Vec<_> = every
            .iter()
            .copied()
            .filter(|&(a, w, k)| {
                (k == CubicSpline && a != ClassicSph) || (a, w) == (MlsLinear, Volume)
            })
            .collect();
        match level {
            Level::Quick => Self {
                resolutions: vec![12.5, 25.0, 50.0],
                end_time: 0.018,
                variants: vec![],
                masses: vec![],
                // the crater has not opened by t = 0.018 s (its depth is 0 in every run), so
                // its convergence is 0/0 at this level and left out
                gated_convergence: vec!["crown height", "drop penetration"],
            },
            Level::Default => Self {
                resolutions: vec![12.5, PAPER_RESOLUTION, 50.0],
                end_time: END_TIME,
                variants,
                masses: vec![
                    MassTreatment::RowSum,
                    MassTreatment::Consistent,
                    MassTreatment::Mixed(0.5),
                ],
                gated_convergence: METRICS.iter().map(|m| m.0).collect(),
            },
            Level::Full => Self {
                resolutions: vec![12.5, PAPER_RESOLUTION, 50.0, 100.0],
                end_time: END_TIME,
                variants: every,
                masses: vec![
                    MassTreatment::RowSum,
                    MassTreatment::Consistent,
                    MassTreatment::Mixed(0.5),
                ],
                gated_convergence: METRICS.iter().map(|m| m.0).collect(),
            },
        }
    }
}

/// The study's runs.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    /// The gated configuration (linear MLS W_V, cubic spline, recommended scheme, free pool)
    /// at every resolution.
    pub convergence: Vec<ImpactRun>,
    /// Variants at the paper's resolution: approximations × kernels, mass treatments, the
    /// paper's scheme, the tank.
    pub variants: Vec<ImpactRun>,
}

/// Every run, two at a time, the finest first: at these particle counts two runs on a thread
/// each get through more particle-steps than one run on both threads, and each run's results
/// are the same bits however it is scheduled (its wall time is of shared cores).
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    let finest = *cfg.resolutions.last().unwrap();
    let base = ImpactCase::paper(PAPER_RESOLUTION);
    let mut variants: Vec<ImpactCase> = cfg
        .variants
        .iter()
        .map(|&(approximation, weighting, kernel)| ImpactCase {
            approximation,
            weighting,
            kernel,
            ..base
        })
        .filter(|c| !is_gated(c))
        .collect();
    variants.extend(cfg.masses.iter().map(|&mass| ImpactCase { mass, ..base }));
    if !cfg.variants.is_empty() {
        variants.push(ImpactCase {
            stabilisers: Stabilisation::paper(),
            ..base
        });
        variants.push(ImpactCase {
            pool: Pool::Tank,
            ..base
        });
    }
    // (case, pictures): the convergence runs from the finest down, then the variants
    let jobs: Vec<(ImpactCase, bool)> = cfg
        .resolutions
        .iter()
        .rev()
        .map(|&n| {
            let pictures = n == PAPER_RESOLUTION || n == finest;
            (ImpactCase::paper(n), pictures)
        })
        .chain(variants.into_iter().map(|c| (c, false)))
        .collect();
    let mut runs: Vec<ImpactRun> = jobs
        .par_iter()
        .map(|(case, pictures)| {
            let r = run_impact(case, cfg.end_time, *pictures);
            progress(&format!(
                "{}, D/dx = {}: {}",
                label(case),
                case.resolution,
                describe(&r)
            ));
            r
        })
        .collect();
    let variants = runs.split_off(cfg.resolutions.len());
    runs.reverse();
    Runs {
        convergence: runs,
        variants,
    }
}

/// The gated configuration at any resolution.
fn is_gated(c: &ImpactCase) -> bool {
    let p = ImpactCase::paper(c.resolution);
    (
        c.approximation,
        c.weighting,
        c.kernel,
        c.mass,
        c.pool,
        c.stabilisers,
    ) == (
        p.approximation,
        p.weighting,
        p.kernel,
        p.mass,
        p.pool,
        p.stabilisers,
    )
}

fn describe(r: &ImpactRun) -> String {
    match &r.run.failure {
        None => format!("{} steps, {:.1} s", r.run.steps, r.run.wall_seconds),
        Some(f) => format!("FAILED: {f}"),
    }
}

/// "mls_linear W_V, cubic_spline" and whatever differs from the gated configuration.
pub fn label(c: &ImpactCase) -> String {
    let weighting = match c.approximation {
        ApproxKind::MlsLinear | ApproxKind::MlsQuadratic => format!(" {}", c.weighting.name()),
        _ => String::new(),
    };
    let mut s = format!("{}{weighting}, {}", c.approximation.name(), c.kernel.name());
    if c.mass != MassTreatment::Lumped {
        s += &format!(", {} mass", c.mass.name());
    }
    if c.stabilisers != Stabilisation::recommended() {
        s += &format!(", {}", c.stabilisers.label());
    }
    if c.pool == Pool::Tank {
        s += ", tank with gravity";
    }
    s
}

/// The run at the paper's resolution in the gated configuration.
fn gated(runs: &Runs) -> Option<&ImpactRun> {
    runs.convergence
        .iter()
        .find(|r| r.case.resolution == PAPER_RESOLUTION)
}

/// A quantity of a sample.
type Measure = fn(&Sample) -> f64;

/// The metrics whose self-convergence the study measures: name and value of a sample (m).
const METRICS: [(&str, Measure); 3] = [
    ("crater depth", |s| s.shape.crater_depth),
    ("crown height", |s| s.shape.crown_height),
    ("drop penetration", |s| s.shape.drop_penetration),
];

/// Each metric's self-convergence over the resolution series, over D.
pub fn convergence(runs: &Runs) -> Vec<SelfConvergence> {
    let resolutions: Vec<f64> = runs.convergence.iter().map(|r| r.case.resolution).collect();
    METRICS
        .iter()
        .map(|&(name, f)| {
            let series: Vec<Option<Vec<f64>>> = runs
                .convergence
                .iter()
                .map(|r| r.run.completed().then(|| r.samples.iter().map(f).collect()))
                .collect();
            let diameter = runs
                .convergence
                .first()
                .map_or(f64::NAN, |r| r.case.diameter);
            SelfConvergence::new(name, resolutions.clone(), &series, diameter)
        })
        .collect()
}

/// The pass/fail criteria (linear MLS W_V, cubic spline, the paper's resolution).
pub fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
    let mut g = Vec::new();
    let Some(r) = gated(runs) else {
        return g;
    };
    let done = |f: &dyn Fn(&Sample) -> f64| {
        if r.run.completed() {
            r.last().map_or(f64::NAN, f)
        } else {
            f64::NAN
        }
    };
    let at = format!(
        "mls_linear W_V, D/dx = {PAPER_RESOLUTION}, t = {} s",
        cfg.end_time
    );
    g.push(Gate::at_most(
        format!("{at}: energy budget closure |K + P + E + dissipated − E₀| / K₀"),
        done(&|s| s.energy_closure.abs()),
        CLOSURE_LIMIT,
    ));
    let worst_momentum = if r.run.completed() {
        r.worst_momentum_error()
    } else {
        f64::NAN
    };
    // the forces cancel in pairs; what is left is the rounding of the N-term sums of the
    // momentum and of M g t, about ε √N of |P₀| per step, random-walking over the steps
    let roundoff = 10.0 * f64::EPSILON * (r.run.particles as f64 * r.run.steps as f64).sqrt();
    g.push(Gate::at_most(
        format!(
            "{at}: momentum budget |P − P₀ − M g t| / |P₀|, worst over the run (limit 10 ε \
             √(N steps))"
        ),
        worst_momentum,
        roundoff,
    ));
    g.extend(safeguard_gates(&at, &r.run, r.case.resolution, "D"));
    g.push(Gate::at_most(
        format!("{at}: runs that stop (NaN, a particle lost, Δt collapse)"),
        f64::from(u8::from(!r.run.completed())),
        0.0,
    ));
    for q in convergence(runs) {
        if cfg.gated_convergence.contains(&q.name) {
            g.extend(q.gates("D/dx"));
        }
    }
    g
}

fn sample_at_end(r: &ImpactRun, f: fn(&Sample) -> f64) -> String {
    match r.last() {
        Some(s) if r.run.completed() => fmt_num(f(s)),
        _ => "—".into(),
    }
}

fn budget_columns() -> Vec<Column<ImpactRun>> {
    vec![
        col("run", |r: &ImpactRun| label(&r.case)),
        col("D/dx", |r| fmt_num(r.case.resolution)),
        col("particles", |r| r.run.particles.to_string()),
        col("steps", |r| r.run.steps.to_string()),
        col("K/K₀", |r| budget_term(r, |s| s.kinetic)),
        col("viscous/K₀", |r| {
            budget_term(r, |s| s.dissipation.viscous)
        }),
        col("hourglass/K₀", |r| {
            budget_term(r, |s| s.dissipation.hourglass)
        }),
        col("α visc./K₀", |r| {
            budget_term(r, |s| s.dissipation.artificial_viscosity)
        }),
        col("δ diffusion/K₀", |r| {
            budget_term(r, |s| s.dissipation.density_diffusion)
        }),
        col("shifting/K₀", |r| {
            budget_term(r, |s| s.dissipation.shifting)
        }),
        col("closure/K₀", |r| sample_at_end(r, |s| s.energy_closure)),
        col("momentum error (worst)", |r| {
            fmt_num(r.worst_momentum_error())
        }),
        col("mass error", |r| sample_at_end(r, |s| s.mass_error)),
    ]
    .into_iter()
    .chain(shape_and_cost_columns())
    .collect()
}

/// The shape at the end, the run's cost and its status: the last columns of both tables.
fn shape_and_cost_columns() -> Vec<Column<ImpactRun>> {
    vec![
        col("crater depth (m)", |r| {
            sample_at_end(r, |s| s.shape.crater_depth)
        }),
        col("crown height (m)", |r| {
            sample_at_end(r, |s| s.shape.crown_height)
        }),
        col("drop penetration (m)", |r| {
            sample_at_end(r, |s| s.shape.drop_penetration)
        }),
        col("fallback rows", |r| {
            r.run.counters.fallback_rows.to_string()
        }),
        col("fallback / rows", |r| {
            fmt_num(r.run.counters.fallback_fraction())
        }),
        col("splash releases / particle-step", |r| {
            fmt_num(r.run.counters.release_fraction())
        }),
        col("wall time (s)", |r| fmt_num(r.run.wall_seconds)),
        col("particle-steps/s", |r| fmt_num(r.particle_steps_per_second)),
        col("status", verdict),
    ]
}

/// A budget term at the end over the initial kinetic energy.
fn budget_term(r: &ImpactRun, f: fn(&Sample) -> f64) -> String {
    match (r.samples.first(), r.last()) {
        (Some(s0), Some(s)) if r.run.completed() => fmt_num(f(s) / s0.kinetic),
        _ => "—".into(),
    }
}

/// The largest energy-budget closure error (over K₀) of a run that counts as holding together:
/// the gate's.
pub const CLOSURE_LIMIT: f64 = 0.02;

/// The run's status, and for a run that ran through with its energy budget open by more than
/// [`CLOSURE_LIMIT`], how much energy it created or lost: such a run did not blow up, but its
/// scheme did not hold.
fn verdict(r: &ImpactRun) -> String {
    match r.last() {
        Some(s) if r.run.completed() && s.energy_closure.abs() > CLOSURE_LIMIT => format!(
            "ran through, energy budget open: {} {} K₀",
            if s.energy_closure > 0.0 {
                "created"
            } else {
                "lost"
            },
            fmt_num(s.energy_closure.abs())
        ),
        _ => r.run.status(),
    }
}

fn variant_columns() -> Vec<Column<ImpactRun>> {
    vec![
        col("variant", |r: &ImpactRun| label(&r.case)),
        col("steps", |r| r.run.steps.to_string()),
        col("closure/K₀", |r| sample_at_end(r, |s| s.energy_closure)),
        col("viscous/K₀", |r| {
            budget_term(r, |s| s.dissipation.viscous)
        }),
        col("stabilisers/K₀", |r| {
            budget_term(r, |s| s.dissipation.total() - s.dissipation.viscous)
        }),
        col("momentum error (worst)", |r| {
            fmt_num(r.worst_momentum_error())
        }),
    ]
    .into_iter()
    .chain(shape_and_cost_columns())
    .collect()
}

/// The markdown sections.
pub fn body(cfg: &Config, runs: &Runs) -> String {
    let c = ImpactCase::paper(PAPER_RESOLUTION);
    let mut s = String::new();
    s += &PROSE.fill(
        "setup",
        &[
            ("diameter", &c.diameter),
            ("speed", &c.speed),
            ("pool_width", &c.pool_width),
            ("pool_depth", &c.pool_depth),
            ("gap", &fmt_num(c.gap)),
            ("contact", &fmt_num(c.impact_time())),
            ("rho0", &c.rho0),
            ("mu", &c.mu),
            ("c0", &c.c0),
            ("re", &fmt_num(c.rho0 * c.speed * c.diameter / c.mu)),
            ("mach", &fmt_num(c.speed / c.c0)),
            ("paper_resolution", &PAPER_RESOLUTION),
            (
                "particles",
                &gated(runs).map_or("—".into(), |r| r.run.particles.to_string()),
            ),
            ("end_time", &cfg.end_time),
            ("output", &run::OUTPUT_INTERVAL),
            ("bulk", &Stabilisation::recommended().stabilisers.bulk()),
            ("detail_time", &DETAIL_TIME),
        ],
    );
    s += "\n\n";
    s += "## Budgets and shape at the end, every resolution\n\nThe study runs two runs at a \
        time, the finest first; wall times are of runs sharing the two cores.\n\n";
    s += &table_of(&budget_columns(), &runs.convergence).to_markdown();
    s += "\n## Self-convergence\n\n";
    s += "RMS over the outputs, over D:\n\n";
    s += &self_convergence_table("D/dx", &convergence(runs));
    if !runs.variants.is_empty() {
        s += "\n";
        s += &PROSE.fill(
            "variants",
            &[
                ("paper_resolution", &PAPER_RESOLUTION),
                ("closure_limit", &CLOSURE_LIMIT),
            ],
        );
        s += "\n\n";
        s += &table_of(&variant_columns(), &runs.variants).to_markdown();
    }
    s
}

/// The plots: budgets and shape over time, self-convergence, and the particle pictures.
pub fn plots(runs: &Runs) -> Vec<Plot> {
    let mut plots = Vec::new();
    if let Some(r) = gated(runs) {
        plots.push(energy_budget_plot(r));
    }
    plots.extend(time_plots(runs));
    for r in runs.convergence.iter().filter(|r| !r.pictures.is_empty()) {
        plots.extend(particle_plots(r));
    }
    plots
}

/// `f` of every sample of a run against time.
fn series(r: &ImpactRun, f: fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    r.samples.iter().map(|s| (s.shape.time, f(s))).collect()
}

/// The energy budget of the gated run over time, each term over K₀.
fn energy_budget_plot(r: &ImpactRun) -> Plot {
    let k0 = r.samples.first().map_or(f64::NAN, |s| s.kinetic);
    let terms: [(&str, Measure); 7] = [
        ("kinetic", |s| s.kinetic),
        ("elastic", |s| s.elastic),
        ("viscous dissipation", |s| s.dissipation.viscous),
        ("hourglass control", |s| s.dissipation.hourglass),
        ("density diffusion", |s| s.dissipation.density_diffusion),
        ("particle shifting", |s| s.dissipation.shifting),
        ("closure error", |s| {
            s.kinetic + s.potential + s.elastic + s.dissipation.total()
        }),
    ];
    let e0 = r
        .samples
        .first()
        .map_or(f64::NAN, |s| s.kinetic + s.potential + s.elastic);
    Plot::Xy(XyPlot {
        stem: "energy_budget".into(),
        title: format!(
            "energy budget, {}, D/dx = {PAPER_RESOLUTION}",
            label(&r.case)
        ),
        x_label: "t (s)".into(),
        y_label: "energy / K₀ (closure: total − E₀)".into(),
        curves: terms
            .iter()
            .map(|&(name, f)| Curve {
                label: name.into(),
                points: series(r, f)
                    .into_iter()
                    .map(|(t, v)| (t, if name == "closure error" { v - e0 } else { v } / k0))
                    .collect(),
                dots: false,
            })
            .collect(),
        log_y: false,
        equal_aspect: false,
    })
}

/// The energy closure, the shape measures and their self-convergence over time, per resolution.
fn time_plots(runs: &Runs) -> Vec<Plot> {
    let mut plots = Vec::new();
    plots.push(Plot::Xy(XyPlot {
        stem: "energy_closure".into(),
        title: "energy budget closure error over time".into(),
        x_label: "t (s)".into(),
        y_label: "(K + P + E + dissipated − E₀) / K₀".into(),
        curves: runs
            .convergence
            .iter()
            .map(|r| Curve {
                label: format!("D/dx = {}", r.case.resolution),
                points: series(r, |s| s.energy_closure),
                dots: false,
            })
            .collect(),
        log_y: false,
        equal_aspect: false,
    }));
    for (k, &(name, f)) in METRICS.iter().enumerate() {
        plots.push(Plot::Xy(XyPlot {
            stem: format!("shape_{k}"),
            title: format!("{name} over time"),
            x_label: "t (s)".into(),
            y_label: format!("{name} (m)"),
            curves: runs
                .convergence
                .iter()
                .map(|r| Curve {
                    label: format!("D/dx = {}", r.case.resolution),
                    points: series(r, f),
                    dots: false,
                })
                .collect(),
            log_y: false,
            equal_aspect: false,
        }));
    }
    plots.push(Plot::LogLog(LogLogPlot {
        stem: "self_convergence".into(),
        title: "difference between successive resolutions (RMS over time)".into(),
        x_label: "dx / D (the finer run)".into(),
        y_label: "difference / D".into(),
        series: self_convergence_series(&convergence(runs)),
    }));
    plots
}

/// The particle pictures of a run, one colour scale for all of them, the detail of the paper's
/// Figure 3 with the free surface drawn.
fn particle_plots(r: &ImpactRun) -> Vec<Plot> {
    let mut plots = Vec::new();
    // one colour scale for every picture of a run: 0 to the fastest particle in any
    let fastest = r
        .pictures
        .iter()
        .flat_map(|p| p.1.iter().map(|q| q.2))
        .fold(r.case.speed, f64::max);
    for (t, cloud) in &r.pictures {
        let detail = (t - DETAIL_TIME).abs() < 1e-9;
        let particles = if detail {
            // the paper's Figure 3 is a detail: the impact region
            cloud
                .iter()
                .copied()
                .filter(|p| p.0.abs() < 1.2 * r.case.diameter && p.1 > -1.4 * r.case.diameter)
                .collect()
        } else {
            cloud.clone()
        };
        let mut overlays: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        if detail {
            let inside =
                |p: &(f64, f64)| p.0.abs() < 1.2 * r.case.diameter && p.1 > -1.4 * r.case.diameter;
            overlays = r
                .outline
                .iter()
                .filter(|seg| inside(&seg[0]) && inside(&seg[1]))
                .map(|seg| (String::new(), seg.to_vec()))
                .collect();
            if let Some(o) = overlays.first_mut() {
                o.0 = "free surface (c = ½)".into();
            }
        }
        plots.push(Plot::Particles(ParticlePlot {
            stem: format!(
                "particles_{}_{}{}",
                r.case.resolution,
                (t * 1e4).round() as i64,
                if detail { "_detail" } else { "" }
            ),
            title: format!(
                "D/dx = {}, t = {} s{}",
                r.case.resolution,
                fmt_num(*t),
                if detail {
                    " (detail, the paper's Figure 3)"
                } else {
                    ""
                }
            ),
            value_label: "|v| (m/s)".into(),
            particles,
            overlays,
            range: Some((0.0, fastest)),
        }));
    }
    plots
}

/// The study (`galsph report drop_impact`).
pub struct DropImpact;

impl Study for DropImpact {
    const NAME: &'static str = "drop_impact";
    const ABOUT: &'static str = "the paper's fluid-fluid impact: budgets, shape, self-convergence";
    const TITLE: &'static str =
        "Fluid–fluid impact (the paper's first example): budgets, shape and self-convergence";
    const SUMMARY: &'static str = "A circular drop falls at 2 m/s onto a pool at rest (§4, \
        Figures 1–3, geometry reconstructed). Mass, momentum and energy budgets (with what \
        viscosity and each stabiliser dissipate) over time, the crater depth, crown height and \
        drop penetration over time and their self-convergence, variants at the paper's \
        resolution, and pictures of the velocity magnitude.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        gates(cfg, runs)
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(_: &Config, runs: &Runs) -> Vec<Plot> {
        plots(runs)
    }
}
