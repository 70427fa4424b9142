//! Hydrostatic column (`galsph report hydrostatic`): walls and gravity against the exact
//! profile p = ρ₀g(H − z), v = 0, over resolutions, variants, and a long run.

use crate::cases::hydrostatic::{kinetic_per_mass_over_gh, measure, ColumnCase, ColumnMetrics};
use crate::cases::surface_quadrature::{surface_rows, RowForce};
use crate::cases::uniform_pressure::{patch_residual, PatchResidual};
use crate::cases::{Stabilisation, STABILISER_ALPHA};
use crate::report::{
    col, fit_order, fmt_num, least, pressure_picture, table_of, worst, Column, Curve, Gate, Level,
    LogLogPlot, Plot, Series, Template, XyPlot,
};
use crate::runner::{run_case, schedule, watch, RunRecord};
use crate::studies::{Progress, Study};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::mass::MassTreatment;
use galsph::scene::InitialDensity;
use galsph::walls::WallTreatment;
use serde::Serialize;

/// The report's prose (`hydrostatic.md`).
const PROSE: Template = Template(include_str!("hydrostatic.md"));

/// One run of the column.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnRun {
    pub case: ColumnCase,
    #[serde(flatten)]
    pub run: RunRecord,
    /// Metrics at every output; the last is the end state (or the last before a failure).
    pub history: Vec<ColumnMetrics>,
    /// Max penetrations seen at any output.
    pub max_penetrations: usize,
    /// Least-squares slope of log(kinetic energy) against t over the second half (1/s):
    /// positive means growing.
    pub kinetic_growth_rate: f64,
    /// Mean kinetic energy over the last quarter of the run over its mean over the third
    /// quarter, time-weighted over every step ([`kinetic_quarter_ratio`]): above 1 means
    /// growing. Means over many periods of the column's oscillations, so unlike the log fit of
    /// the instantaneous energy it is not swayed by where their minima fall.
    pub kinetic_quarter_ratio: f64,
    /// (KE/(M g H), |Δ surface drift| / H, |Δ mass| / M) at the end of every [`DRIFT_WINDOW`]
    /// steps.
    pub drift_per_window: Vec<(f64, f64, f64)>,
    /// (t, KE/(M g H)) after every step, from the state at t = 0: what the kinetic-energy
    /// means are taken over.
    #[serde(skip)]
    pub kinetic_steps: Vec<(f64, f64)>,
    /// (z, p_simulated) of the fluid particles at the end, for plots.
    #[serde(skip)]
    pub profile: Vec<(f64, f64)>,
    /// (x, y, p) of the fluid particles at the end, for the particle picture.
    #[serde(skip)]
    pub final_state: Vec<(f64, f64, f64)>,
}

/// Steps per window of the long run's drift measures.
pub const DRIFT_WINDOW: u64 = 10_000;

/// The long run's state at the end of every [`DRIFT_WINDOW`] steps: (KE/(M g H), the change of
/// the surface drift over the window / H, the change of the fluid mass over the window / M)
/// per window, from the outputs (the last output at or before each window's end; the run's
/// start for the first). The mass is the sum of fixed particle masses: its change is zero by
/// construction, shown as a check of the bookkeeping, not gated.
pub fn drift_per_window(history: &[ColumnMetrics]) -> Vec<(f64, f64, f64)> {
    let Some(last) = history.last() else {
        return Vec::new();
    };
    let at = |step: u64| history.iter().rfind(|m| m.step <= step);
    (1..=last.step / DRIFT_WINDOW)
        .filter_map(|k| {
            let (a, b) = (at((k - 1) * DRIFT_WINDOW)?, at(k * DRIFT_WINDOW)?);
            Some((
                b.kinetic_per_mass_over_gh,
                (b.surface_drift - a.surface_drift).abs(),
                (b.mass - a.mass).abs() / a.mass,
            ))
        })
        .collect()
}

/// Least-squares slope of ln(KE) against t over the outputs of the second half of the run.
fn kinetic_growth_rate(history: &[ColumnMetrics], t_end: f64) -> f64 {
    let half: Vec<&ColumnMetrics> = history
        .iter()
        .filter(|m| m.time >= 0.5 * t_end && m.kinetic_per_mass_over_gh > 0.0)
        .collect();
    if half.len() < 3 {
        return f64::NAN;
    }
    let n = half.len() as f64;
    let mt = half.iter().map(|m| m.time).sum::<f64>() / n;
    let ml = half
        .iter()
        .map(|m| m.kinetic_per_mass_over_gh.ln())
        .sum::<f64>()
        / n;
    let sxy: f64 = half
        .iter()
        .map(|m| (m.time - mt) * (m.kinetic_per_mass_over_gh.ln() - ml))
        .sum();
    let sxx: f64 = half.iter().map(|m| (m.time - mt).powi(2)).sum();
    sxy / sxx
}

/// The time-weighted mean of KE/(M g H) over [a·t_end, b·t_end] from its value after every
/// step, `steps` = (t, KE/(M g H)) from t = 0: each step's energy weighs its Δt, over the steps
/// whose middle lies in the window (NaN if none). Taken over every step, not over outputs: the
/// column's fundamental acoustic mode (period 4H/c₀, its kinetic energy at half that) aliases
/// with outputs at a near multiple of its period; 0.25 s apart, at H = 1 m and c₀ = 31.3 m/s,
/// it made a flat energy look as if it fell 5× and then grew 20× (the README's limitations).
pub fn time_mean_kinetic(steps: &[(f64, f64)], t_end: f64, a: f64, b: f64) -> f64 {
    let (lo, hi) = (a * t_end, b * t_end);
    let (mut sum, mut span) = (0.0, 0.0);
    for w in steps.windows(2) {
        let ((t0, _), (t1, ke)) = (w[0], w[1]);
        let mid = 0.5 * (t0 + t1);
        if mid >= lo && mid <= hi {
            sum += ke * (t1 - t0);
            span += t1 - t0;
        }
    }
    sum / span
}

/// Mean KE over the last quarter of [0, t_end] over its mean over the third quarter, both
/// time-weighted over every step ([`time_mean_kinetic`]).
pub fn kinetic_quarter_ratio(steps: &[(f64, f64)], t_end: f64) -> f64 {
    time_mean_kinetic(steps, t_end, 0.75, 1.0) / time_mean_kinetic(steps, t_end, 0.5, 0.75)
}

/// Runs `case` to `end_time` or `max_steps`, measuring `outputs` times.
pub fn run_column(
    case: &ColumnCase,
    end_time: f64,
    max_steps: Option<u64>,
    outputs: usize,
) -> ColumnRun {
    let mut history = Vec::new();
    let start = case.build();
    let mut kinetic_steps = vec![(start.time, kinetic_per_mass_over_gh(case, &start))];
    let mut top0 = None;
    let (run, sim) = run_case(
        || start,
        &schedule(end_time, outputs, max_steps),
        &mut watch(
            |s| {
                let top = *top0.get_or_insert_with(|| {
                    s.pos[..s.n_fluid]
                        .iter()
                        .map(|p| p.y)
                        .fold(f64::NEG_INFINITY, f64::max)
                });
                history.push(measure(case, s, top));
            },
            |s| kinetic_steps.push((s.time, kinetic_per_mass_over_gh(case, s))),
        ),
    );
    // a run cut short by its step cap ends between outputs: measure its end state too
    if run.completed() && history.last().is_some_and(|m| m.time < sim.time) {
        history.push(measure(case, &sim, top0.unwrap_or(f64::NAN)));
    }
    let p = sim.pressures();
    let fluid = 0..sim.n_fluid;
    ColumnRun {
        case: *case,
        max_penetrations: history.iter().map(|m| m.penetrations).max().unwrap_or(0),
        kinetic_growth_rate: kinetic_growth_rate(&history, sim.time),
        kinetic_quarter_ratio: kinetic_quarter_ratio(&kinetic_steps, sim.time),
        drift_per_window: drift_per_window(&history),
        history,
        kinetic_steps,
        profile: fluid.clone().map(|i| (sim.pos[i].y, p[i])).collect(),
        final_state: fluid.map(|i| (sim.pos[i].x, sim.pos[i].y, p[i])).collect(),
        run,
    }
}

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// H/dx of the convergence runs (dummy walls, linear MLS, cubic spline).
    pub resolutions: Vec<usize>,
    /// Physical time of the convergence and variant runs (s).
    pub end_time: f64,
    /// H/dx and step count of the long run.
    pub long_resolution: usize,
    pub long_steps: u64,
    /// The time at which the long run's state is gated against the profile (s).
    pub long_gate_time: f64,
    /// How long every approximation runs at H/dx = 40 ([`APPROXIMATIONS`]; 0 = not run) (s).
    pub approximations_time: f64,
}

impl Config {
    /// Whether the long run's second half is gated (its kinetic energy must not grow): only a
    /// run of [`GROWTH_GATE_STEPS`] or more, whose second half lies well past the gate time
    /// (at 50 000 steps it is [5, 10.4] s and would repeat the gate up to t = 10 s).
    pub fn long_growth_gate(&self) -> bool {
        self.long_steps >= GROWTH_GATE_STEPS
    }

    pub fn for_level(level: Level) -> Self {
        match level {
            Level::Quick => Self {
                resolutions: vec![20, 40],
                end_time: 0.5,
                long_resolution: 40,
                long_steps: 0,
                long_gate_time: LONG_GATE_TIME,
                approximations_time: 0.0,
            },
            Level::Default => Self {
                resolutions: vec![20, 40, 80],
                end_time: 1.0,
                long_resolution: 40,
                // past the gate time (t ≈ 10.4 s); the 250 000 steps of --full were the
                // default's 200 000 before #43 and the critical path of the report (a chain
                // of small steps that two cores cannot share out)
                long_steps: 50_000,
                long_gate_time: LONG_GATE_TIME,
                approximations_time: 2.0,
            },
            Level::Full => Self {
                resolutions: vec![20, 40, 80, 160],
                end_time: 1.0,
                long_resolution: 40,
                long_steps: 250_000,
                long_gate_time: LONG_GATE_TIME,
                approximations_time: 2.0,
            },
        }
    }
}

/// The long run passes t = 10 s (at step ≈ 48 000 at H/dx = 40 and the default CFL), where its
/// state is gated: pressure error, kinetic energy and its trend over [0, 10 s].
pub const LONG_GATE_TIME: f64 = 10.0;

/// The long-run length (steps) from which its second half is gated ([`Config::long_growth_gate`]).
pub const GROWTH_GATE_STEPS: u64 = 200_000;

/// The study's runs.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    /// Dummy walls, linear MLS, cubic spline, at every resolution of the configuration.
    pub convergence: Vec<ColumnRun>,
    /// Stabiliser, approximation, kernel and wall variants at H/dx = 40.
    pub variants: Vec<ColumnRun>,
    /// The long run, when the level has one.
    pub long_run: Option<ColumnRun>,
    /// Every approximation of [`APPROXIMATIONS`] to `approximations_time`, when the level
    /// asks.
    pub approximations: Vec<ColumnRun>,
    /// The uniform-pressure patch tests.
    pub uniform_pressure: Vec<PatchResidual>,
    /// The top rows' forces at t = 0 at every resolution of the configuration
    /// ([`crate::cases::surface_quadrature`]), as (H/dx, row), from eq. 17's densities.
    pub surface_rows: Vec<(usize, RowForce)>,
    /// The same from the weakly compressible equilibrium's (`initial_density =
    /// "equilibrium"`).
    pub surface_rows_equilibrium: Vec<(usize, RowForce)>,
}

/// How many of the top rows the free-surface quadrature table shows, and how many are
/// measured (the rest are the bulk, whose supports the surface does not cut).
const SURFACE_ROWS: usize = 4;
const MEASURED_ROWS: usize = 8;

/// The top rows at t = 0 at every resolution of `cfg`, with the initial densities of `profile`.
fn surface_table(
    cfg: &Config,
    primary: &dyn Fn(usize) -> ColumnCase,
    profile: InitialDensity,
) -> Vec<(usize, RowForce)> {
    cfg.resolutions
        .iter()
        .flat_map(|&res| {
            surface_rows(&primary(res), profile, MEASURED_ROWS)
                .into_iter()
                .map(move |r| (res, r))
        })
        .collect()
}

/// The resolution of the variant runs.
pub const VARIANT_RESOLUTION: usize = 40;

/// The approximations every one of which must hold the column (dummy walls, cubic spline, the
/// recommended stabilisers) for the configuration's `approximations_time`.
pub const APPROXIMATIONS: [(ApproxKind, WeightingKind); 5] = [
    (ApproxKind::SymmetricSph, WeightingKind::Volume),
    (ApproxKind::CorrectedSph, WeightingKind::Volume),
    (ApproxKind::MlsLinear, WeightingKind::Kernel),
    (ApproxKind::MlsLinear, WeightingKind::Volume),
    (ApproxKind::MlsQuadratic, WeightingKind::Volume),
];

/// Runs every case of the study.
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    let report = |r: &ColumnRun, what: &str| {
        progress(&format!(
            "{what} H/dx = {} {} {} {} {:?}: {} steps, {}",
            r.case.resolution,
            r.case.stabilisers.label(),
            r.case.approximation.name(),
            r.case.kernel.name(),
            r.case.walls,
            r.run.steps,
            r.run.failure.clone().unwrap_or_else(|| "ok".into())
        ))
    };
    let primary = |res| {
        ColumnCase::standard(
            res,
            ApproxKind::MlsLinear,
            KernelKind::CubicSpline,
            WallTreatment::Dummy,
        )
    };
    // the long run (50 000 steps of a small column, 250 000 with --full: most of the study's
    // time) runs on a thread of its own beside the other runs: its step alone leaves the two
    // cores idle between passes,
    // and each run's results are the same bits however its steps are scheduled (their wall
    // times in metrics.json are of shared cores)
    std::thread::scope(|scope| {
        let long_run = scope.spawn(|| {
            (cfg.long_steps > 0).then(|| {
                // measured every 0.05 s (the step count ends the run long before t = 1000 s),
                // so the kinetic-energy trend is fitted through the sloshing, not aliased by it
                run_column(
                    &primary(cfg.long_resolution),
                    1e3,
                    Some(cfg.long_steps),
                    20_000,
                )
            })
        });
        let mut runs = run_others(cfg, &report, &primary);
        runs.long_run = long_run.join().expect("the long run does not panic");
        if let Some(r) = &runs.long_run {
            report(r, "long run");
        }
        runs
    })
}

/// Every run of the study but the long run.
fn run_others(
    cfg: &Config,
    report: &dyn Fn(&ColumnRun, &str),
    primary: &dyn Fn(usize) -> ColumnCase,
) -> Runs {
    let run = |case: &ColumnCase, what: &str| {
        let r = run_column(case, cfg.end_time, None, 20);
        report(&r, what);
        r
    };
    let convergence: Vec<ColumnRun> = cfg
        .resolutions
        .iter()
        .map(|&res| run(&primary(res), "convergence"))
        .collect();
    let base = primary(VARIANT_RESOLUTION);
    // the paper's scheme and the recommended one less each stabiliser
    let mut variants: Vec<ColumnRun> = Stabilisation::comparisons()
        .into_iter()
        .map(|stabilisers| {
            run(
                &ColumnCase {
                    stabilisers,
                    ..base
                },
                "variant",
            )
        })
        .collect();
    // the other mass matrices (eq. 30–31, `reports/mass_matrix/`)
    for mass in [
        MassTreatment::RowSum,
        MassTreatment::Consistent,
        MassTreatment::Mixed(0.5),
    ] {
        variants.push(run(&ColumnCase { mass, ..base }, "variant"));
    }
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        // quadratic MLS is among the approximations run to 2 s below (its four rows here took
        // 90 s of the default report's budget)
        for approx in [
            ApproxKind::MlsLinear,
            ApproxKind::ClassicSph,
            ApproxKind::SymmetricSph,
        ] {
            if approx.is_symmetric_sph() && walls == WallTreatment::Particle {
                continue; // refused by the scene: its walls are dummies
            }
            for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
                let case = ColumnCase::standard(VARIANT_RESOLUTION, approx, kernel, walls);
                variants.push(run(&case, "variant"));
            }
        }
    }
    let approximations = if cfg.approximations_time > 0.0 {
        APPROXIMATIONS
            .iter()
            .map(|&(approximation, weighting)| {
                let case = ColumnCase {
                    approximation,
                    weighting,
                    ..primary(VARIANT_RESOLUTION)
                };
                let r = run_column(&case, cfg.approximations_time, None, 40);
                report(&r, "approximation");
                r
            })
            .collect()
    } else {
        Vec::new()
    };
    Runs {
        convergence,
        variants,
        long_run: None,
        approximations,
        uniform_pressure: patch_tests(cfg),
        surface_rows: surface_table(cfg, primary, InitialDensity::Hydrostatic),
        surface_rows_equilibrium: surface_table(cfg, primary, InitialDensity::Equilibrium),
    }
}

fn last(r: &ColumnRun) -> ColumnMetrics {
    r.history.last().copied().unwrap_or_default()
}

/// The long run's state at its last output up to `t` (s), if that output is at `t` (None if
/// the run did not get there).
fn state_at(l: &ColumnRun, t: f64) -> Option<ColumnMetrics> {
    l.history
        .iter()
        .copied()
        .rfind(|m| m.time <= t * (1.0 + 1e-9))
        .filter(|m| m.time >= t * (1.0 - 1e-9))
}

/// Gates: dummy walls, linear MLS, the recommended stabilisers, the wall clearance off.
pub fn gates(
    conv: &[ColumnRun],
    long: Option<&ColumnRun>,
    (gate_time, growth_gate): (f64, bool),
    approximations: &[ColumnRun],
    approximations_time: f64,
) -> Vec<Gate> {
    let at = |res: usize| conv.iter().find(|r| r.case.resolution == res);
    let ok = |r: &ColumnRun| r.run.completed();
    let l2_40 = at(40)
        .filter(|r| ok(r))
        .map_or(f64::NAN, |r| last(r).l2_pressure);
    let decreasing = conv
        .windows(2)
        .all(|w| ok(&w[0]) && ok(&w[1]) && last(&w[1]).l2_pressure < last(&w[0]).l2_pressure);
    // a failed run counts as NaN, so that a gate over all runs cannot pass by leaving it out
    let over_runs =
        |f: fn(&ColumnRun) -> f64| worst(conv.iter().map(|r| if ok(r) { f(r) } else { f64::NAN }));
    let mut g =
        vec![
        Gate::at_most(
            "dummy walls, mls_linear, H/dx = 40: relative L2 pressure error at the end",
            l2_40,
            PRESSURE_LIMIT,
        ),
        Gate::at_least(
            "dummy walls, mls_linear: L2 pressure error decreases with every refinement (1 = yes)",
            f64::from(u8::from(decreasing && conv.len() >= 2)),
            1.0,
        ),
        Gate::at_most(
            format!(
                "dummy walls, mls_linear, H/dx = 40: kinetic energy per unit mass / (g·H) at the \
                 end (limit ½ e² gH/c₀², the acoustic waves of a pressure error e = \
                 {PRESSURE_LIMIT})"
            ),
            at(40)
                .filter(|r| ok(r))
                .map_or(f64::NAN, |r| last(r).kinetic_per_mass_over_gh),
            at(40).map_or(f64::NAN, |r| acoustic_kinetic_limit(&r.case, PRESSURE_LIMIT)),
        ),
        Gate::at_most(
            "dummy walls, mls_linear: fluid particles behind a wall, counted every step before \
             any correction (particle × step), all resolutions",
            over_runs(|r| r.run.counters.penetrations as f64),
            0.0,
        ),
        Gate::at_most(
            "dummy walls, mls_linear: Shepard fallback rows, all resolutions",
            over_runs(|r| r.run.counters.fallback_rows as f64),
            0.0,
        ),
    ];
    if !approximations.is_empty() {
        // a run that stops early has failed; so has one that ends with a NaN profile error
        let stopped = approximations
            .iter()
            .filter(|r| !(r.run.completed() && last(r).l2_pressure.is_finite()))
            .count();
        g.push(Gate::at_most(
            format!(
                "every approximation ({}), H/dx = {VARIANT_RESOLUTION}, dummy walls: runs that \
                 stop before t = {approximations_time} s",
                approximations
                    .iter()
                    .map(|r| approximation_label(&r.case))
                    .collect::<Vec<_>>()
                    .join(", "),
            ),
            stopped as f64,
            0.0,
        ));
    }
    if let Some(l) = long {
        g.extend(long_run_gates(l, gate_time, growth_gate));
    }
    g
}

/// The relative L2 pressure error the column's gates allow at the end of the gated runs, and
/// at the end of the long run.
pub const PRESSURE_LIMIT: f64 = 0.01;
pub const LONG_PRESSURE_LIMIT: f64 = 0.005;

/// The kinetic energy per unit mass over gH that a pressure error e ρ₀gH can hold in acoustic
/// waves: their velocity is e ρ₀gH / (ρ₀c₀), so KE/(M g H) = ½ e² gH/c₀². A column at rest
/// with more has currents the pressure error does not explain.
pub fn acoustic_kinetic_limit(case: &ColumnCase, e: f64) -> f64 {
    0.5 * e * e * case.g * case.depth / (case.c0 * case.c0)
}

/// The long run's gates: its state at `gate_time` (s), its drift per 10 000 steps and, with
/// `growth_gate`, its kinetic energy over the second half.
fn long_run_gates(l: &ColumnRun, gate_time: f64, growth_gate: bool) -> Vec<Gate> {
    let mut gates = Vec::new();
    let windows = if l.run.completed() && !l.drift_per_window.is_empty() {
        l.drift_per_window.clone()
    } else {
        vec![(f64::NAN, f64::NAN, f64::NAN)]
    };
    let at = state_at(l, gate_time);
    let at_gate = |f: fn(&ColumnMetrics) -> f64| at.as_ref().map_or(f64::NAN, f);
    let res = l.case.resolution;
    let kinetic_limit = acoustic_kinetic_limit(&l.case, LONG_PRESSURE_LIMIT);
    gates.push(Gate::at_most(
        format!("long run (H/dx = {res}): relative L2 pressure error at t = {gate_time} s"),
        at_gate(|m| m.l2_pressure),
        LONG_PRESSURE_LIMIT,
    ));
    gates.push(Gate::at_most(
        format!(
            "long run (H/dx = {res}): KE/(M g H) at t = {gate_time} s (limit ½ e² gH/c₀², e = \
             {LONG_PRESSURE_LIMIT})"
        ),
        at_gate(|m| m.kinetic_per_mass_over_gh),
        kinetic_limit,
    ));
    gates.push(Gate::at_most(
        format!(
            "long run: kinetic energy does not grow up to t = {gate_time} s (mean over \
             [{}, {gate_time}] s / mean over [{}, {}] s)",
            0.75 * gate_time,
            0.5 * gate_time,
            0.75 * gate_time
        ),
        if at.is_some() {
            kinetic_quarter_ratio(&l.kinetic_steps, gate_time)
        } else {
            f64::NAN
        },
        1.0,
    ));
    // the same limit as at 10 s for the kinetic energy; a quarter of a particle spacing
    // for the surface (a drift of one spacing per 40 000 steps would be visible in a frame)
    let quarter_dx = 0.25 / res as f64;
    gates.push(Gate::at_most(
        format!(
            "long run (H/dx = {res}): KE/(M g H) at the end of every 10 000 steps, worst (limit \
             ½ e² gH/c₀², e = {LONG_PRESSURE_LIMIT})"
        ),
        worst(windows.iter().map(|w| w.0)),
        kinetic_limit,
    ));
    gates.push(Gate::at_most(
        format!(
            "long run (H/dx = {res}): change of the surface height over every 10 000 steps \
             / H, worst (limit dx/4)"
        ),
        worst(windows.iter().map(|w| w.1)),
        quarter_dx,
    ));
    if growth_gate {
        gates.push(Gate::at_most(
            "long run: kinetic energy does not grow over the second half (mean over the last \
             quarter / mean over the third)",
            if l.run.completed() {
                l.kinetic_quarter_ratio
            } else {
                f64::NAN
            },
            1.0,
        ));
    }
    gates
}

/// The approximation's name, with the weighting for MLS.
fn approximation_label(case: &ColumnCase) -> String {
    if case.approximation.is_mls() {
        format!("{} {}", case.approximation.name(), case.weighting.name())
    } else {
        case.approximation.name().into()
    }
}

/// The columns of the run tables.
fn run_columns() -> Vec<Column<ColumnRun>> {
    vec![
        col("H/dx", |r| r.case.resolution.to_string()),
        col("approximation", |r| approximation_label(&r.case)),
        col("kernel", |r| r.case.kernel.name().into()),
        col("walls", |r| format!("{:?}", r.case.walls).to_lowercase()),
        col("stabilisers", |r| r.case.stabilisers.label()),
        col("mass", |r| r.case.mass.name()),
        col("particles", |r| r.run.particles.to_string()),
        col("steps", |r| r.run.steps.to_string()),
        col("t end (s)", |r| format!("{:.3}", r.run.end_time)),
        col("L2 p err", |r| fmt_num(last(r).l2_pressure)),
        col("L∞ p err / ρgH", |r| fmt_num(last(r).linf_pressure)),
        col("L2 p err interior", |r| {
            fmt_num(last(r).l2_pressure_interior)
        }),
        col("KE/(M g H)", |r| fmt_num(last(r).kinetic_per_mass_over_gh)),
        col("surface drift / H", |r| fmt_num(last(r).surface_drift)),
        col("bottom p / (W/L)", |r| {
            fmt_num(last(r).bottom_pressure_ratio)
        }),
        col("behind a wall (outputs)", |r| {
            r.max_penetrations.to_string()
        }),
        col("behind a wall before correction (particle × step)", |r| {
            r.run.counters.penetrations.to_string()
        }),
        col("wall corrections", |r| {
            r.run.counters.wall_corrections.to_string()
        }),
        col("fallback rows", |r| {
            r.run.counters.fallback_rows.to_string()
        }),
        col("status", |r| r.run.status()),
    ]
}

/// The columns of the patch-test table.
fn patch_columns() -> Vec<Column<PatchResidual>> {
    vec![
        col("side/dx", |r| r.resolution.to_string()),
        col("approximation", |r| r.approximation.name().into()),
        col("kernel", |r| r.kernel.name().into()),
        col("walls", |r| format!("{:?}", r.walls).to_lowercase()),
        col("particle-wall correction", |r| {
            if r.walls == WallTreatment::Particle {
                if r.correction { "on" } else { "off" }.into()
            } else {
                "—".into()
            }
        }),
        col(
            "max ‖a‖ / (p/ρdx), within two supports of a wall",
            |r| fmt_num(r.near_wall),
        ),
        col("max ‖a‖ / (p/ρdx), interior", |r| fmt_num(r.interior)),
    ]
}

/// The free-surface quadrature section: the top rows' vertical accelerations at t = 0.
fn surface_section(rows: &[(usize, RowForce)], equilibrium: &[(usize, RowForce)]) -> String {
    type Row = (usize, RowForce);
    let bulk = |rows: &[Row]| {
        worst(
            rows.iter()
                .filter(|r| r.1.row >= SURFACE_ROWS)
                .map(|r| r.1.accel_over_g.abs()),
        )
    };
    let shown: Vec<Row> = rows
        .iter()
        .copied()
        .filter(|r| r.1.row < SURFACE_ROWS)
        .collect();
    let cols = [
        col("H/dx", |r: &Row| r.0.to_string()),
        col("row (0 = top)", |r: &Row| r.1.row.to_string()),
        col("nodes", |r: &Row| r.1.nodes.to_string()),
        col("a_z / g", |r: &Row| fmt_num(r.1.accel_over_g)),
        col("a_z / g, constant VCI", |r: &Row| fmt_num(r.1.vci_over_g)),
        col("Σ_k ∂_z N_i V_k / dx", |r: &Row| {
            fmt_num(r.1.divergence_over_dx)
        }),
        col("surface quadrature b_z / dx", |r: &Row| {
            fmt_num(r.1.surface_integral_over_dx)
        }),
        col("b_z / dx for a_z = 0", |r: &Row| {
            fmt_num(r.1.exact_target_over_dx)
        }),
    ];
    let top = |row: usize| {
        worst(
            rows.iter()
                .filter(|r| r.1.row == row)
                .map(|r| r.1.accel_over_g.abs()),
        )
    };
    // the row's a_z/g (or its VCI value) over the resolutions, as "lo … hi"
    let range = |row: usize, vci: bool| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|r| r.1.row == row)
            .map(|r| {
                if vci {
                    r.1.vci_over_g
                } else {
                    r.1.accel_over_g
                }
            })
            .collect();
        format!(
            "{} … {}",
            fmt_num(least(v.iter().copied())),
            fmt_num(worst(v.iter().copied()))
        )
    };
    let gap: String = rows.iter().rfind(|r| r.1.row == 0).map_or("—".into(), |r| {
        fmt_num(r.1.exact_target_over_dx / r.1.surface_integral_over_dx - 1.0)
    });
    let mut s = String::from("\n");
    s += &PROSE.fill(
        "surface",
        &[
            ("worst", &fmt_num(top(0).max(top(1)))),
            ("row0", &range(0, false)),
            ("row1", &range(1, false)),
            ("vci0", &range(0, true)),
            ("vci2", &range(2, true)),
            ("bulk17", &fmt_num(bulk(rows))),
            ("bulk_eq", &fmt_num(bulk(equilibrium))),
            ("last", &(MEASURED_ROWS - 1)),
            ("gap", &gap),
            ("surface_rows", &SURFACE_ROWS),
        ],
    );
    s += "\n\n";
    s + &table_of(&cols, &shown).to_markdown()
}

/// The uniform-pressure patch test (one zero-length step each) at the study's resolutions,
/// both wall treatments, linear MLS with the two kernels of the variants; then the particle
/// walls again with their consistency correction switched off.
fn patch_tests(cfg: &Config) -> Vec<PatchResidual> {
    let kernels = [KernelKind::CubicSpline, KernelKind::WendlandC2];
    let mut out = Vec::new();
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        for kernel in kernels {
            for &res in &cfg.resolutions {
                out.push(patch_residual(
                    res,
                    ApproxKind::MlsLinear,
                    kernel,
                    walls,
                    true,
                ));
            }
        }
    }
    for kernel in kernels {
        for &res in &cfg.resolutions {
            let walls = WallTreatment::Particle;
            out.push(patch_residual(
                res,
                ApproxKind::MlsLinear,
                kernel,
                walls,
                false,
            ));
        }
    }
    out
}

/// The range "lo … hi" of the near-wall residuals of the particle walls without the correction.
fn uncorrected_range(patch: &[PatchResidual]) -> String {
    let r: Vec<f64> = patch
        .iter()
        .filter(|r| !r.correction)
        .map(|r| r.near_wall)
        .collect();
    format!(
        "{} … {}",
        fmt_num(least(r.iter().copied())),
        fmt_num(worst(r.iter().copied()))
    )
}

/// The primary case at the variants' resolution, whose parameters the setup text states.
fn reference_case() -> ColumnCase {
    ColumnCase::standard(
        VARIANT_RESOLUTION,
        ApproxKind::MlsLinear,
        KernelKind::CubicSpline,
        WallTreatment::Dummy,
    )
}

/// The study (`galsph report hydrostatic`).
pub struct Hydrostatic;

impl Study for Hydrostatic {
    const NAME: &'static str = "hydrostatic";
    const ABOUT: &'static str = "water column at rest in a tank against p = ρ₀g(H − z)";
    const TITLE: &'static str =
        "Hydrostatic column (eq. 17): walls and gravity against the exact profile";
    const SUMMARY: &'static str = "A water column at rest in an open tank must stay at rest \
        with p = ρ₀g(H − z): pressure error over resolutions and variants, kinetic energy, \
        surface drift, bottom pressure, wall penetrations, and a long run.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        gates(
            &runs.convergence,
            runs.long_run.as_ref(),
            (cfg.long_gate_time, cfg.long_growth_gate()),
            &runs.approximations,
            cfg.approximations_time,
        )
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(_: &Config, runs: &Runs) -> Vec<Plot> {
        plots(runs)
    }
}

/// The report's sections.
fn body(cfg: &Config, runs: &Runs) -> String {
    let (conv, variants, long, patch) = (
        &runs.convergence,
        &runs.variants,
        runs.long_run.as_ref(),
        &runs.uniform_pressure,
    );
    let case = reference_case();
    let mut body = setup_section(&case);
    body += "\n\n";
    body += "## Convergence (dummy walls, linear MLS, cubic spline)\n\n";
    body += &table_of(&run_columns(), conv).to_markdown();
    body += &format!(
        "\n## Variants at H/dx = {VARIANT_RESOLUTION}, t = {} s\n\n",
        cfg.end_time
    );
    body += &table_of(&run_columns(), variants).to_markdown();
    if !runs.approximations.is_empty() {
        body += &format!(
            "\n## Every approximation to t = {} s (H/dx = {VARIANT_RESOLUTION}, dummy walls, \
             cubic spline, the recommended stabilisers)\n\n",
            cfg.approximations_time
        );
        body += &table_of(&run_columns(), &runs.approximations).to_markdown();
    }
    body += "\n";
    body += &PROSE.fill(
        "patch",
        &[
            ("side", &crate::cases::uniform_pressure::SIDE),
            (
                "p",
                &format!("{:e}", crate::cases::uniform_pressure::PRESSURE),
            ),
            ("uncorrected", &uncorrected_range(patch)),
        ],
    );
    body += "\n\n";
    body += &table_of(&patch_columns(), patch).to_markdown();
    body += &surface_section(&runs.surface_rows, &runs.surface_rows_equilibrium);
    if let Some(l) = long {
        body += &long_run_section(cfg, l);
    }

    body
}

/// The column, the scheme and what each column of the tables means.
fn setup_section(case: &ColumnCase) -> String {
    let stabilisers = &case.stabilisers.stabilisers;
    PROSE.fill(
        "setup",
        &[
            ("depth", &case.depth),
            ("width", &case.width),
            ("top", &(1.5 * case.depth)),
            ("rho0", &case.rho0),
            ("g", &case.g),
            ("gamma", &galsph::scene::defaults::GAMMA),
            ("c0", &fmt_num(case.c0)),
            (
                "hdx",
                &crate::cases::h_over_dx(case.kernel, case.approximation),
            ),
            (
                "hdx_quad",
                &crate::cases::h_over_dx(case.kernel, ApproxKind::MlsQuadratic),
            ),
            ("cfl", &galsph::scene::defaults::CFL),
            ("alpha", &STABILISER_ALPHA),
            ("delta", &stabilisers.delta()),
            ("bulk", &stabilisers.bulk()),
            ("beta", &stabilisers.beta()),
            ("shift", &stabilisers.shift()),
            (
                "kappa",
                &format!("{:e}", galsph::simulation::safeguards::CONDITION_LIMIT),
            ),
            ("clearance", &galsph::simulation::CLEARANCE),
        ],
    )
}

/// The long run: how far it got, its kinetic energy over the second half, its state at the
/// gate time and its drift per 10 000 steps.
fn long_run_section(cfg: &Config, l: &ColumnRun) -> String {
    let mut s = String::new();
    let ending = l
        .run
        .failure
        .clone()
        .map_or("completed".into(), |f| format!("stopped: {f}"));
    let state = match state_at(l, cfg.long_gate_time) {
        Some(m) => format!(
            "L2 pressure error {}, KE/(M g H) {}, surface drift / H {}",
            fmt_num(m.l2_pressure),
            fmt_num(m.kinetic_per_mass_over_gh),
            fmt_num(m.surface_drift)
        ),
        None => "not reached".into(),
    };
    s += "\n";
    s += &PROSE.fill(
        "long_run",
        &[
            ("resolution", &l.case.resolution),
            ("max_steps", &cfg.long_steps),
            ("steps", &l.run.steps),
            ("end_time", &format!("{:.3}", l.run.end_time)),
            ("ending", &ending),
            ("ratio", &fmt_num(l.kinetic_quarter_ratio)),
            ("growth", &fmt_num(l.kinetic_growth_rate)),
            ("gate_time", &cfg.long_gate_time),
            ("state", &state),
        ],
    );
    s += "\n";
    type Window = (usize, (f64, f64, f64));
    let windows: Vec<Window> = l.drift_per_window.iter().copied().enumerate().collect();
    let cols = [
        col("steps", |w: &Window| {
            format!(
                "{} … {}",
                w.0 as u64 * DRIFT_WINDOW,
                (w.0 as u64 + 1) * DRIFT_WINDOW
            )
        }),
        col("KE/(M g H) at the end", |w: &Window| fmt_num(w.1 .0)),
        col("|Δ surface| / H over the window", |w: &Window| {
            fmt_num(w.1 .1)
        }),
        col("|Δ mass| / M over the window", |w: &Window| {
            fmt_num(w.1 .2)
        }),
    ];
    s += "\nPer 10 000 steps (the gates):\n\n";
    s += &table_of(&cols, &windows).to_markdown();
    s
}

/// The pressure against height and the particles coloured by pressure of run `r`.
fn profile_plots(case: &ColumnCase, r: &ColumnRun) -> Vec<Plot> {
    let mut plots = Vec::new();
    plots.push(Plot::Xy(XyPlot {
        stem: "pressure_profile".into(),
        title: format!(
            "pressure against height, H/dx = 40, t = {:.2} s",
            r.run.end_time
        ),
        x_label: "z (m)".into(),
        y_label: "p (Pa)".into(),
        curves: vec![
            Curve {
                label: "particles".into(),
                points: r.profile.clone(),
                dots: true,
            },
            Curve {
                label: "exact ρ₀g(H − z)".into(),
                points: vec![(0.0, case.rho0 * case.g * case.depth), (case.depth, 0.0)],
                dots: false,
            },
        ],
        log_y: false,
        equal_aspect: false,
    }));
    plots.push(pressure_picture(
        "particles".into(),
        format!(
            "particles coloured by pressure, H/dx = 40, t = {:.2} s",
            r.run.end_time
        ),
        &r.final_state,
    ));
    plots
}

/// The convergence plot, the pressure profile and picture at H/dx = 40, the kinetic energy.
fn plots(runs: &Runs) -> Vec<Plot> {
    let (conv, long) = (&runs.convergence, runs.long_run.as_ref());
    let case = reference_case();
    let mut plots = Vec::new();
    let dx: Vec<f64> = conv.iter().map(|r| r.case.dx()).collect();
    let e: Vec<f64> = conv.iter().map(|r| last(r).l2_pressure).collect();
    let (order, c, _) = fit_order(&dx, &e);
    plots.push(Plot::LogLog(LogLogPlot {
        stem: "pressure_error".into(),
        title: "hydrostatic column: L2 pressure error at the end".into(),
        x_label: "dx (m)".into(),
        y_label: "relative L2 pressure error".into(),
        series: vec![Series {
            label: "dummy walls, mls_linear".into(),
            points: dx.iter().copied().zip(e.iter().copied()).collect(),
            fit: order.is_finite().then_some((order, c)),
        }],
    }));
    if let Some(r) = conv.iter().find(|r| r.case.resolution == 40) {
        plots.extend(profile_plots(&case, r));
    }
    let mut ke_curves: Vec<Curve> = conv
        .iter()
        .map(|r| Curve {
            label: format!("H/dx = {}", r.case.resolution),
            points: r
                .history
                .iter()
                .map(|m| (m.time, m.kinetic_per_mass_over_gh))
                .collect(),
            dots: false,
        })
        .collect();
    if let Some(l) = long {
        ke_curves.push(Curve {
            label: "long run, H/dx = 40".into(),
            points: l
                .history
                .iter()
                .map(|m| (m.time, m.kinetic_per_mass_over_gh))
                .collect(),
            dots: false,
        });
    }
    plots.push(Plot::Xy(XyPlot {
        stem: "kinetic_energy".into(),
        title: "hydrostatic column: kinetic energy per unit mass / (gH)".into(),
        x_label: "t (s)".into(),
        y_label: "KE / (M g H)".into(),
        curves: ke_curves,
        log_y: true,
        equal_aspect: false,
    }));

    plots
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kinetic-energy means weigh every step by its Δt: an energy oscillating as
    /// sin²(πt/T) (the acoustic mode's, T its half period) has the mean ½ over whole periods,
    /// also when the steps are shortest where the energy is largest (as a speed-limited Δt
    /// makes them), where a plain mean over the steps reads more; a growth of the last quarter
    /// doubles the ratio of the quarters.
    #[test]
    fn kinetic_means_are_time_weighted_over_every_step() {
        let period = 0.064;
        let energy = |t: f64| (std::f64::consts::PI * t / period).sin().powi(2);
        let mut t = 0.0;
        let mut steps = vec![(0.0, 0.0)];
        while t < 40.0 * period {
            // steps of T/200 where the energy is 0 down to T/400 where it is largest
            t += period / 200.0 * (1.0 - 0.5 * energy(t));
            steps.push((t, energy(t)));
        }
        let end = steps.last().unwrap().0;
        let mean = time_mean_kinetic(&steps, end, 0.0, 1.0);
        // a rectangle rule's error over steps of at most T/200, and the window's ragged end
        let bound = 4.0 * (1.0 / 200.0) * period / end + (std::f64::consts::PI / 200.0).powi(2);
        assert!(
            (mean - 0.5).abs() <= bound,
            "{mean} against 0.5 ± {bound:e}"
        );
        let plain = steps[1..].iter().map(|s| s.1).sum::<f64>() / (steps.len() - 1) as f64;
        assert!(
            (plain - 0.5).abs() > 10.0 * bound,
            "a plain mean {plain} reads the same"
        );
        let ratio = kinetic_quarter_ratio(&steps, end);
        assert!((ratio - 1.0).abs() <= 4.0 * bound, "flat: {ratio}");
        let grown: Vec<(f64, f64)> = steps
            .iter()
            .map(|&(t, e)| (t, if t > 0.75 * end { 2.0 * e } else { e }))
            .collect();
        let ratio = kinetic_quarter_ratio(&grown, end);
        assert!((ratio - 2.0).abs() <= 8.0 * bound, "doubled: {ratio}");
    }

    fn at(step: u64, ke: f64, drift: f64) -> ColumnMetrics {
        ColumnMetrics {
            step,
            kinetic_per_mass_over_gh: ke,
            surface_drift: drift,
            mass: 2.0,
            ..Default::default()
        }
    }

    /// The long run's gates read the state at the end of every 10 000 steps: the last output at
    /// or before each window's end, and the change of the surface over the window.
    #[test]
    fn drift_per_window_reads_the_end_of_every_window() {
        let history = [
            at(0, 0.0, 0.0),
            at(6_000, 1e-9, 0.001),
            at(9_990, 2e-9, 0.002),
            at(14_000, 5e-9, 0.003),
            at(20_000, 3e-9, 0.0025),
            at(25_000, 1.0, 0.5),
        ];
        let w = drift_per_window(&history);
        assert_eq!(w.len(), 2, "two whole windows");
        assert_eq!(w[0], (2e-9, 0.002, 0.0));
        assert_eq!(w[1].0, 3e-9);
        assert!((w[1].1 - 0.0005).abs() < 1e-15);
        // without runs nothing is measured, and the gates fail rather than pass
        let g = gates(&[], None, (LONG_GATE_TIME, true), &[], 2.0);
        assert!(
            g.iter().any(|g| !g.pass),
            "no runs: the gates must not pass"
        );
    }
}
