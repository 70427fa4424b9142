//! Dam break against Martin & Moyce (1952) (`galsph report dam_break`): surge front Z(T) and
//! residual height H(τ) over resolutions and variants.

use crate::cases::dam_break::{
    best_shift, deviation, experiment, front, height, interpolate, point_deviations, DamBreakCase,
    G,
};
use crate::cases::{Stabilisation, STABILISER_ALPHA};
use crate::report::{
    col, fmt_num, pressure_picture, table_of, Column, Curve, Gate, Level, Plot, SelfConvergence,
    Table, Template, XyPlot,
};
use crate::runner::{each_output, run_case, schedule, RunRecord};
use crate::studies::safeguard_share::safeguard_gates;
use crate::studies::{Progress, Study};
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::mass::MassTreatment;
use galsph::walls::WallTreatment;
use rayon::prelude::*;
use serde::Serialize;

pub use crate::cases::dam_break::{FRONT_T_MAX, HEIGHT_T_MAX, SHIFT_SEARCH};
/// Largest time shift a run may need to match the experiment (|ΔT| ≤ 0.4, the gate).
pub const SHIFT_LIMIT: f64 = 0.4;

/// The report's prose (`dam_break.md`).
const PROSE: Template = Template(include_str!("dam_break.md"));

/// Particles (x, y, p) at front time T, for a picture.
pub type Picture = (f64, Vec<(f64, f64, f64)>);

/// One dam-break run.
#[derive(Clone, Debug, Serialize)]
pub struct DamRun {
    pub case: DamBreakCase,
    #[serde(flatten)]
    pub run: RunRecord,
    /// (T, Z) and (τ, H) at every output.
    pub front: Vec<(f64, f64)>,
    pub height: Vec<(f64, f64)>,
    pub front_rms: f64,
    pub front_max: f64,
    pub shift: f64,
    pub front_rms_shifted: f64,
    pub height_rms: f64,
    pub height_max: f64,
    /// Z at T = 2.
    pub front_at_t2: f64,
    pub penetrations: usize,
    /// The least fluid density at any output over ρ₀ (how far spray expands, which a clipped
    /// tension no longer resists).
    pub rho_min_ratio: f64,
    /// Four instants, for the pictures.
    #[serde(skip)]
    pub snapshots: Vec<Picture>,
}

/// Runs `case` until τ = `tau_end`, recording front and height `outputs` times.
pub fn run_dam(case: &DamBreakCase, tau_end: f64, outputs: usize, pictures: bool) -> DamRun {
    let t_end = tau_end / (G / case.a).sqrt();
    let (mut fr, mut he, mut snaps, mut pen) = (Vec::new(), Vec::new(), Vec::new(), 0usize);
    let mut rho_min = f64::INFINITY;
    let l = case.floor * case.a;
    let mut count = 0usize;
    let (run, sim) = run_case(
        || case.build(),
        &schedule(t_end, outputs, None),
        &mut each_output(|s| {
            fr.push((case.front_time(s.time), front(case, s)));
            he.push((case.height_time(s.time), height(case, s)));
            pen = pen.max(
                s.pos[..s.n_fluid]
                    .iter()
                    .filter(|p| p.x < 0.0 || p.y < 0.0 || p.x > l)
                    .count(),
            );
            if pictures && count.is_multiple_of((outputs / 4).max(1)) && snaps.len() < 4 {
                let p = s.pressures();
                snaps.push((
                    case.front_time(s.time),
                    (0..s.n_fluid)
                        .map(|i| (s.pos[i].x, s.pos[i].y, p[i]))
                        .collect(),
                ));
            }
            rho_min = s.rho[..s.n_fluid].iter().fold(rho_min, |a, &r| a.min(r));
            count += 1;
        }),
    );
    let (front_rms, front_max) = deviation(&fr, &experiment("front"), FRONT_T_MAX, 0.0);
    let (shift, front_rms_shifted) =
        best_shift(&fr, &experiment("front"), FRONT_T_MAX, SHIFT_SEARCH);
    let (height_rms, height_max) = deviation(&he, &experiment("height"), HEIGHT_T_MAX, 0.0);
    DamRun {
        case: *case,
        run,
        front_at_t2: if fr.last().is_some_and(|p| p.0 >= 2.0) {
            interpolate(&fr, 2.0)
        } else {
            f64::NAN
        },
        front: fr,
        height: he,
        front_rms,
        front_max,
        shift,
        front_rms_shifted,
        height_rms,
        height_max,
        penetrations: pen,
        rho_min_ratio: rho_min / sim.params.material.rho0,
        snapshots: snaps,
    }
}

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// a/dx of the convergence runs (linear MLS, W_V, dummy walls).
    pub resolutions: Vec<usize>,
    /// τ at the end of every run (covers T = √2·τ for the front).
    pub tau_end: f64,
    pub outputs: usize,
    /// Whether the variant runs at a/dx = 40 are made.
    pub variants: bool,
    /// Whether the sensitivity runs, the other approximations and walls, and the Galerkin-form
    /// classic SPH row are made too (`--full`: the default report's budget).
    pub heavy_variants: bool,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        match level {
            // three resolutions up to the gated a/dx = 40, so that every gate is evaluated
            Level::Quick => Self {
                resolutions: vec![10, 20, 40],
                tau_end: 2.4,
                outputs: 60,
                variants: false,
                heavy_variants: false,
            },
            // a/dx = 80 (12 800 particles, 16 000 steps) is behind --full: it took half the
            // study's time
            Level::Default => Self {
                resolutions: vec![10, 20, 40],
                tau_end: 2.4,
                outputs: 120,
                variants: true,
                heavy_variants: false,
            },
            Level::Full => Self {
                resolutions: vec![10, 20, 40, 80, 160],
                tau_end: 2.4,
                outputs: 120,
                variants: true,
                heavy_variants: true,
            },
        }
    }
}

fn primary(res: usize) -> DamBreakCase {
    DamBreakCase::standard(
        res,
        ApproxKind::MlsLinear,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    )
}

/// The sound speeds of the sensitivity runs (the primary case at a/dx = 40 otherwise): is the
/// front's deviation set by compressibility?
pub const SENSITIVITY: [f64; 1] = [30.0];

/// The variants at a/dx = 40 besides the stabiliser comparisons (`--full`): linear MLS with
/// W, quadratic MLS, symmetric SPH, and the paper's particle walls.
const OTHER_VARIANTS: [(ApproxKind, WeightingKind, WallTreatment); 4] = [
    (
        ApproxKind::MlsLinear,
        WeightingKind::Kernel,
        WallTreatment::Dummy,
    ),
    (
        ApproxKind::MlsQuadratic,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    ),
    (
        ApproxKind::SymmetricSph,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    ),
    (
        ApproxKind::MlsLinear,
        WeightingKind::Volume,
        WallTreatment::Particle,
    ),
];

/// The mass matrices of the variant rows besides the lumped one.
const MASSES: [MassTreatment; 3] = [
    MassTreatment::RowSum,
    MassTreatment::Consistent,
    MassTreatment::Mixed(0.5),
];

/// The runs of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    /// Linear MLS W_V, dummy walls, at each resolution.
    pub convergence: Vec<DamRun>,
    /// Other variants at a/dx = 40.
    pub variants: Vec<DamRun>,
    /// The primary case at a/dx = 40 with another c₀ ([`SENSITIVITY`]).
    pub sensitivity: Vec<DamRun>,
}

/// Every run of the study at `cfg` (variants and sensitivity runs where the level asks).
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    let say = |r: &DamRun| {
        progress(&format!(
            "a/dx = {} c0 = {} {} {} {} {:?}: {} steps, {}",
            r.case.resolution,
            r.case.c0,
            r.case.stabilisers.label(),
            r.case.approximation.name(),
            r.case.weighting.name(),
            r.case.walls,
            r.run.steps,
            r.run.failure.clone().unwrap_or_else(|| "ok".into())
        ))
    };
    let conv: Vec<DamRun> = cfg
        .resolutions
        .iter()
        .map(|&res| {
            let r = run_dam(&primary(res), cfg.tau_end, cfg.outputs, res == 40);
            say(&r);
            r
        })
        .collect();
    // the variants and the sensitivity runs, two at a time: at 3 200 particles two runs on a
    // thread each get through more particle-steps than one run on both threads, and each run's
    // results are the same bits however it is scheduled (their wall times are of shared cores)
    let (mut variant_cases, mut sensitivity_cases) = (Vec::new(), Vec::new());
    if cfg.variants {
        let base = primary(40);
        // the paper's scheme and the recommended one less each stabiliser
        for stabilisers in Stabilisation::comparisons() {
            variant_cases.push(DamBreakCase {
                stabilisers,
                ..base
            });
        }
        // the other mass matrices (eq. 30–31, `reports/mass_matrix/`)
        for mass in MASSES {
            variant_cases.push(DamBreakCase { mass, ..base });
        }
        // the other approximations and the particle walls only with --full (the default
        // report's budget: these four rows took 115 s of its wall time)
        let others = if cfg.heavy_variants {
            &OTHER_VARIANTS[..]
        } else {
            &[]
        };
        for &(approx, w, walls) in others {
            variant_cases.push(DamBreakCase::standard(40, approx, w, walls));
        }
        if cfg.heavy_variants {
            variant_cases.push(DamBreakCase::standard(
                40,
                ApproxKind::ClassicSph,
                WeightingKind::Volume,
                WallTreatment::Dummy,
            ));
            for c0 in SENSITIVITY {
                sensitivity_cases.push(DamBreakCase { c0, ..base });
            }
        }
    }
    let run_each = |cases: &[DamBreakCase]| -> Vec<DamRun> {
        let runs: Vec<DamRun> = cases
            .par_iter()
            .map(|case| {
                let r = run_dam(case, cfg.tau_end, cfg.outputs, false);
                say(&r);
                r
            })
            .collect();
        runs
    };
    let (variants, sensitivity) = (run_each(&variant_cases), run_each(&sensitivity_cases));
    Runs {
        convergence: conv,
        variants,
        sensitivity,
    }
}

/// Gates: linear MLS (W_V) with dummy walls at a/dx = 40, the recommended stabilisers, the wall
/// clearance constraint off.
pub fn gates(conv: &[DamRun], tau_end: f64) -> Vec<Gate> {
    let r40 = conv.iter().find(|r| r.case.resolution == 40);
    let get = |f: &dyn Fn(&DamRun) -> f64| {
        r40.map_or(
            f64::NAN,
            |r| if r.run.completed() { f(r) } else { f64::NAN },
        )
    };
    let through = r40.map_or(0.0, |r| {
        f64::from(u8::from(
            r.run.completed() && r.case.height_time(r.run.end_time) >= tau_end * (1.0 - 1e-9),
        ))
    });
    let mut g = vec![
        Gate::at_least(
            format!("a/dx = 40: runs through τ = {tau_end} (1 = yes)"),
            through,
            1.0,
        ),
        Gate::at_most(
            "a/dx = 40: front RMS relative deviation, raw, T ≤ 2.5",
            get(&|r| r.front_rms),
            0.137,
        ),
        Gate::at_most(
            "a/dx = 40: front RMS relative deviation after the best shift, T ≤ 2.5",
            get(&|r| r.front_rms_shifted),
            0.025,
        ),
        Gate::at_most(
            "a/dx = 40: |best shift ΔT| (searched in [−1, 1])",
            get(&|r| r.shift.abs()),
            SHIFT_LIMIT,
        ),
        Gate::at_most(
            "a/dx = 40: residual height RMS relative deviation, τ ≤ 2.4",
            get(&|r| r.height_rms),
            0.108,
        ),
        Gate::at_most(
            "a/dx = 40: fluid particles behind a wall, counted every step before any correction \
             (particle × step)",
            get(&|r| r.run.counters.penetrations as f64),
            0.0,
        ),
    ];
    match r40 {
        Some(r) => g.extend(safeguard_gates("a/dx = 40", &r.run, 40.0, "a")),
        None => g.push(Gate::at_most("a/dx = 40: the gated run", f64::NAN, 0.0)),
    }
    g.extend(front_convergence(conv).gates("a/dx"));
    g
}

/// The front at T = 2's self-convergence over the resolution series (Z is over a already).
pub fn front_convergence(conv: &[DamRun]) -> SelfConvergence {
    let series: Vec<Option<Vec<f64>>> = conv
        .iter()
        .map(|r| r.run.completed().then(|| vec![r.front_at_t2]))
        .collect();
    let resolutions = conv.iter().map(|r| r.case.resolution as f64).collect();
    SelfConvergence::new("front Z at T = 2", resolutions, &series, 1.0)
}

/// The columns of the run tables.
fn run_columns() -> Vec<Column<DamRun>> {
    vec![
        col("a/dx", |r| r.case.resolution.to_string()),
        col("variant", |r| {
            format!(
                "{} {}",
                r.case.approximation.name(),
                r.case.weighting.name()
            )
        }),
        col("walls", |r| format!("{:?}", r.case.walls).to_lowercase()),
        col("c₀ (m/s)", |r| r.case.c0.to_string()),
        col("stabilisers", |r| r.case.stabilisers.label()),
        col("mass", |r| r.case.mass.name()),
        col("particles", |r| r.run.particles.to_string()),
        col("steps", |r| r.run.steps.to_string()),
        col("front RMS (raw)", |r| fmt_num(r.front_rms)),
        col("front max (raw)", |r| fmt_num(r.front_max)),
        col("best ΔT", |r| format!("{:.3}", r.shift)),
        col("front RMS (shifted)", |r| fmt_num(r.front_rms_shifted)),
        col("height RMS", |r| fmt_num(r.height_rms)),
        col("height max", |r| fmt_num(r.height_max)),
        col("Z(T = 2)", |r| fmt_num(r.front_at_t2)),
        col("behind a wall (outputs)", |r| r.penetrations.to_string()),
        col("behind a wall before correction (particle × step)", |r| {
            r.run.counters.penetrations.to_string()
        }),
        col("ρ min / ρ₀", |r| format!("{:.3}", r.rho_min_ratio)),
        col("wall corrections", |r| {
            r.run.counters.wall_corrections.to_string()
        }),
        col("corrections per particle-step", |r| {
            fmt_num(r.run.wall_corrections_per_particle_step())
        }),
        col("fallback rows", |r| {
            r.run.counters.fallback_rows.to_string()
        }),
        col("surface shifts", |r| {
            r.run.counters.shift_surface.to_string()
        }),
        col("status", |r| r.run.status()),
    ]
}

/// The front deviation at each experimental point, raw and shifted, for the resolution runs: where
/// the shifted RMS comes from.
fn point_table(conv: &[DamRun]) -> String {
    let exp = experiment("front");
    let ok: Vec<&DamRun> = conv.iter().filter(|r| r.run.completed()).collect();
    if ok.is_empty() {
        return String::new();
    }
    let mut header = vec!["T".to_string(), "Z (exp.)".to_string()];
    for r in &ok {
        let res = r.case.resolution;
        header.push(format!("a/dx = {res}: raw"));
        header.push(format!("a/dx = {res}: shifted by {:.3}", r.shift));
    }
    let mut t = Table::new(header);
    type Points = Vec<(f64, f64)>;
    let columns: Vec<(Points, Points)> = ok
        .iter()
        .map(|r| {
            (
                point_deviations(&r.front, &exp, FRONT_T_MAX, 0.0),
                point_deviations(&r.front, &exp, FRONT_T_MAX, r.shift),
            )
        })
        .collect();
    for (k, &(tt, z)) in exp.iter().filter(|p| p.0 <= FRONT_T_MAX).enumerate() {
        let mut row = vec![format!("{tt:.2}"), format!("{z:.2}")];
        for (raw, shifted) in &columns {
            row.push(format!("{:+.1} %", 100.0 * raw[k].1));
            row.push(format!("{:+.1} %", 100.0 * shifted[k].1));
        }
        t.row(row);
    }
    // the shifted RMS over the points after the first, for each run, with the same shift
    let rest: Vec<String> = ok
        .iter()
        .zip(&columns)
        .map(|(r, (_, shifted))| {
            let d = &shifted[1..];
            let rms = (d.iter().map(|p| p.1 * p.1).sum::<f64>() / d.len() as f64).sqrt();
            format!("{:.1} % at a/dx = {}", 100.0 * rms, r.case.resolution)
        })
        .collect();
    format!(
        "\n## Front deviation by experimental point\n\n\
         (sim − exp)/exp at each of Martin & Moyce's front points with T ≤ {FRONT_T_MAX}, raw and after \
         each run's best shift: which points the shifted RMS comes from. Without the first \
         point (T = {:.2}), with the same shifts, the shifted RMS would be {} (for reading \
         only: the gate keeps every point).\n\n{}",
        exp[0].0,
        rest.join(", "),
        t.to_markdown()
    )
}

/// What the sensitivity runs say about the shifted front deviation of the primary run at
/// a/dx = 40 (empty without them).
fn sensitivity_text(conv: &[DamRun], sensitivity: &[DamRun]) -> String {
    let Some(base) = conv.iter().find(|r| r.case.resolution == 40) else {
        return String::new();
    };
    if sensitivity.is_empty() {
        return String::new();
    }
    let describe = |r: &DamRun| {
        let what = format!("c₀ = {} m/s", r.case.c0);
        match &r.run.failure {
            Some(_) => format!("{what}: the run failed (see the table)"),
            None => format!(
                "{what}: {:.2} % after ΔT = {:.3} ({:.1} % raw)",
                100.0 * r.front_rms_shifted,
                r.shift,
                100.0 * r.front_rms
            ),
        }
    };
    let lines: Vec<String> = std::iter::once(base)
        .chain(sensitivity)
        .map(|r| format!("- {}", describe(r)))
        .collect();
    format!(
        "\n## Sensitivity of the front to c₀\n\n\
         The primary case at a/dx = 40 (first line) against the same run with a higher sound \
         speed (density variations scale as 1/c₀², Δt as 1/c₀): the front RMS deviation after \
         the best shift, T ≤ {FRONT_T_MAX}. If the shifted deviation came from the model's \
         compressibility, it would move here.\n\n{}\n",
        lines.join("\n")
    )
}

/// The study (`galsph report dam_break`).
pub struct DamBreak;

impl Study for DamBreak {
    const NAME: &'static str = "dam_break";
    const ABOUT: &'static str = "dam break against the Martin & Moyce (1952) experiment";
    const TITLE: &'static str = "Dam break against Martin & Moyce (1952)";
    const SUMMARY: &'static str = "The collapse of a water column (n² = 2): surge front and \
        residual height against the experiment, raw and after the best time shift, over \
        resolutions and variants.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config::for_level(level)
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        run_all(cfg, progress)
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        gates(&runs.convergence, cfg.tau_end)
    }

    fn body(_: &Config, runs: &Runs) -> String {
        body(runs)
    }

    fn plots(_: &Config, runs: &Runs) -> Vec<Plot> {
        plots(runs)
    }
}

/// The report's sections.
fn body(runs: &Runs) -> String {
    let (conv, variants, sensitivity) = (&runs.convergence, &runs.variants, &runs.sensitivity);
    let t = table_of(
        &run_columns(),
        conv.iter().chain(variants).chain(sensitivity),
    );
    let case = primary(40);
    let mut body = setup_section(&case);
    body += "\n\n## Runs\n\n";
    body += &t.to_markdown();
    body += &point_table(conv);
    body += &sensitivity_text(conv, sensitivity);

    body
}

/// The column, the scheme, the measures, and PySPH's figures for scale.
fn setup_section(case: &DamBreakCase) -> String {
    PROSE.fill(
        "setup",
        &[
            ("n2", &crate::cases::dam_break::N2),
            ("a", &case.a),
            ("floor", &case.floor),
            ("gamma", &galsph::scene::defaults::GAMMA),
            ("c0", &case.c0),
            (
                "c_min",
                &fmt_num(10.0 * (G * crate::cases::dam_break::N2 * case.a).sqrt()),
            ),
            ("cfl", &galsph::scene::defaults::CFL),
            ("beta", &case.stabilisers.stabilisers.beta()),
            ("shift", &case.stabilisers.stabilisers.shift()),
            ("delta", &case.stabilisers.stabilisers.delta()),
            ("bulk", &case.stabilisers.stabilisers.bulk()),
            ("alpha", &STABILISER_ALPHA),
            ("clearance", &galsph::simulation::CLEARANCE),
            (
                "kappa",
                &format!("{:e}", galsph::simulation::safeguards::CONDITION_LIMIT),
            ),
            ("shift_search", &SHIFT_SEARCH),
            ("shift_limit", &SHIFT_LIMIT),
        ],
    )
}

/// Front and height against the experiment, and snapshots of the run that kept them.
fn plots(runs: &Runs) -> Vec<Plot> {
    let (conv, variants) = (&runs.convergence, &runs.variants);
    let exp_f = experiment("front");
    let exp_h = experiment("height");
    let mut fcurves = vec![Curve {
        label: "Martin & Moyce (1952)".into(),
        points: exp_f.clone(),
        dots: true,
    }];
    let mut hcurves = vec![Curve {
        label: "Martin & Moyce (1952)".into(),
        points: exp_h.clone(),
        dots: true,
    }];
    for r in conv.iter().chain(variants) {
        let l = format!(
            "{} {} {:?}, {}, a/dx = {}",
            r.case.approximation.name(),
            r.case.weighting.name(),
            r.case.walls,
            r.case.stabilisers.label(),
            r.case.resolution
        );
        fcurves.push(Curve {
            label: l.clone(),
            points: r.front.clone(),
            dots: false,
        });
        hcurves.push(Curve {
            label: l,
            points: r.height.clone(),
            dots: false,
        });
    }
    let mut plots = vec![
        Plot::Xy(XyPlot {
            stem: "front".into(),
            title: "dam break: surge front".into(),
            x_label: "T = t√(2g/a)".into(),
            y_label: "Z = x/a".into(),
            curves: fcurves,
            log_y: false,
            equal_aspect: false,
        }),
        Plot::Xy(XyPlot {
            stem: "height".into(),
            title: "dam break: residual column height".into(),
            x_label: "τ = t√(g/a)".into(),
            y_label: "H = h/(n²a)".into(),
            curves: hcurves,
            log_y: false,
            equal_aspect: false,
        }),
    ];
    if let Some(r) = conv.iter().find(|r| !r.snapshots.is_empty()) {
        for (k, (tt, pts)) in r.snapshots.iter().enumerate() {
            plots.push(pressure_picture(
                format!("snapshot_{k}"),
                format!(
                    "dam break, a/dx = {}, T = {tt:.2}, coloured by pressure",
                    r.case.resolution
                ),
                pts,
            ));
        }
    }
    plots
}
