//! The stability map (`galsph report stability`): for every approximation × kernel × wall
//! treatment on the elliptical drop, the hydrostatic column and the dam break, at coarse
//! resolutions, the largest Courant number at which the run completes (bisection), the range of
//! h/dx that completes, and the case's error against initial jitter, sound speed and viscosity,
//! with a heat map per case. What "completes" means is in [`trial`].

use crate::cases::{CaseKind, Discretisation, Setting};
use crate::report::{fmt_num, Cell, ColumnGroup, Gate, HeatMap, Level, Plot, Table, Template};
use crate::runner::DT_COLLAPSE;
use crate::studies::{Progress, Study};
use crate::trial::{self, run_trial, Knobs, Trial};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::walls::WallTreatment;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The report's prose (`stability.md`).
const PROSE: Template = Template(include_str!("stability.md"));

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// The cases, each at its resolution and end time.
    pub settings: Vec<Setting>,
    /// (approximation, MLS weighting) of the rows.
    pub approximations: Vec<(ApproxKind, WeightingKind)>,
    pub kernels: Vec<KernelKind>,
    /// Wall treatments of the cases with walls.
    pub walls: Vec<WallTreatment>,
    /// Bisection steps of the CFL search in (0, 1] after the trial at 1.
    pub cfl_bisections: usize,
    pub h_over_dx: Vec<f64>,
    /// Initial jitter, fractions of dx (0 is the row's baseline).
    pub jitters: Vec<f64>,
    /// c₀ over the case's flow speed.
    pub c0_factors: Vec<f64>,
    /// Dynamic viscosities (Pa·s).
    pub viscosities: Vec<f64>,
    /// The kernels whose rows run the jitter, sound-speed and viscosity sweeps (every row runs
    /// the CFL search and the h/dx range).
    pub sweep_kernels: Vec<KernelKind>,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        use ApproxKind::*;
        use KernelKind::*;
        use WeightingKind::*;
        let approximations = vec![
            (SymmetricSph, Volume),
            (CorrectedSph, Volume),
            (MlsLinear, Kernel),
            (MlsLinear, Volume),
            (MlsQuadratic, Volume),
        ];
        let walls = vec![WallTreatment::Dummy, WallTreatment::Particle];
        let settings = |drop_dx: f64, column: f64, dam: f64| {
            vec![
                Setting {
                    case: CaseKind::EllipticalDrop,
                    resolution: drop_dx,
                    end_time: crate::studies::elliptical_drop::END_TIME,
                },
                Setting {
                    case: CaseKind::HydrostaticColumn,
                    resolution: column,
                    end_time: 2.0,
                },
                Setting {
                    case: CaseKind::DamBreak,
                    resolution: dam,
                    // τ = 2.4, the dam-break study's end
                    end_time: 2.4 / (crate::cases::dam_break::G / 0.05715f64).sqrt(),
                },
            ]
        };
        match level {
            Level::Quick => Self {
                settings: settings(0.1, 10.0, 10.0),
                approximations: vec![(SymmetricSph, Volume), (MlsLinear, Volume)],
                kernels: vec![CubicSpline],
                walls,
                cfl_bisections: 2,
                h_over_dx: vec![1.3, 2.0],
                jitters: vec![0.0, 0.3],
                c0_factors: vec![3.0],
                viscosities: vec![10.0],
                sweep_kernels: vec![CubicSpline],
            },
            // the quintic spline's rows (its 3h support: 38 % of the map's run time with it)
            // run with `--full`, for the report's 20 minutes
            Level::Default => Self {
                settings: settings(0.1, 10.0, 10.0),
                approximations,
                kernels: vec![CubicSpline, WendlandC2],
                walls,
                cfl_bisections: 5,
                h_over_dx: vec![1.0, 1.25, 1.5, 1.75, 2.0],
                jitters: vec![0.0, 0.1, 0.2, 0.3],
                c0_factors: vec![20.0, 10.0, 5.0, 3.0],
                viscosities: vec![0.0, 0.1, 1.0, 10.0],
                sweep_kernels: vec![CubicSpline],
            },
            Level::Full => Self {
                settings: settings(0.05, 20.0, 20.0),
                approximations,
                kernels: vec![CubicSpline, QuinticSpline, WendlandC2, WendlandC4],
                walls,
                cfl_bisections: 6,
                h_over_dx: (0..=10).map(|k| 1.0 + 0.1 * f64::from(k)).collect(),
                jitters: vec![0.0, 0.1, 0.2, 0.3],
                c0_factors: vec![20.0, 10.0, 5.0, 3.0],
                viscosities: vec![0.0, 0.01, 0.1, 1.0, 10.0],
                sweep_kernels: vec![CubicSpline, QuinticSpline, WendlandC2, WendlandC4],
            },
        }
    }

    /// Every row of `case`, in report order (the drop has no walls: one row per approximation
    /// and kernel).
    pub fn variants(&self, case: CaseKind) -> Vec<Discretisation> {
        let walls: &[WallTreatment] = if case.has_walls() {
            &self.walls
        } else {
            &[WallTreatment::Dummy]
        };
        let mut out = Vec::new();
        for &(approximation, weighting) in &self.approximations {
            for &walls in walls {
                for &kernel in &self.kernels {
                    out.push(Discretisation {
                        approximation,
                        weighting,
                        kernel,
                        walls,
                    });
                }
            }
        }
        out
    }
}

/// The CFL search of a row: the trial at 1, then bisection between the largest CFL that
/// completed and the smallest that did not.
#[derive(Clone, Debug, Default, Serialize)]
pub struct CflSearch {
    /// The largest CFL that completed (None: none did, down to `smallest_failed`).
    pub largest_completed: Option<f64>,
    /// The smallest CFL that did not complete (None: CFL = 1, the interval's end, completed).
    pub smallest_failed: Option<f64>,
    /// (CFL, completed) of every trial, in order.
    pub trials: Vec<(f64, bool)>,
}

/// One row of the map: a variant on a case.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub case: CaseKind,
    pub variant: Discretisation,
    pub label: String,
    /// The trial with the defaults (CFL 0.2, the studies' h/dx, no jitter, the case's c₀ and
    /// μ); a refused baseline means the scene refuses the row, and nothing else is run.
    pub baseline: Trial,
    pub cfl: CflSearch,
    /// (h/dx, trial).
    pub h_over_dx: Vec<(f64, Trial)>,
    /// (jitter / dx, trial); empty where the row runs no sweeps.
    pub jitter: Vec<(f64, Trial)>,
    /// (c₀ / U, trial).
    pub c0: Vec<(f64, Trial)>,
    /// (μ in Pa·s, trial).
    pub mu: Vec<(f64, Trial)>,
    /// Wall time of the row's trials (s).
    pub wall_seconds: f64,
}

impl Row {
    /// The least and largest h/dx that completed, with whether every value between completed.
    pub fn h_range(&self) -> Option<(f64, f64, bool)> {
        let done: Vec<f64> = self
            .h_over_dx
            .iter()
            .filter(|t| t.1.completed())
            .map(|t| t.0)
            .collect();
        let (lo, hi) = (*done.first()?, *done.last()?);
        let contiguous = self
            .h_over_dx
            .iter()
            .filter(|t| t.0 >= lo && t.0 <= hi)
            .all(|t| t.1.completed());
        Some((lo, hi, contiguous))
    }

    /// Every trial of the row with a label of its knob.
    pub fn trials(&self) -> Vec<(String, &Trial)> {
        let mut out = vec![("baseline".to_string(), &self.baseline)];
        out.extend(
            self.h_over_dx
                .iter()
                .map(|(v, t)| (format!("h/dx = {v}"), t)),
        );
        out.extend(
            self.jitter
                .iter()
                .map(|(v, t)| (format!("jitter {v} dx"), t)),
        );
        out.extend(self.c0.iter().map(|(v, t)| (format!("c₀ = {v} U"), t)));
        out.extend(self.mu.iter().map(|(v, t)| (format!("μ = {v} Pa·s"), t)));
        out
    }
}

/// Runs the CFL search of a row.
fn search_cfl(setting: &Setting, variant: &Discretisation, bisections: usize) -> CflSearch {
    let completes = |cfl: f64| {
        let knobs = Knobs {
            cfl: Some(cfl),
            ..Knobs::default()
        };
        run_trial(setting, variant, &knobs).completed()
    };
    let mut s = CflSearch::default();
    let at_one = completes(1.0);
    s.trials.push((1.0, at_one));
    if at_one {
        s.largest_completed = Some(1.0);
        return s;
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..bisections {
        let mid = 0.5 * (lo + hi);
        let ok = completes(mid);
        s.trials.push((mid, ok));
        if ok {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    s.largest_completed = (lo > 0.0).then_some(lo);
    s.smallest_failed = Some(hi);
    s
}

/// Runs every trial of one row.
pub fn run_row(cfg: &Config, setting: &Setting, variant: &Discretisation) -> Row {
    let start = Instant::now();
    let baseline = run_trial(setting, variant, &Knobs::default());
    let mut row = Row {
        case: setting.case,
        variant: *variant,
        label: variant.label(setting.case),
        baseline,
        cfl: CflSearch::default(),
        h_over_dx: Vec::new(),
        jitter: Vec::new(),
        c0: Vec::new(),
        mu: Vec::new(),
        wall_seconds: 0.0,
    };
    if row.baseline.refused() {
        return row;
    }
    let sweep = |values: &[f64], knobs: &dyn Fn(f64) -> Knobs| -> Vec<(f64, Trial)> {
        values
            .iter()
            .map(|&v| (v, run_trial(setting, variant, &knobs(v))))
            .collect()
    };
    row.cfl = search_cfl(setting, variant, cfg.cfl_bisections);
    row.h_over_dx = sweep(&cfg.h_over_dx, &|h| Knobs {
        h_over_dx: Some(h),
        ..Knobs::default()
    });
    if cfg.sweep_kernels.contains(&variant.kernel) {
        row.jitter = cfg
            .jitters
            .iter()
            .map(|&j| {
                let trial = if j == 0.0 {
                    row.baseline.clone()
                } else {
                    run_trial(
                        setting,
                        variant,
                        &Knobs {
                            jitter: j,
                            ..Knobs::default()
                        },
                    )
                };
                (j, trial)
            })
            .collect();
        row.c0 = sweep(&cfg.c0_factors, &|f| Knobs {
            c0_factor: Some(f),
            ..Knobs::default()
        });
        row.mu = sweep(&cfg.viscosities, &|mu| Knobs {
            mu: Some(mu),
            ..Knobs::default()
        });
    }
    row.wall_seconds = start.elapsed().as_secs_f64();
    row
}

/// The study's runs: the rows of every case.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub rows: Vec<Row>,
}

/// Runs every row, the rows of a case two at a time (each trial is deterministic on its own,
/// so the results do not depend on the thread count).
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    let mut rows = Vec::new();
    for setting in &cfg.settings {
        let start = Instant::now();
        let variants = cfg.variants(setting.case);
        let case_rows: Vec<Row> = variants
            .par_iter()
            .map(|v| run_row(cfg, setting, v))
            .collect();
        let trials: usize = case_rows
            .iter()
            .map(|r| r.trials().len() + r.cfl.trials.len())
            .sum();
        progress(&format!(
            "{}: {} rows, {trials} trials, {:.1} s",
            setting.case.name(),
            case_rows.len(),
            start.elapsed().as_secs_f64()
        ));
        rows.extend(case_rows);
    }
    Runs { rows }
}

/// The rows the gates judge: cubic spline, dummy walls (the studies' own choice).
fn gated(row: &Row) -> bool {
    row.variant.kernel == KernelKind::CubicSpline && row.variant.walls == WallTreatment::Dummy
}

/// The (case, approximation) pairs of `cfg` without a row the scene runs: none, unless a
/// scene refuses a combination. Bookkeeping of the map, tested (`tests/stability.rs`) rather
/// than gated.
pub fn uncovered(cfg: &Config, runs: &Runs) -> Vec<String> {
    cfg.settings
        .iter()
        .flat_map(|s| cfg.approximations.iter().map(move |a| (s.case, *a)))
        .filter(|(case, a)| {
            !runs.rows.iter().any(|r| {
                r.case == *case
                    && (r.variant.approximation, r.variant.weighting) == *a
                    && !r.baseline.refused()
            })
        })
        .map(|(case, (a, w))| format!("{}: {} {}", case.name(), a.name(), w.name()))
        .collect()
}

/// The gates: the rows of the studies' own choice (cubic spline, dummy walls) complete at
/// the defaults, and at the default CFL.
pub fn gates(runs: &Runs) -> Vec<Gate> {
    let base: Vec<&Row> = runs.rows.iter().filter(|r| gated(r)).collect();
    let not_completing = base.iter().filter(|r| !r.baseline.completed()).count();
    let below_default = base
        .iter()
        .filter(|r| {
            r.cfl
                .largest_completed
                .is_none_or(|c| c < galsph::scene::defaults::CFL)
        })
        .count();
    vec![
        Gate::at_most(
            "cubic-spline, dummy-wall rows whose baseline (the defaults) does not complete",
            not_completing as f64,
            0.0,
        ),
        Gate::at_most(
            format!(
                "cubic-spline, dummy-wall rows whose largest completing CFL is below the default \
                 {}",
                galsph::scene::defaults::CFL
            ),
            below_default as f64,
            0.0,
        ),
    ]
}

/// "1.2e-3", "×" (did not complete) or "–" (refused).
fn cell_text(t: &Trial) -> String {
    if t.refused() {
        "–".into()
    } else if t.completed() {
        fmt_num(t.error)
    } else {
        "×".into()
    }
}

fn cfl_text(r: &Row) -> String {
    match (r.cfl.largest_completed, r.cfl.smallest_failed) {
        (Some(1.0), None) => "1 (the interval's end)".into(),
        (Some(c), _) => format!("{c:.3}"),
        (None, Some(f)) => format!("< {f:.3}"),
        (None, None) => "–".into(),
    }
}

fn h_text(r: &Row) -> String {
    match r.h_range() {
        Some((lo, hi, true)) => format!("{lo} … {hi}"),
        Some((lo, hi, false)) => format!("{lo} … {hi}, with gaps"),
        None if r.h_over_dx.is_empty() => "–".into(),
        None => "none".into(),
    }
}

fn sweep_text(trials: &[(f64, Trial)]) -> String {
    if trials.is_empty() {
        return "not run".into();
    }
    trials
        .iter()
        .map(|(_, t)| cell_text(t))
        .collect::<Vec<_>>()
        .join(" / ")
}

pub fn body(cfg: &Config, runs: &Runs) -> String {
    let mut s = setup_section(cfg);
    for st in &cfg.settings {
        s.push_str(&case_section(cfg, st, runs));
    }
    s
}

/// The cases, the knobs and what completing means.
fn setup_section(cfg: &Config) -> String {
    let mut s = String::new();
    s.push_str("## Setup\n\n");
    for st in &cfg.settings {
        let res = st.case.resolution_label(st.resolution);
        s.push_str(&format!(
            "- **{}**: {res}, to t = {} s; error: {}.\n",
            st.case.name(),
            fmt_num(st.end_time),
            st.case.error_name()
        ));
    }
    s.push('\n');
    s.push_str(
        &PROSE.fill(
            "setup",
            &[
                ("cfl", &galsph::scene::defaults::CFL),
                ("bisections", &cfg.cfl_bisections),
                (
                    "h_over_dx",
                    &cfg.h_over_dx
                        .iter()
                        .map(|v| v.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                ("seed", &trial::JITTER_SEED),
                ("jitters", &join(&cfg.jitters)),
                ("c0_factors", &join(&cfg.c0_factors)),
                ("viscosities", &join(&cfg.viscosities)),
                (
                    "sweep_kernels",
                    &cfg.sweep_kernels
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                ("collapse", &DT_COLLAPSE),
            ],
        ),
    );
    s.push_str("\n\n");
    s
}

/// One case's table of rows and why its failed trials stopped.
fn case_section(cfg: &Config, st: &Setting, runs: &Runs) -> String {
    let mut s = String::new();
    let rows: Vec<&Row> = runs.rows.iter().filter(|r| r.case == st.case).collect();
    s.push_str(&format!("## {}\n\n", capitalise(st.case.name())));
    s.push_str(&format!(
        "Error: {}. Sweeps list their values in the order of the setup; × did not \
         complete, – refused by the scene.\n\n",
        st.case.error_name()
    ));
    let mut t = Table::new([
        "variant".to_string(),
        "baseline".into(),
        "largest CFL".into(),
        "h/dx that completes".into(),
        format!("jitter {}", join(&cfg.jitters)),
        format!("c₀/U {}", join(&cfg.c0_factors)),
        format!("μ {}", join(&cfg.viscosities)),
        "fallback rows (baseline)".into(),
        "wall time (s)".into(),
    ]);
    for r in &rows {
        if r.baseline.refused() {
            t.row([
                r.label.clone(),
                r.baseline.failure.clone().unwrap_or_default(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
                "–".into(),
            ]);
            continue;
        }
        t.row([
            r.label.clone(),
            cell_text(&r.baseline),
            cfl_text(r),
            h_text(r),
            sweep_text(&r.jitter),
            sweep_text(&r.c0),
            sweep_text(&r.mu),
            r.baseline.fallback_rows.to_string(),
            format!("{:.1}", r.wall_seconds),
        ]);
    }
    s.push_str(&t.to_markdown());
    let mut f = Table::new(["variant", "trial", "stopped at t (s)", "why"]);
    let mut failures = 0;
    for r in &rows {
        if r.baseline.refused() {
            continue;
        }
        for (knob, trial) in r.trials() {
            if let Some(why) = trial.failure.as_ref().filter(|_| !trial.refused()) {
                f.row([r.label.clone(), knob, fmt_num(trial.end_time), why.clone()]);
                failures += 1;
            }
        }
    }
    if failures > 0 {
        s.push_str(&format!(
            "\n<details><summary>Why the {failures} trials that did not complete stopped \
             (the CFL search's trials are in metrics.json)</summary>\n\n{}\n</details>\n",
            f.to_markdown()
        ));
    }
    s.push_str("\nThe heat maps of this case are at the end of the report.\n\n");
    s
}

fn join(values: &[f64]) -> String {
    values
        .iter()
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

fn heat_cell(t: &Trial) -> Cell {
    if t.refused() {
        Cell::Refused
    } else if t.completed() {
        Cell::Value {
            value: t.error,
            text: format!("{:.1e}", t.error),
        }
    } else {
        Cell::Failed
    }
}

/// Per case: the error heat map (rows × every knob value) and the largest-CFL map (rows of
/// approximation and walls × kernels).
pub fn plots(cfg: &Config, runs: &Runs) -> Vec<Plot> {
    let mut plots = Vec::new();
    for st in &cfg.settings {
        let rows: Vec<&Row> = runs.rows.iter().filter(|r| r.case == st.case).collect();
        plots.push(knob_heat_map(cfg, st, &rows));
        plots.push(cfl_heat_map(cfg, st, &rows));
    }
    plots
}

/// The error of every row's trials against each knob, for one case.
fn knob_heat_map(cfg: &Config, st: &Setting, rows: &[&Row]) -> Plot {
    let group = |heading: &str, values: &[f64]| ColumnGroup {
        heading: heading.into(),
        labels: values.iter().map(|x| x.to_string()).collect(),
    };
    let groups = vec![
        ColumnGroup {
            heading: "baseline".into(),
            labels: vec!["".into()],
        },
        group("h/dx", &cfg.h_over_dx),
        group("jitter / dx", &cfg.jitters),
        group("c₀ / U", &cfg.c0_factors),
        group("μ (Pa·s)", &cfg.viscosities),
    ];
    let cells_of = |trials: &[(f64, Trial)], n: usize, refused: bool| -> Vec<Cell> {
        if refused {
            return vec![Cell::Refused; n];
        }
        if trials.is_empty() {
            return vec![Cell::Absent; n];
        }
        trials.iter().map(|(_, t)| heat_cell(t)).collect()
    };
    let cells = rows
        .iter()
        .map(|r| {
            let refused = r.baseline.refused();
            let mut c = vec![heat_cell(&r.baseline)];
            c.extend(cells_of(&r.h_over_dx, cfg.h_over_dx.len(), refused));
            c.extend(cells_of(&r.jitter, cfg.jitters.len(), refused));
            c.extend(cells_of(&r.c0, cfg.c0_factors.len(), refused));
            c.extend(cells_of(&r.mu, cfg.viscosities.len(), refused));
            c
        })
        .collect();
    Plot::Heat(HeatMap {
        stem: format!("stability_{}", st.case.stem()),
        title: format!("{}: error against each knob", capitalise(st.case.name())),
        value_label: "log10 error".into(),
        log: true,
        scale: None,
        groups,
        row_labels: rows.iter().map(|r| r.label.clone()).collect(),
        cells,
    })
}

/// The largest CFL that completes: rows (approximation, walls), columns kernels, for one case.
fn cfl_heat_map(cfg: &Config, st: &Setting, rows: &[&Row]) -> Plot {
    // largest CFL: rows (approximation, walls), columns kernels
    let mut row_keys: Vec<(ApproxKind, WeightingKind, WallTreatment)> = Vec::new();
    for r in rows {
        let key = (
            r.variant.approximation,
            r.variant.weighting,
            r.variant.walls,
        );
        if !row_keys.contains(&key) {
            row_keys.push(key);
        }
    }
    let cfl_cells = row_keys
        .iter()
        .map(|key| {
            cfg.kernels
                .iter()
                .map(|&k| {
                    let r = rows.iter().find(|r| {
                        (
                            r.variant.approximation,
                            r.variant.weighting,
                            r.variant.walls,
                        ) == *key
                            && r.variant.kernel == k
                    });
                    match r {
                        Some(r) if r.baseline.refused() => Cell::Refused,
                        Some(r) => match r.cfl.largest_completed {
                            Some(c) => Cell::Value {
                                value: c,
                                text: format!("{c:.3}"),
                            },
                            None => Cell::Failed,
                        },
                        None => Cell::Absent,
                    }
                })
                .collect()
        })
        .collect();
    let row_labels = row_keys
        .iter()
        .map(|&(a, w, walls)| {
            let v = Discretisation {
                approximation: a,
                weighting: w,
                kernel: KernelKind::CubicSpline,
                walls,
            };
            // the label without its kernel
            let l = v.label(st.case);
            l.replace(" · cubic spline", "")
        })
        .collect();
    Plot::Heat(HeatMap {
        stem: format!("cfl_{}", st.case.stem()),
        title: format!(
            "{}: largest CFL that completes (bisection in (0, 1])",
            capitalise(st.case.name())
        ),
        value_label: "CFL".into(),
        log: false,
        scale: Some((0.0, 1.0)),
        groups: vec![ColumnGroup {
            heading: "kernel".into(),
            labels: cfg
                .kernels
                .iter()
                .map(|k| short_kernel(*k).to_string())
                .collect(),
        }],
        row_labels,
        cells: cfl_cells,
    })
}

fn short_kernel(k: KernelKind) -> &'static str {
    match k {
        KernelKind::CubicSpline => "cubic",
        KernelKind::QuinticSpline => "quintic",
        KernelKind::WendlandC2 => "W. C2",
        KernelKind::WendlandC4 => "W. C4",
        KernelKind::TruncatedGaussian => "Gauss",
    }
}

/// `galsph report stability`.
pub struct Stability;

impl Study for Stability {
    const NAME: &'static str = "stability";
    const ABOUT: &'static str =
        "stability map: largest CFL, h/dx range, jitter, c0 and viscosity per variant";
    const TITLE: &'static str =
        "Stability map: where each approximation, kernel and wall treatment stops working";
    const SUMMARY: &'static str = "Every approximation × kernel × wall treatment runs the \
        elliptical drop, the hydrostatic column and the dam break at coarse resolutions: the \
        largest Courant number at which the run completes (bisection), the range of h/dx that \
        completes, and the error against initial jitter, sound speed and viscosity, with a heat \
        map per case.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(_: &Config, runs: &Runs) -> Vec<Gate> {
        gates(runs)
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(cfg: &Config, runs: &Runs) -> Vec<Plot> {
        plots(cfg, runs)
    }
}
