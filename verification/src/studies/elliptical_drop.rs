//! Monaghan's elliptical drop (`galsph report elliptical_drop`): a free surface without walls,
//! against the exact affine solution, over resolutions and approximation variants.

use crate::cases::elliptical_drop::{exact_axes, measure, DropCase, DropMetrics};
use crate::cases::Stabilisation;
use crate::report::{
    col, fit_order, fmt_num, table_of, worst, Column, Curve, Gate, Level, LogLogPlot, ParticlePlot,
    Plot, Series, Template, XyPlot, MIN_ORDER,
};
use crate::runner::{each_output, run_case, schedule, RunRecord};
use crate::studies::{Progress, Study};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::mass::MassTreatment;
use galsph::simulation::Diagnostics;
use galsph::Vector;
use rayon::prelude::*;
use serde::Serialize;

/// The time at which the drop is judged (s).
pub use crate::cases::elliptical_drop::END_TIME;

/// The report's prose (`elliptical_drop.md`).
const PROSE: Template = Template(include_str!("elliptical_drop.md"));

/// One run of the drop.
#[derive(Clone, Debug, Serialize)]
pub struct DropRun {
    pub case: DropCase,
    #[serde(flatten)]
    pub run: RunRecord,
    pub metrics: Option<DropMetrics>,
    /// |P(t) − P(0)| / Σ M|v₀|.
    pub momentum_drift: f64,
    /// (K + E)(t)/(K + E)(0) − 1: kinetic plus elastic energy, conserved without viscosity.
    pub energy_drift: f64,
    /// max |L(t) − L(0)| / Σ M|x||v| over the outputs: angular momentum about the centre.
    pub angular_drift: f64,
    /// The worst and the largest 99th-percentile κ(M) of the rows over the outputs.
    pub kappa_worst: f64,
    pub kappa_p99: f64,
    /// (t, kinetic energy J/m) at every output.
    pub kinetic: Vec<(f64, f64)>,
    /// Particle positions at a few times, for the pictures (finest runs only).
    #[serde(skip)]
    pub pictures: Vec<(f64, Vec<Vector<2>>)>,
}

/// Runs one case to `end_time`, recording diagnostics every `end_time / 20`; a case the scene
/// refuses is not run, and its row says why.
pub fn run_drop(case: &DropCase, end_time: f64, keep_pictures: bool) -> DropRun {
    if let Some(reason) = case.refusal() {
        return DropRun {
            case: *case,
            run: RunRecord {
                failure: Some(format!("refused: {reason}")),
                ..RunRecord::default()
            },
            metrics: None,
            momentum_drift: f64::NAN,
            energy_drift: f64::NAN,
            angular_drift: f64::NAN,
            kappa_worst: f64::NAN,
            kappa_p99: f64::NAN,
            kinetic: Vec::new(),
            pictures: Vec::new(),
        };
    }
    let mut kinetic = Vec::new();
    let mut pictures = Vec::new();
    let mut drift: (f64, f64, f64) = (0.0, 0.0, 0.0);
    let mut kappa: (f64, f64) = (0.0, 0.0);
    // the initial positions, diagnostics and momentum scales (linear, angular), taken at the
    // first output (t = 0)
    let mut start: Option<(Vec<Vector<2>>, Diagnostics, f64, f64)> = None;
    let (run, sim) = run_case(
        || case.build(end_time),
        &schedule(end_time, 20, None),
        &mut each_output(|s| {
            let (_, d0, p_scale, l_scale) = start.get_or_insert_with(|| {
                let p_scale = (0..s.n_fluid).map(|i| s.mass[i] * s.vel[i].norm()).sum();
                let l_scale = (0..s.n_fluid)
                    .map(|i| s.mass[i] * s.pos[i].norm() * s.vel[i].norm())
                    .sum();
                (
                    s.pos[..s.n_fluid].to_vec(),
                    s.diagnostics(),
                    p_scale,
                    l_scale,
                )
            });
            let d = s.diagnostics();
            kinetic.push((d.time, d.kinetic));
            let dp = ((d.momentum[0] - d0.momentum[0]).powi(2)
                + (d.momentum[1] - d0.momentum[1]).powi(2))
            .sqrt();
            drift.0 = drift.0.max(dp / *p_scale);
            drift.1 = (d.kinetic + d.elastic) / (d0.kinetic + d0.elastic) - 1.0;
            drift.2 = drift
                .2
                .max((d.angular_momentum - d0.angular_momentum).abs() / *l_scale);
            kappa = (kappa.0.max(d.kappa_worst), kappa.1.max(d.kappa_p99));
            let frame = kinetic.len() - 1;
            if keep_pictures && frame % 10 == 0 {
                pictures.push((d.time, s.pos[..s.n_fluid].to_vec()));
            }
        }),
    );
    let x0 = start.map(|s| s.0).unwrap_or_default();
    DropRun {
        case: *case,
        metrics: run.completed().then(|| measure(case, &x0, &sim)),
        run,
        momentum_drift: drift.0,
        energy_drift: drift.1,
        angular_drift: drift.2,
        kappa_worst: kappa.0,
        kappa_p99: kappa.1,
        kinetic,
        pictures,
    }
}

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// Particle spacings (m), coarsest first.
    pub dxs: Vec<f64>,
    /// (approximation, weighting) pairs run at every resolution.
    pub variants: Vec<(ApproxKind, WeightingKind)>,
    /// Mass treatments besides the lumped one, run with linear MLS (W_V) at every resolution.
    pub masses: Vec<MassTreatment>,
    /// How far the stability probe continues the linear-MLS run at dx = 0.025 m (s).
    pub probe_end_time: f64,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        use ApproxKind::*;
        use WeightingKind::*;
        let all = vec![
            (MlsLinear, Volume),
            (MlsLinear, Kernel),
            (MlsQuadratic, Volume),
            (MlsQuadratic, Kernel),
            (CorrectedSph, Volume),
            (ClassicSph, Volume),
            (SymmetricSph, Volume),
        ];
        match level {
            Level::Quick => Self {
                dxs: vec![0.05, 0.025],
                variants: vec![(MlsLinear, Volume)],
                masses: vec![],
                probe_end_time: PROBE_END_TIME,
            },
            // dx = 0.0125 m (20 108 particles) is behind --full: with every variant it took
            // 85 % of the study's time, which the 20-minute budget of the default report
            // cannot hold
            Level::Default => Self {
                dxs: vec![0.1, 0.05, 0.025],
                variants: all.clone(),
                masses: vec![
                    MassTreatment::RowSum,
                    MassTreatment::Consistent,
                    MassTreatment::Mixed(0.5),
                ],
                probe_end_time: PROBE_END_TIME,
            },
            Level::Full => Self {
                dxs: vec![0.1, 0.05, 0.025, 0.0125, 0.00625],
                variants: all,
                masses: vec![
                    MassTreatment::RowSum,
                    MassTreatment::Consistent,
                    MassTreatment::Mixed(0.5),
                ],
                probe_end_time: PROBE_END_TIME,
            },
        }
    }
}

/// The study's runs.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    /// Every variant at every resolution to [`END_TIME`].
    pub runs: Vec<DropRun>,
    /// The linear-MLS (W_V) run at dx = [`PROBE_DX`] continued past [`END_TIME`], when the
    /// level has one.
    pub probe: Option<DropRun>,
}

/// The spacing of the gated runs and the stability probe (m).
pub const PROBE_DX: f64 = 0.025;
/// The end of the stability probe (s): b = 3.679 m, where neighbours along the stretched axis
/// would be 3.7 dx apart if they kept their lattice order.
pub const PROBE_END_TIME: f64 = 0.02;

fn describe(r: &DropRun) -> String {
    match &r.run.failure {
        None => format!("{} steps, {:.1} s", r.run.steps, r.run.wall_seconds),
        Some(f) => format!("FAILED: {f}"),
    }
}

/// All runs of the study: every variant at every resolution from p = 0, and linear MLS (W_V)
/// also from the exact initial pressure; the mass treatments; the stability probe. The runs go
/// two at a time: at these particle counts two runs on a thread each get through more
/// particle-steps than one run on both threads, and each run's results are the same bits
/// however it is scheduled (its wall time is of shared cores).
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    // (case, end time, pictures, what the progress line calls it)
    let mut jobs: Vec<(DropCase, f64, bool, String)> = Vec::new();
    let finest = *cfg.dxs.last().unwrap();
    for &(approx, weighting) in &cfg.variants {
        let pressures: &[bool] =
            if approx == ApproxKind::MlsLinear && weighting == WeightingKind::Volume {
                &[false, true]
            } else {
                &[false]
            };
        for &exact_p in pressures {
            for &dx in &cfg.dxs {
                let mut case = DropCase::monaghan(dx, approx, weighting);
                case.exact_initial_pressure = exact_p;
                let what = format!(
                    "{} {} dx = {dx} p0 = {}",
                    approx.name(),
                    weighting.name(),
                    if exact_p { "exact" } else { "zero" },
                );
                jobs.push((case, END_TIME, dx == finest, what));
            }
        }
    }
    // the recommended scheme without the shift at the gated spacing: its particles are
    // material points, so their positions can be judged against the exact flow
    let unshifted = DropCase {
        stabilisers: Stabilisation::recommended().with(|s| s.shifting = None),
        ..DropCase::monaghan(PROBE_DX, ApproxKind::MlsLinear, WeightingKind::Volume)
    };
    jobs.push((
        unshifted,
        END_TIME,
        false,
        format!("mls_linear W_V, recommended without the shift, dx = {PROBE_DX}"),
    ));
    // the paper's scheme beside the recommended one, linear MLS W_V from p = 0
    for &dx in &cfg.dxs {
        let case = DropCase {
            stabilisers: Stabilisation::paper(),
            ..DropCase::monaghan(dx, ApproxKind::MlsLinear, WeightingKind::Volume)
        };
        jobs.push((
            case,
            END_TIME,
            false,
            format!("mls_linear W_V, paper's scheme, dx = {dx}"),
        ));
    }
    for &mass in &cfg.masses {
        for &dx in &cfg.dxs {
            let mut case = DropCase::monaghan(dx, ApproxKind::MlsLinear, WeightingKind::Volume);
            case.mass = mass;
            let what = format!("mls_linear W_V, {} mass, dx = {dx}", mass.name());
            jobs.push((case, END_TIME, false, what));
        }
    }
    // stability probe: continue the primary run past the judged time
    let probe = cfg.probe_end_time > END_TIME;
    if probe {
        let case = DropCase::monaghan(PROBE_DX, ApproxKind::MlsLinear, WeightingKind::Volume);
        let what = format!("stability probe to t = {} s", cfg.probe_end_time);
        jobs.push((case, cfg.probe_end_time, false, what));
    }
    let mut out: Vec<DropRun> = jobs
        .par_iter()
        .map(|(case, end, pictures, what)| {
            let r = run_drop(case, *end, *pictures);
            progress(&format!("{what}: {}", describe(&r)));
            r
        })
        .collect();
    let probe = probe.then(|| out.pop().expect("the probe is the last job"));
    Runs { runs: out, probe }
}

/// Linear MLS W_V, lumped mass, the recommended scheme: what a scene gets by default.
fn is_shipped(r: &DropRun) -> bool {
    r.case.stabilisers == Stabilisation::recommended()
        && r.case.approximation == ApproxKind::MlsLinear
        && r.case.weighting == WeightingKind::Volume
        && r.case.mass == MassTreatment::Lumped
}

/// The gated runs: the shipped configuration from p₀ = 0.
fn is_primary(r: &DropRun) -> bool {
    is_shipped(r) && !r.case.exact_initial_pressure
}

/// The gates: linear MLS (W_V, p₀ = 0), the recommended stabilisers; the probe's, when the
/// level has one.
pub fn gates(runs: &[DropRun], probe: Option<&DropRun>) -> Vec<Gate> {
    let primary: Vec<&DropRun> = runs.iter().filter(|r| is_primary(r)).collect();
    let at = |dx: f64| primary.iter().find(|r| (r.case.dx - dx).abs() < 1e-12);
    let metric = |dx: f64, f: &dyn Fn(&DropMetrics) -> f64| {
        at(dx).and_then(|r| r.metrics.as_ref()).map_or(f64::NAN, f)
    };
    let worst_fine = worst(
        primary
            .iter()
            .filter(|r| r.case.dx <= PROBE_DX + 1e-12)
            .map(|r| r.metrics.as_ref().map_or(f64::NAN, |m| m.rel_err_b_moments)),
    );
    let mut g = vec![
        Gate::at_most(
            "mls_linear W_V: semi-major axis b from the second moments, relative error at t = 0.0076 s, worst over dx ≤ 0.025 m",
            worst_fine,
            1e-3,
        ),
        Gate::at_most(
            "mls_linear W_V, dx = 0.025 m: semi-major axis b from the extreme particles, relative error",
            metric(PROBE_DX, &|m| m.rel_err_b_extreme),
            5e-3,
        ),
        // the shift moves particles off their material paths by design (0.69 dx at this
        // spacing), so the Lagrangian position error is judged on the run without it
        Gate::at_most(
            "mls_linear W_V, dx = 0.025 m, recommended without the shift: rms particle position \
             error (units of dx)",
            runs.iter()
                .find(|r| {
                    r.case.stabilisers.stabilisers.shifting.is_none()
                        && r.case.stabilisers.stabilisers.hourglass.is_some()
                        && (r.case.dx - PROBE_DX).abs() < 1e-12
                })
                .and_then(|r| r.metrics.as_ref())
                .map_or(f64::NAN, |m| m.rms_position_error_dx),
            0.25,
        ),
        Gate::at_most(
            "mls_linear W_V, dx = 0.025 m: momentum drift |ΔP| / Σ M|v| (limit 10 ε √steps)",
            at(PROBE_DX).map_or(f64::NAN, |r| if r.run.completed() { r.momentum_drift } else { f64::NAN }),
            at(PROBE_DX).map_or(f64::NAN, |r| momentum_roundoff(r.run.steps)),
        ),
    ];
    g.extend(velocity_gates(runs));
    g.extend(every_approximation_gate(runs));
    if let Some(p) = probe {
        g.extend(probe_gates(p));
    }
    g
}

/// The momentum drift round-off allows: the pair forces cancel exactly, so the total's
/// rounding, about ε of Σ M|v| per step, random-walks over the steps; 10 ε √steps.
fn momentum_roundoff(steps: u64) -> f64 {
    10.0 * f64::EPSILON * (steps as f64).sqrt()
}

/// The shipped scheme's field error, from the runs that start at the exact pressure: the
/// Eulerian velocity error (the shift moves particles off their material paths by design, so
/// positions do not measure it, and a start at p = 0 adds an acoustic transient of velocity
/// A₀²R²/(2c₀) that no resolution removes). At the finest resolution it must be below the
/// weakly compressible model's own O(Ma²) error, Ma = A₀R/c₀, and it must converge: its order
/// over the resolutions at least [`MIN_ORDER`].
fn velocity_gates(runs: &[DropRun]) -> Vec<Gate> {
    let series: Vec<&DropRun> = runs
        .iter()
        .filter(|r| is_shipped(r) && r.case.exact_initial_pressure)
        .collect();
    let error = |r: &DropRun| {
        r.metrics
            .as_ref()
            .filter(|_| r.run.completed())
            .map_or(f64::NAN, |m| m.rms_velocity_error)
    };
    let Some(finest) = series.iter().min_by(|a, b| a.case.dx.total_cmp(&b.case.dx)) else {
        return vec![Gate::at_most(
            "recommended scheme, exact p₀: the runs",
            f64::NAN,
            0.0,
        )];
    };
    let c = &finest.case;
    let mach = c.a0 * c.radius / c.c0;
    let (dx, e): (Vec<f64>, Vec<f64>) = series.iter().map(|r| (r.case.dx, error(r))).unzip();
    let order = if series.len() >= 2 && e.iter().all(|e| *e > 0.0) {
        fit_order(&dx, &e).0
    } else {
        f64::NAN
    };
    vec![
        Gate::at_most(
            format!(
                "mls_linear W_V, recommended scheme, exact p₀, dx = {} m: RMS velocity error / \
                 A₀R (limit Ma² = (A₀R/c₀)², the model's own error)",
                c.dx
            ),
            error(finest),
            mach * mach,
        ),
        Gate::at_least(
            format!(
                "mls_linear W_V, recommended scheme, exact p₀: observed order of the RMS velocity \
                 error over dx = {}",
                dx.iter()
                    .map(|d| format!("{d}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            order,
            MIN_ORDER,
        ),
    ]
}

/// Every approximation but the Galerkin-form classic SPH (the baseline is its symmetric form),
/// in the recommended configuration, where the level runs them: the runs that stop early.
fn every_approximation_gate(runs: &[DropRun]) -> Option<Gate> {
    let every: Vec<&DropRun> = runs
        .iter()
        .filter(|r| {
            (r.case.dx - PROBE_DX).abs() < 1e-12
                && r.case.mass == MassTreatment::Lumped
                && r.case.stabilisers == Stabilisation::recommended()
                && !r.case.exact_initial_pressure
                && r.case.approximation != ApproxKind::ClassicSph
        })
        .collect();
    if every.len() <= 1 {
        return None;
    }
    let stopped = every
        .iter()
        .filter(|r| {
            r.metrics
                .as_ref()
                .is_none_or(|m| !m.rel_err_b_moments.is_finite())
        })
        .count();
    Some(Gate::at_most(
        format!(
            "every approximation ({}), dx = 0.025 m: runs that stop before t = {END_TIME} s",
            every
                .iter()
                .map(|r| format!(
                    "{} {}",
                    r.case.approximation.name(),
                    r.case.weighting.name()
                ))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        stopped as f64,
        0.0,
    ))
}

/// The probe's gates: b and the momentum drift to its end time.
fn probe_gates(p: &DropRun) -> Vec<Gate> {
    let mut gates = Vec::new();
    let done = |f: &dyn Fn(&DropRun) -> f64| if p.run.completed() { f(p) } else { f64::NAN };
    gates.push(Gate::at_most(
        format!(
            "mls_linear W_V, dx = 0.025 m, to t = {} s: b from the second moments, relative error",
            p.run.end_time
        ),
        done(&|p| p.metrics.as_ref().map_or(f64::NAN, |m| m.rel_err_b_moments)),
        2e-3,
    ));
    gates.push(Gate::at_most(
        format!(
            "mls_linear W_V, dx = 0.025 m, to t = {} s: momentum drift |ΔP| / Σ M|v| (limit 10 ε \
             √steps)",
            p.run.end_time
        ),
        done(&|p| p.momentum_drift),
        momentum_roundoff(p.run.steps),
    ));
    gates
}

fn label(r: &DropRun) -> String {
    format!(
        "{} {}{}{}{}",
        r.case.approximation.name(),
        r.case.weighting.name(),
        match r.case.mass {
            MassTreatment::Lumped => String::new(),
            m => format!(" {} mass", m.name()),
        },
        if r.case.exact_initial_pressure {
            " (exact p0)"
        } else {
            ""
        },
        if r.case.stabilisers == Stabilisation::recommended() {
            String::new()
        } else {
            format!(" ({})", r.case.stabilisers.label())
        }
    )
}

/// A metric of a completed run for a table ("—" for a failed one).
fn metric(r: &DropRun, f: fn(&DropMetrics) -> f64) -> String {
    r.metrics
        .as_ref()
        .map_or("—".to_string(), |m| fmt_num(f(m)))
}

/// A diagnostic of a run for a table ("—" for a run the scene refused, which has none).
fn measured(r: &DropRun, f: fn(&DropRun) -> f64) -> String {
    if r.run.status().starts_with("refused: ") {
        "—".to_string()
    } else {
        fmt_num(f(r))
    }
}

/// The columns of the run table.
fn run_columns() -> Vec<Column<DropRun>> {
    vec![
        col("variant", label),
        col("dx (m)", |r| fmt_num(r.case.dx)),
        col("particles", |r| r.run.particles.to_string()),
        col("steps", |r| r.run.steps.to_string()),
        col("b err (moments)", |r| metric(r, |m| m.rel_err_b_moments)),
        col("b err (extreme)", |r| metric(r, |m| m.rel_err_b_extreme)),
        col("a err (moments)", |r| metric(r, |m| m.rel_err_a_moments)),
        col("rms pos. err / dx", |r| {
            metric(r, |m| m.rms_position_error_dx)
        }),
        col("max pos. err / dx", |r| {
            metric(r, |m| m.max_position_error_dx)
        }),
        col("rms v err / A₀R", |r| metric(r, |m| m.rms_velocity_error)),
        col("momentum drift", |r| measured(r, |r| r.momentum_drift)),
        col("(K+E) drift", |r| measured(r, |r| r.energy_drift)),
        col("angular momentum drift", |r| {
            measured(r, |r| r.angular_drift)
        }),
        col("κ(M) worst", |r| measured(r, |r| r.kappa_worst)),
        col("κ(M) p99", |r| measured(r, |r| r.kappa_p99)),
        col("fallback rows", |r| {
            r.run.counters.fallback_rows.to_string()
        }),
        col("status", |r| r.run.status()),
    ]
}

/// The study (`galsph report elliptical_drop`).
pub struct EllipticalDrop;

impl Study for EllipticalDrop {
    const NAME: &'static str = "elliptical_drop";
    const ABOUT: &'static str = "Monaghan's elliptical drop against its exact solution";
    const TITLE: &'static str =
        "Elliptical drop (Monaghan 1994): free surface against an exact solution";
    const SUMMARY: &'static str = "A circular drop stretched by v = (−A₀x, A₀y) stays an \
        ellipse; the particle semi-axes, the particle positions and the conserved quantities \
        are compared with the exact affine solution over resolutions and approximation \
        variants.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(_: &Config, runs: &Runs) -> Vec<Gate> {
        gates(&runs.runs, runs.probe.as_ref())
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(_: &Config, runs: &Runs) -> Vec<Plot> {
        plots(&runs.runs)
    }

    fn parameters(cfg: &Config) -> serde_json::Value {
        serde_json::json!({"config": cfg, "end_time_s": END_TIME})
    }

    fn results(cfg: &Config, runs: &Runs) -> serde_json::Value {
        let (_, orders) = convergence(&runs.runs);
        serde_json::json!({
            "runs": runs.runs,
            "orders_b_moments": orders,
            "stability_probe": runs.probe.as_ref().map(|p| serde_json::json!({
                "end_time_s": cfg.probe_end_time, "failure": p.run.failure, "steps": p.run.steps})),
        })
    }
}

/// The convergence of the axis error per variant: a series per variant and, for those with at
/// least three resolutions, the observed order and its r².
fn convergence(runs: &[DropRun]) -> (Vec<Series>, Vec<serde_json::Value>) {
    let mut series = Vec::new();
    let mut orders = Vec::new();
    let mut labels: Vec<String> = runs.iter().map(label).collect();
    labels.dedup();
    for l in &labels {
        let pts: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| &label(r) == l)
            .filter_map(|r| r.metrics.map(|m| (r.case.dx, m.rel_err_b_moments)))
            .collect();
        let dx: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let e: Vec<f64> = pts.iter().map(|p| p.1).collect();
        let (order, c, r2) = fit_order(&dx, &e);
        // the runs of the variant that failed have no error: the fit says over how many it is
        let given = runs.iter().filter(|r| &label(r) == l).count();
        if pts.len() >= 3 {
            orders.push(serde_json::json!({
                "variant": l, "order": order, "r2": r2, "points": pts.len(), "runs": given}));
        }
        series.push(Series {
            label: l.clone(),
            points: pts,
            fit: order.is_finite().then_some((order, c)),
        });
    }
    (series, orders)
}

/// The convergence plot, the particles over the exact ellipse, the kinetic energy.
fn plots(runs: &[DropRun]) -> Vec<Plot> {
    let (series, _) = convergence(runs);
    let mut plots = vec![Plot::LogLog(LogLogPlot {
        stem: "axis_error".into(),
        title: "elliptical drop: error of b (second moments) at t = 0.0076 s".into(),
        x_label: "dx (m)".into(),
        y_label: "relative error of b".into(),
        series,
    })];

    // particles over the exact ellipse, finest primary run, coloured by time
    if let Some(r) = runs.iter().rfind(|r| is_primary(r)) {
        let mut particles = Vec::new();
        let mut overlays = Vec::new();
        for (k, (t, pts)) in r.pictures.iter().enumerate() {
            let (a, b, _) = exact_axes(r.case.radius, r.case.a0, *t, 20_000);
            particles.extend(pts.iter().map(|p| (p.x, p.y, *t)));
            let label = if k == 0 { "exact ellipse" } else { "" };
            let outline = (0..=200)
                .map(|k| {
                    let th = k as f64 / 200.0 * std::f64::consts::TAU;
                    (a * th.cos(), b * th.sin())
                })
                .collect();
            overlays.push((label.to_string(), outline));
        }
        plots.push(Plot::Particles(ParticlePlot {
            stem: "particles".into(),
            title: format!(
                "elliptical drop, {}, dx = {} m, at {} times",
                label(r),
                r.case.dx,
                r.pictures.len()
            ),
            value_label: "t (s)".into(),
            particles,
            overlays,
            range: None,
        }));
    }
    plots.push(Plot::Xy(XyPlot {
        stem: "kinetic_energy".into(),
        title: "elliptical drop: kinetic energy".into(),
        x_label: "t (s)".into(),
        y_label: "kinetic energy (J/m)".into(),
        curves: runs
            .iter()
            .filter(|r| (r.case.dx - 0.025).abs() < 1e-12)
            .map(|r| Curve {
                label: label(r),
                points: r.kinetic.clone(),
                dots: false,
            })
            .collect(),
        log_y: false,
        equal_aspect: false,
    }));

    plots
}

/// The drop, the scheme, the exact solution and the measures.
fn setup_section(case: &DropCase, b_end: f64) -> String {
    let s = &case.stabilisers.stabilisers;
    PROSE.fill(
        "setup",
        &[
            ("r", &case.radius),
            ("a0", &case.a0),
            ("rho0", &case.rho0),
            ("c0", &case.c0),
            ("hdx", &case.h_over_dx),
            ("cfl", &galsph::scene::defaults::CFL),
            ("beta", &s.beta()),
            ("shift", &s.shift()),
            ("delta", &s.delta()),
            ("bulk", &s.bulk()),
            ("end_time", &END_TIME),
            ("b_end", &format!("{b_end:.4}")),
            (
                "short",
                &format!("{:.2}", 100.0 * 0.5 * PROBE_DX / case.radius),
            ),
            ("probe_dx", &PROBE_DX),
        ],
    )
}

/// The probe run past the paper's end time: how far it got and its drifts.
fn probe_section(cfg: &Config, case: &DropCase, p: &DropRun) -> String {
    let b = exact_axes(case.radius, case.a0, cfg.probe_end_time, 20_000).1;
    let ending = match (&p.run.failure, &p.metrics) {
        (None, Some(m)) => format!(
            "it stayed stable to the end, with b from the second moments off by {}, \
                 momentum drift {}, angular momentum drift {}, kinetic + elastic energy \
                 drift {}, κ(M) worst {} and 99th percentile {} over the outputs, {} \
                 fallback rows",
            fmt_num(m.rel_err_b_moments),
            fmt_num(p.momentum_drift),
            fmt_num(p.angular_drift),
            fmt_num(p.energy_drift),
            fmt_num(p.kappa_worst),
            fmt_num(p.kappa_p99),
            p.run.counters.fallback_rows
        ),
        (Some(f), _) => format!("it stopped — {f}"),
        (None, None) => "no metrics".to_string(),
    };
    PROSE.fill(
        "probe",
        &[
            ("end_time", &END_TIME),
            ("probe_dx", &PROBE_DX),
            ("end", &cfg.probe_end_time),
            ("b", &format!("{b:.3}")),
            ("spacing", &format!("{:.1}", b / case.radius)),
            ("ending", &ending),
        ],
    )
}

/// The report's sections.
fn body(cfg: &Config, all: &Runs) -> String {
    let (runs, probe) = (&all.runs, all.probe.as_ref());
    let table = table_of(&run_columns(), runs);
    let mut body = String::new();
    let case = DropCase::monaghan(PROBE_DX, ApproxKind::MlsLinear, WeightingKind::Volume);
    let (_, b_end, _) = exact_axes(case.radius, case.a0, END_TIME, 20_000);
    body += &setup_section(&case, b_end);
    body += "\n\n";
    if let Some(p) = probe {
        body += &probe_section(cfg, &case, p);
        body += "\n\n";
    }
    body += "## Runs\n\n";
    body += &table.to_markdown();
    let (_, orders) = convergence(runs);
    if !orders.is_empty() {
        body += "\n## Observed orders of the b error (second moments)\n\n\
                 Least-squares slope of log error against log dx over the runs of each variant \
                 that completed (at least three).\n\n| variant | order | r² | fit over |\n\
                 |---|---|---|---|\n";
        for o in &orders {
            let num = |k: &str| o[k].as_f64().unwrap_or(f64::NAN);
            body += &format!(
                "| {} | {:.2} | {:.3} | {} of {} runs |\n",
                o["variant"].as_str().unwrap_or(""),
                num("order"),
                num("r2"),
                o["points"],
                o["runs"]
            );
        }
    }

    body
}
