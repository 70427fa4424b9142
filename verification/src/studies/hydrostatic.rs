//! Hydrostatic column (`galsph report hydrostatic`): walls and gravity against the exact
//! profile p = ρ₀g(H − z), v = 0, over resolutions, variants, and a long run.

use crate::cases::hydrostatic::{measure, ColumnCase, ColumnMetrics};
use crate::cases::uniform_pressure::{patch_residual, PatchResidual};
use crate::cases::DIFFUSION_DELTA;
use crate::report::{
    fit_order, fmt_num, pressure_picture, Curve, Gate, Level, LogLogPlot, Plot, Series,
    StudyReport, Table, XyPlot,
};
use crate::studies::Progress;
use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::run::{run, Schedule};
use galsph::walls::WallTreatment;
use serde::Serialize;
use std::time::Instant;

/// One run of the column.
#[derive(Clone, Debug, Serialize)]
pub struct ColumnRun {
    pub case: ColumnCase,
    pub particles: usize,
    pub steps: u64,
    pub end_time: f64,
    pub failure: Option<String>,
    /// Metrics at every output; the last is the end state (or the last before a failure).
    pub history: Vec<ColumnMetrics>,
    /// Max penetrations seen at any output.
    pub max_penetrations: usize,
    /// Least-squares slope of log(kinetic energy) against t over the second half (1/s):
    /// positive means growing.
    pub kinetic_growth_rate: f64,
    /// Mean kinetic energy over the last quarter of the run over its mean over the third
    /// quarter: above 1 means growing. Means over many sloshing periods, so unlike the log fit
    /// of the instantaneous energy it is not swayed by where the oscillation's minima fall.
    pub kinetic_quarter_ratio: f64,
    /// (z, p_simulated) of the fluid particles at the end, for plots.
    #[serde(skip)]
    pub profile: Vec<(f64, f64)>,
    /// (x, y, p) of the fluid particles at the end, for the particle picture.
    #[serde(skip)]
    pub final_state: Vec<(f64, f64, f64)>,
    /// Particle moves by the wall clearance constraint (particle × step).
    pub wall_corrections: u64,
    pub wall_seconds: f64,
}

/// Runs `case` to `end_time` or `max_steps`, measuring `outputs` times.
pub fn run_column(
    case: &ColumnCase,
    end_time: f64,
    max_steps: Option<u64>,
    outputs: usize,
) -> ColumnRun {
    let start = Instant::now();
    let mut sim = case.build();
    let top0 = sim.pos[..sim.n_fluid]
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut history = Vec::new();
    let schedule = Schedule {
        end_time,
        output_interval: end_time / outputs as f64,
        max_steps,
    };
    let result = run(
        &mut sim,
        &schedule,
        false,
        |s| {
            history.push(measure(case, s, top0));
            Ok::<(), String>(())
        },
        |_| {},
    );
    let failure = result.err().map(|e| e.describe());
    if failure.is_none() && history.last().is_some_and(|m| m.time < sim.time) {
        history.push(measure(case, &sim, top0));
    }
    let p = sim.pressures();
    let profile = (0..sim.n_fluid).map(|i| (sim.pos[i].y, p[i])).collect();
    let final_state = (0..sim.n_fluid)
        .map(|i| (sim.pos[i].x, sim.pos[i].y, p[i]))
        .collect();
    let half: Vec<&ColumnMetrics> = history
        .iter()
        .filter(|m| m.time >= 0.5 * sim.time && m.kinetic_per_mass_over_gh > 0.0)
        .collect();
    let kinetic_growth_rate = if half.len() >= 3 {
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
    } else {
        f64::NAN
    };
    let mean_ke = |a: f64, b: f64| {
        let w: Vec<f64> = history
            .iter()
            .filter(|m| m.time >= a * sim.time && m.time <= b * sim.time)
            .map(|m| m.kinetic_per_mass_over_gh)
            .collect();
        w.iter().sum::<f64>() / w.len() as f64
    };
    let kinetic_quarter_ratio = mean_ke(0.75, 1.0) / mean_ke(0.5, 0.75);
    ColumnRun {
        case: *case,
        particles: sim.n_fluid,
        steps: sim.steps,
        end_time: sim.time,
        failure,
        max_penetrations: history.iter().map(|m| m.penetrations).max().unwrap_or(0),
        history,
        kinetic_growth_rate,
        kinetic_quarter_ratio,
        profile,
        final_state,
        wall_corrections: sim.wall_corrections,
        wall_seconds: start.elapsed().as_secs_f64(),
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
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        match level {
            Level::Quick => Self {
                resolutions: vec![20, 40],
                end_time: 0.5,
                long_resolution: 40,
                long_steps: 0,
            },
            Level::Default => Self {
                resolutions: vec![20, 40, 80],
                end_time: 1.0,
                long_resolution: 40,
                long_steps: 50_000,
            },
            Level::Full => Self {
                resolutions: vec![20, 40, 80, 160],
                end_time: 1.0,
                long_resolution: 40,
                long_steps: 50_000,
            },
        }
    }
}

/// The study's runs: (convergence runs, variant runs at H/dx = 40, long run).
pub fn run_all(
    cfg: &Config,
    progress: Progress,
) -> (Vec<ColumnRun>, Vec<ColumnRun>, Option<ColumnRun>) {
    let report = |r: &ColumnRun, what: &str| {
        progress(&format!(
            "{what} H/dx = {} α = {} δ = {} {} {} {:?}: {} steps, {}",
            r.case.resolution,
            r.case.alpha,
            r.case.delta,
            r.case.approximation.name(),
            r.case.kernel.name(),
            r.case.walls,
            r.steps,
            r.failure.clone().unwrap_or_else(|| "ok".into())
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
    let conv: Vec<ColumnRun> = cfg
        .resolutions
        .iter()
        .map(|&res| {
            let r = run_column(&primary(res), cfg.end_time, None, 20);
            report(&r, "convergence");
            r
        })
        .collect();
    // the paper's scheme, without the stabiliser
    let mut variants = vec![{
        let case = ColumnCase {
            alpha: 0.0,
            ..primary(40)
        };
        let r = run_column(&case, cfg.end_time, None, 20);
        report(&r, "variant (paper, α = 0)");
        r
    }];
    // the paper's scheme with δ-SPH density diffusion instead
    let case = ColumnCase {
        alpha: 0.0,
        delta: DIFFUSION_DELTA,
        ..primary(40)
    };
    let r = run_column(&case, cfg.end_time, None, 20);
    report(&r, "variant (α = 0, δ-SPH)");
    variants.push(r);
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        for approx in [ApproxKind::MlsLinear, ApproxKind::ClassicSph] {
            for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
                let r = run_column(
                    &ColumnCase::standard(40, approx, kernel, walls),
                    cfg.end_time,
                    None,
                    20,
                );
                report(&r, "variant");
                variants.push(r);
            }
        }
    }
    let long = (cfg.long_steps > 0).then(|| {
        // measured every 0.05 s (the step count ends the run long before t = 1000 s), so the
        // kinetic-energy trend is fitted through the sloshing, not aliased by it
        let r = run_column(
            &primary(cfg.long_resolution),
            1e3,
            Some(cfg.long_steps),
            20_000,
        );
        report(&r, "long run");
        r
    });
    (conv, variants, long)
}

fn last(r: &ColumnRun) -> ColumnMetrics {
    r.history.last().copied().unwrap_or_default()
}

/// Gates: dummy walls, linear MLS, α = [`crate::cases::STABILISER_ALPHA`].
pub fn gates(conv: &[ColumnRun], long: Option<&ColumnRun>) -> Vec<Gate> {
    let at = |res: usize| conv.iter().find(|r| r.case.resolution == res);
    let ok = |r: &ColumnRun| r.failure.is_none();
    let l2_40 = at(40)
        .filter(|r| ok(r))
        .map_or(f64::NAN, |r| last(r).l2_pressure);
    let decreasing = conv
        .windows(2)
        .all(|w| ok(&w[0]) && ok(&w[1]) && last(&w[1]).l2_pressure < last(&w[0]).l2_pressure);
    let mut g = vec![
        Gate::at_most(
            "dummy walls, mls_linear, H/dx = 40: relative L2 pressure error at the end",
            l2_40,
            0.01,
        ),
        Gate::at_least(
            "dummy walls, mls_linear: L2 pressure error decreases with every refinement (1 = yes)",
            f64::from(u8::from(decreasing && conv.len() >= 2)),
            1.0,
        ),
        Gate::at_most(
            "dummy walls, mls_linear, H/dx = 40: kinetic energy per unit mass / (g·H) at the end",
            at(40)
                .filter(|r| ok(r))
                .map_or(f64::NAN, |r| last(r).kinetic_per_mass_over_gh),
            1e-4,
        ),
        Gate::at_most(
            "dummy walls, mls_linear: wall penetrations, all resolutions (clearance constraint on)",
            conv.iter()
                .map(|r| r.max_penetrations as f64)
                .fold(0.0, f64::max),
            0.0,
        ),
    ];
    if let Some(l) = long {
        g.push(Gate::at_least(
            "long run (H/dx = 40) completes its steps",
            l.steps as f64,
            50_000.0,
        ));
        g.push(Gate::at_most(
            "long run: kinetic energy does not grow over the second half (mean over the last \
             quarter / mean over the third)",
            if l.failure.is_some() {
                f64::NAN
            } else {
                l.kinetic_quarter_ratio
            },
            1.0,
        ));
    }
    g
}

fn row(t: &mut Table, r: &ColumnRun) {
    let m = last(r);
    t.row([
        r.case.resolution.to_string(),
        r.case.approximation.name().into(),
        r.case.kernel.name().into(),
        format!("{:?}", r.case.walls).to_lowercase(),
        r.case.alpha.to_string(),
        r.case.delta.to_string(),
        r.particles.to_string(),
        r.steps.to_string(),
        format!("{:.3}", r.end_time),
        fmt_num(m.l2_pressure),
        fmt_num(m.linf_pressure),
        fmt_num(m.l2_pressure_interior),
        fmt_num(m.kinetic_per_mass_over_gh),
        fmt_num(m.surface_drift),
        fmt_num(m.bottom_pressure_ratio),
        r.max_penetrations.to_string(),
        r.wall_corrections.to_string(),
        r.failure
            .clone()
            .map_or("ok".into(), |f| format!("failed: {f}")),
    ]);
}

fn table() -> Table {
    Table::new([
        "H/dx",
        "approximation",
        "kernel",
        "walls",
        "α",
        "δ",
        "particles",
        "steps",
        "t end (s)",
        "L2 p err",
        "L∞ p err / ρgH",
        "L2 p err interior",
        "KE/(M g H)",
        "surface drift / H",
        "bottom p / (W/L)",
        "penetrations",
        "wall corrections",
        "status",
    ])
}

/// The uniform-pressure patch test (one zero-length step each) at the study's resolutions,
/// both wall treatments, linear MLS with the two kernels of the variants.
fn patch_tests(cfg: &Config) -> Vec<PatchResidual> {
    let mut out = Vec::new();
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            for &res in &cfg.resolutions {
                out.push(patch_residual(res, ApproxKind::MlsLinear, kernel, walls));
            }
        }
    }
    out
}

/// Runs the study at `level` and assembles its report.
pub fn run_study(level: Level, progress: Progress) -> StudyReport {
    let start = Instant::now();
    let cfg = Config::for_level(level);
    let (conv, variants, long) = run_all(&cfg, progress);
    let gates = gates(&conv, long.as_ref());

    let mut body = String::from(
        "## Setup\n\nH = 1 m of water in an open tank 1 m wide (walls to 1.5 m), ρ₀ = 1000 kg/m³, \
         g = 9.81 m/s², Tait γ = 7, c₀ = 10√(gH) = 31.3 m/s, inviscid, free-slip walls, \
         densities from eq. 17, at rest, gravity on from t = 0; h = 1.3 dx (cubic spline, \
         Wendland C2), CFL 0.2. **The runs use Monaghan's artificial viscosity α = 0.1** (a \
         stabiliser the paper does not use; `method.artificial_viscosity`): the paper's scheme, \
         α = 0 (first variant row), grows particle-scale velocity modes from the free surface \
         after about a second, earlier at finer resolution; the Galerkin operators with nodal \
         integration do not see those modes, so only a pair term damps them. The second variant \
         row replaces it by δ-SPH density diffusion (δ = 0.1, `method.density_diffusion`, \
         Antuono et al. 2010), which damps the density noise instead. Pressure errors are \
         relative to the exact profile (L2) or to \
         ρ₀gH (L∞); *interior* excludes particles within 2h of the walls and the surface. *Penetrations*: \
         fluid particles behind a wall line at an output; *wall corrections*: moves by the \
         clearance constraint, a safeguard not in the paper (a fluid particle that comes closer \
         than dx/4 to a wall line is put back there and its velocity into the wall removed), \
         counted per particle and step, so the penetration gate is read together with it.\n\n",
    );
    body += "## Convergence (dummy walls, linear MLS, cubic spline)\n\n";
    let mut t = table();
    conv.iter().for_each(|r| row(&mut t, r));
    body += &t.to_markdown();
    body += &format!("\n## Variants at H/dx = 40, t = {} s\n\n", cfg.end_time);
    let mut t = table();
    variants.iter().for_each(|r| row(&mut t, r));
    body += &t.to_markdown();
    let patch = patch_tests(&cfg);
    body += "\n## Uniform-pressure patch test\n\n\
             The same operators on a closed 1 m box filled at one uniform pressure p = 10⁴ Pa, no \
             gravity (`verification/src/cases/uniform_pressure.rs`): the exact force is zero, so the largest \
             acceleration, in units of p/(ρ dx), measures how far the discrete operators are \
             from the divergence identity ∫∇N_i dV = ∮N_i n dS — in the interior \
             (Σ_k ∇N_i(x_k) V_k = 0), and next to the walls, where the domain term meets the \
             wall treatment. A residual that does not fall with dx is a force that grows as 1/dx \
             at fixed pressure: at the floor of a column (p = ρgH) it is that number times gH/dx. \
             The particle walls' force includes the boundary-quadrature correction of the force \
             pass (`solver/src/simulation/step.rs`, step 5) on the nodes with a wall node within their \
             support; \
             with the eq. 33 term alone the residual next to them was 0.124 (cubic spline) and \
             0.152 (Wendland C2) at every resolution.\n\n";
    let mut t = Table::new([
        "side/dx",
        "approximation",
        "kernel",
        "walls",
        "max ‖a‖ / (p/ρdx), within two supports of a wall",
        "max ‖a‖ / (p/ρdx), interior",
    ]);
    for r in &patch {
        t.row([
            r.resolution.to_string(),
            r.approximation.name().into(),
            r.kernel.name().into(),
            format!("{:?}", r.walls).to_lowercase(),
            fmt_num(r.near_wall),
            fmt_num(r.interior),
        ]);
    }
    body += &t.to_markdown();
    if let Some(l) = &long {
        body +=
            &format!(
            "\n## Long run\n\nH/dx = {}, up to {} steps: {} steps to t = {:.3} s; {}. Kinetic energy \
             over the second half: mean over the last quarter / mean over the third quarter \
             {} (the gate), least-squares growth rate of log KE {} 1/s (swayed by where the \
             sloshing minima fall; sampled every 0.05 s).\n",
            l.case.resolution,
            cfg.long_steps,
            l.steps,
            l.end_time,
            l.failure
                .clone()
                .map_or("completed".into(), |f| format!("stopped: {f}")),
            fmt_num(l.kinetic_quarter_ratio),
            fmt_num(l.kinetic_growth_rate),
        );
    }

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
        plots.push(Plot::Xy(XyPlot {
            stem: "pressure_profile".into(),
            title: format!(
                "pressure against height, H/dx = 40, t = {:.2} s",
                r.end_time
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
                    points: vec![(0.0, 1000.0 * 9.81), (1.0, 0.0)],
                    dots: false,
                },
            ],
            log_y: false,
            equal_aspect: false,
        }));
        plots.push(Plot::Xy(pressure_picture(
            "particles".into(),
            format!(
                "particles coloured by pressure, H/dx = 40, t = {:.2} s",
                r.end_time
            ),
            &r.final_state,
        )));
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
    if let Some(l) = &long {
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

    StudyReport {
        name: "hydrostatic",
        title: "Hydrostatic column (eq. 17): walls and gravity against the exact profile",
        summary: "A water column at rest in an open tank must stay at rest with p = ρ₀g(H − z): \
                  pressure error over resolutions and variants, kinetic energy, surface drift, \
                  bottom pressure, wall penetrations, and a long run."
            .into(),
        level,
        parameters: serde_json::to_value(&cfg).unwrap(),
        gates,
        body,
        plots,
        results: serde_json::json!({
            "convergence": conv,
            "variants": variants,
            "long_run": long,
            "uniform_pressure": patch,
        }),
        wall_seconds: start.elapsed().as_secs_f64(),
    }
}
