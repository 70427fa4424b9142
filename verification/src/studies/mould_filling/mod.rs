//! The paper's mould filling (`galsph report mould_filling`, §4, Figures 4–7): a jet through an
//! inlet fills a circular mould with a core. The jet front before the impact, the impact time,
//! the two fronts round the core and their symmetry, when they meet, the filled area against the
//! injected volume, probe pressures, penetrations counted before any correction, the
//! self-convergence of the fronts, wall and approximation variants, and pictures like Figure 5.
//! The case and its reconstructed geometry are in [`crate::cases::mould_filling`].

/// The report's prose (`mould_filling.md`).
const PROSE: Template = Template(include_str!("mould_filling.md"));

pub mod run;

use crate::cases::mould_filling::{
    MouldCase, MouldState, FIGURE6_AFTER_IMPACT, PAPER_RESOLUTION, STUDY_C0,
};
use crate::cases::Stabilisation;
use crate::report::{
    col, fmt_num, self_convergence_series, self_convergence_table, table_of, Column, Curve, Gate,
    Level, LogLogPlot, ParticlePlot, Plot, SelfConvergence, Template, XyPlot,
};
use crate::studies::safeguard_share::safeguard_gates;
use crate::studies::{Progress, Study};
use galsph::approx::ApproxKind;
use galsph::walls::{WallPressure, WallTreatment};
use rayon::prelude::*;
use run::{run_mould, MouldRun};
use serde::Serialize;

/// Parameters of the study.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// w/dx of the self-convergence runs, coarsest first (the finest is the reference).
    pub resolutions: Vec<f64>,
    /// End time of every run, from the opening of the gate (s).
    pub end_time: f64,
    /// Sound speed of the runs (m/s): the paper's 1 000 m/s costs 5.5 times the steps of
    /// 10 U; [`Config::c0_check`] measures what that changes.
    pub c0: f64,
    /// Variants (the paper's particle walls, symmetric SPH, the paper's scheme, the centripetal
    /// wall pressure) at this w/dx.
    pub variants_at: Option<f64>,
    /// A run at the paper's c₀ at this w/dx, against the same run at `c0`.
    pub c0_check: Option<f64>,
}

impl Config {
    pub fn for_level(level: Level) -> Self {
        match level {
            Level::Quick => Self {
                resolutions: vec![8.0, 12.0, 16.0],
                end_time: 0.003,
                c0: STUDY_C0,
                variants_at: None,
                c0_check: None,
            },
            Level::Default => Self {
                // the paper's w/dx = 28 is with --full: at 20 the finest run costs a third as
                // much (particles ∝ (w/dx)², steps ∝ w/dx), and at 28 it was a sixth of the
                // default report's particle-steps (#43: the report in 20 minutes)
                resolutions: vec![8.0, 14.0, 20.0],
                end_time: END_TIME,
                c0: STUDY_C0,
                variants_at: Some(14.0),
                c0_check: Some(8.0),
            },
            Level::Full => Self {
                resolutions: vec![8.0, 14.0, PAPER_RESOLUTION, 56.0],
                end_time: END_TIME,
                c0: STUDY_C0,
                variants_at: Some(PAPER_RESOLUTION),
                c0_check: Some(PAPER_RESOLUTION),
            },
        }
    }

    /// The gated configuration at w/dx = `resolution`, at the study's c₀.
    pub fn case(&self, resolution: f64) -> MouldCase {
        MouldCase {
            c0: self.c0,
            ..MouldCase::paper(resolution)
        }
    }
}

/// The end of the runs (s).
pub const END_TIME: f64 = crate::cases::mould_filling::END_TIME;

/// The study's runs.
#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    /// The gated configuration (linear MLS W_V, dummy walls, the recommended scheme) at every
    /// resolution.
    pub convergence: Vec<MouldRun>,
    /// Variants: the paper's particle walls, symmetric SPH, the paper's scheme, the centripetal
    /// wall pressure, c₀.
    pub variants: Vec<MouldRun>,
}

/// Every run, two at a time, the finest first (each run's results are the same bits however
/// it is scheduled; its wall time is of shared cores).
pub fn run_all(cfg: &Config, progress: Progress) -> Runs {
    let finest = *cfg.resolutions.last().unwrap();
    let mut variants = Vec::new();
    if let Some(n) = cfg.variants_at {
        let base = cfg.case(n);
        variants.push(MouldCase {
            walls: WallTreatment::Particle,
            ..base
        });
        variants.push(MouldCase {
            approximation: ApproxKind::SymmetricSph,
            ..base
        });
        variants.push(MouldCase {
            stabilisers: Stabilisation::paper(),
            ..base
        });
        variants.push(MouldCase {
            wall_pressure: WallPressure::Centripetal,
            ..base
        });
    }
    if let Some(n) = cfg.c0_check {
        variants.push(MouldCase {
            c0: MouldCase::paper(n).c0,
            ..cfg.case(n)
        });
    }
    let jobs: Vec<(MouldCase, bool)> = cfg
        .resolutions
        .iter()
        .rev()
        .map(|&n| (cfg.case(n), n == finest || n == PAPER_RESOLUTION))
        .chain(variants.into_iter().map(|c| (c, false)))
        .collect();
    let mut runs: Vec<MouldRun> = jobs
        .par_iter()
        .with_max_len(1)
        .map(|(case, clouds)| {
            let mut r = run_mould(case, cfg.end_time, *clouds);
            r.label = label(cfg, case);
            progress(&format!(
                "{}, w/dx = {}: {}",
                label(cfg, case),
                case.resolution,
                match &r.run.failure {
                    None => format!("{} steps, {:.1} s", r.run.steps, r.run.wall_seconds),
                    Some(f) => format!("FAILED: {f}"),
                }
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

/// "mls_linear W_V, dummy walls" and whatever differs from the gated configuration.
pub fn label(cfg: &Config, c: &MouldCase) -> String {
    let weighting = match c.approximation {
        ApproxKind::MlsLinear | ApproxKind::MlsQuadratic => format!(" {}", c.weighting.name()),
        _ => String::new(),
    };
    let mut s = format!(
        "{}{weighting}, {} walls",
        c.approximation.name(),
        galsph::scene::scene_name(&c.walls)
    );
    if c.stabilisers != Stabilisation::recommended() {
        s += &format!(", {} scheme", c.stabilisers.label());
    }
    if c.wall_pressure != WallPressure::default() {
        s += ", centripetal wall pressure";
    }
    if c.c0 != cfg.c0 {
        s += &format!(", c₀ = {} m/s", c.c0);
    }
    s
}

/// The gated run: the paper's resolution.
fn gated(runs: &Runs) -> Option<&MouldRun> {
    runs.convergence
        .iter()
        .find(|r| r.case.resolution == PAPER_RESOLUTION)
        .or(runs.convergence.last())
}

/// A quantity of a sample.
type Measure = fn(&MouldState) -> f64;

/// The metrics whose self-convergence the study measures, with their scale: name, value of a
/// sample, and the length that makes it dimensionless.
const METRICS: [(&str, Measure, Scale); 3] = [
    (
        "jet front (before the impact)",
        |s| s.jet_front,
        Scale::Radius,
    ),
    ("right front φ_R", |s| s.front_right, Scale::Angle),
    ("left front φ_L", |s| s.front_left, Scale::Angle),
];

#[derive(Clone, Copy)]
enum Scale {
    Radius,
    Angle,
}

/// Each metric's self-convergence over the resolution series, over R (positions) or in
/// radians (angles).
pub fn convergence(runs: &Runs) -> Vec<SelfConvergence> {
    let resolutions: Vec<f64> = runs.convergence.iter().map(|r| r.case.resolution).collect();
    METRICS
        .iter()
        .map(|&(name, f, scale)| {
            let series: Vec<Option<Vec<f64>>> = runs
                .convergence
                .iter()
                .map(|r| r.run.completed().then(|| r.samples.iter().map(f).collect()))
                .collect();
            let length = match scale {
                Scale::Radius => runs.convergence.first().map_or(f64::NAN, |r| r.case.radius),
                Scale::Angle => 1.0,
            };
            SelfConvergence::new(name, resolutions.clone(), &series, length)
        })
        .collect()
}

/// The asymmetry gate's limit, over R.
pub const ASYMMETRY_LIMIT: f64 = 0.05;
/// The front-speed gate's limit, relative.
pub const SPEED_LIMIT: f64 = 0.02;

/// The filled-area gate's limit: |A − V| over the wet region's boundary length P times dx.
/// The ½ level of the indicator places each boundary within dx/2 of the particles' edge, and
/// counting cells of dx/2 by their centres adds up to dx/4 more: |A − V| ≤ ¾ P dx.
pub const FILLED_AREA_LIMIT: f64 = 0.75;

/// The pass/fail criteria (the gated configuration at the paper's resolution, w/dx = 28, with
/// `--full`; at the finest resolution of the level otherwise). The mass
/// account and the inflow are bookkeeping of the inlets, tested as invariants in the tests
/// (`tests/mould_filling.rs`), not gated here.
pub fn gates(runs: &Runs) -> Vec<Gate> {
    let mut g = Vec::new();
    let Some(r) = gated(runs) else {
        return g;
    };
    let at = format!("mls_linear W_V, w/dx = {}", r.case.resolution);
    let done = |x: f64| if r.run.completed() { x } else { f64::NAN };
    let u = r.case.speed;
    g.push(Gate::at_most(
        format!("{at}: jet front speed before the impact, |v − U| / U (U = {u} m/s)"),
        done((r.front_speed() - u).abs() / u),
        SPEED_LIMIT,
    ));
    g.push(Gate::at_most(
        format!("{at}: front asymmetry R |φ_R − φ_L| / R from the impact until the fronts meet"),
        done(r.worst_asymmetry() / r.case.radius),
        ASYMMETRY_LIMIT,
    ));
    g.push(Gate::at_most(
        format!(
            "{at}: filled area against the fluid's volume Σ m/ρ, |A − V| / (P dx) with P the \
             wet region's boundary, worst output"
        ),
        done(r.worst_filled_area()),
        FILLED_AREA_LIMIT,
    ));
    g.push(Gate::at_most(
        format!("{at}: fluid particles behind a wall, counted every step before any correction"),
        r.run.counters.penetrations as f64,
        0.0,
    ));
    g.extend(safeguard_gates(&at, &r.run, r.case.resolution, "w"));
    g.push(Gate::at_most(
        format!("{at}: runs that stop (NaN, a particle lost, Δt collapse)"),
        f64::from(u8::from(!r.run.completed())),
        0.0,
    ));
    for q in convergence(runs) {
        g.extend(q.gates("w/dx"));
    }
    g
}

fn num(x: f64) -> String {
    if x.is_finite() {
        fmt_num(x)
    } else {
        "—".into()
    }
}

fn columns() -> Vec<Column<MouldRun>> {
    vec![
        col("run", |r: &MouldRun| r.label.clone()),
        col("w/dx", |r| fmt_num(r.case.resolution)),
        col("fluid particles", |r| r.run.particles.to_string()),
        col("wall particles", |r| r.wall_particles.to_string()),
        col("steps", |r| r.run.steps.to_string()),
        col("front speed (m/s)", |r| num(r.front_speed())),
        col("impact (ms)", |r| num(1e3 * r.impact_time())),
        col("fronts meet (ms)", |r| num(1e3 * r.meeting_time())),
        col("worst asymmetry / R", |r| {
            num(r.worst_asymmetry() / r.case.radius)
        }),
        col("filled area / injected volume", |r| {
            r.samples
                .last()
                .map_or("—".into(), |s| num(s.filled_area / s.injected_volume))
        }),
        col("|A − V| / (P dx), worst", |r| num(r.worst_filled_area())),
        col("penetrations", |r| r.run.counters.penetrations.to_string()),
        col("fallback rows", |r| {
            r.run.counters.fallback_rows.to_string()
        }),
        col("fallback / rows", |r| {
            num(r.run.counters.fallback_fraction())
        }),
        col("splash releases / particle-step", |r| {
            num(r.run.counters.release_fraction())
        }),
        col("wall time (s)", |r| fmt_num(r.run.wall_seconds)),
        col("node-steps/s", |r| num(r.particle_steps_per_second)),
        col("status", |r| r.run.status()),
    ]
}

/// The markdown sections.
pub fn body(cfg: &Config, runs: &Runs) -> String {
    let c = cfg.case(PAPER_RESOLUTION);
    let mut s = PROSE.fill(
        "setup",
        &[
            ("radius", &c.radius),
            ("core", &c.core_radius),
            ("gate", &c.gate_width),
            ("speed", &c.speed),
            ("rho0", &c.rho0),
            ("mu", &c.mu),
            ("gravity", &c.gravity),
            ("paper_resolution", &PAPER_RESOLUTION),
            (
                "particles",
                &gated(runs).map_or("—".into(), |r| r.run.particles.to_string()),
            ),
            ("c0", &cfg.c0),
            ("mach", &fmt_num(c.speed / cfg.c0)),
            ("c0_check", &cfg.c0_check.map_or("—".into(), fmt_num)),
            ("end_time", &cfg.end_time),
            ("output", &run::OUTPUT_INTERVAL),
            ("bulk", &Stabilisation::recommended().stabilisers.bulk()),
        ],
    );
    s += "\n\n";
    s += "## Every resolution\n\nThe study runs two runs at a time, the finest first; wall \
        times are of runs sharing the two cores.\n\n";
    s += &table_of(&columns(), &runs.convergence).to_markdown();
    if let Some(r) = gated(runs) {
        s += &findings(r);
    }
    s += "\n## Self-convergence\n\nRMS over the outputs (the jet front over R, the fronts' \
        angles in radians):\n\n";
    s += &self_convergence_table("w/dx", &convergence(runs));
    if !runs.variants.is_empty() {
        s += "\n## Variants\n\nThe paper's particle walls against dummy walls, classic SPH (its \
            symmetric form, which runs with dummy walls only) against linear MLS, the paper's \
            scheme, the wall pressure with the centripetal acceleration of the fluid along the \
            cavity and the core (`method.wall_pressure = \"centripetal\"`; the default is \
            Adami et al.'s eq. 27 as published, g only), and the paper's c₀:\n\n";
        s += &table_of(&columns(), &runs.variants).to_markdown();
    }
    s
}

/// What the gated run's failing gates come from, in numbers: when the first particle got
/// behind a wall, and where the fronts were at their largest asymmetry.
fn findings(r: &MouldRun) -> String {
    let (t_imp, t_meet) = (r.impact_time(), r.meeting_time());
    let mut s = format!(
        "\nAt w/dx = {}: the impact at {} ms, the fronts meet at {} ms. ",
        r.case.resolution,
        num(1e3 * t_imp),
        num(1e3 * t_meet)
    );
    let until_meeting = r
        .samples
        .iter()
        .filter(|x| t_meet.is_nan() || x.time <= t_meet)
        .map(|x| x.penetrations)
        .max()
        .unwrap_or(0);
    match r.samples.iter().find(|x| x.penetrations > 0) {
        Some(first) => {
            s += &format!(
                "The first fluid particle behind a wall line was counted by the output at {} ms \
                 ({} particle-steps by the end, {until_meeting} by the time the fronts met). ",
                num(1e3 * first.time),
                r.run.counters.penetrations,
            )
        }
        None => s += "No fluid particle got behind a wall line. ",
    }
    let t1 = if t_meet.is_nan() {
        f64::INFINITY
    } else {
        t_meet
    };
    let after = |x: &&MouldState| x.time >= t_imp && x.time <= t1 && x.asymmetry.is_finite();
    let early = r
        .samples
        .iter()
        .filter(|x| x.time >= t_imp && x.time <= t_imp + 1e-3 && x.asymmetry.is_finite())
        .map(|x| x.asymmetry / r.case.radius)
        .fold(0.0, f64::max);
    if let Some(w) = r
        .samples
        .iter()
        .filter(after)
        .max_by(|a, b| a.asymmetry.total_cmp(&b.asymmetry))
    {
        s += &format!(
            "The fronts were furthest apart at {} ms, φ_R = {} and φ_L = {} rad ({} R); in the \
             first millisecond after the impact they agree to {} R. The particle pictures \
             below show the paths of the two streams.\n",
            num(1e3 * w.time),
            num(w.front_right),
            num(w.front_left),
            num(w.asymmetry / r.case.radius),
            num(early)
        );
    }
    s
}

/// The output nearest to time `t` of a run's clouds.
fn nearest(r: &MouldRun, t: f64) -> Option<&(f64, run::Cloud)> {
    r.clouds
        .iter()
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
}

/// The pictures' times after the impact (s): six stages and the paper's Figure 6.
pub const PICTURES_AFTER_IMPACT: [f64; 7] =
    [-1e-3, 0.0, 1e-3, 2e-3, 3e-3, 4.5e-3, FIGURE6_AFTER_IMPACT];

/// The plots: fronts and budgets over time, self-convergence, probes, and the pictures.
pub fn plots(runs: &Runs) -> Vec<Plot> {
    let mut plots = time_plots(runs);
    if let Some(r) = gated(runs) {
        plots.extend(gated_run_plots(r));
    }
    plots.push(Plot::LogLog(LogLogPlot {
        stem: "self_convergence".into(),
        title: "difference between successive resolutions (RMS over time)".into(),
        x_label: "dx / w (the finer run)".into(),
        y_label: "difference (over R; angles in rad)".into(),
        series: self_convergence_series(&convergence(runs)),
    }));
    for r in runs.convergence.iter().filter(|r| !r.clouds.is_empty()) {
        plots.extend(particle_plots(r));
    }
    plots
}

/// `f` of every sample of a run against time, where it is finite.
fn series(r: &MouldRun, f: Measure) -> Vec<(f64, f64)> {
    r.samples
        .iter()
        .map(|s| (s.time, f(s)))
        .filter(|p| p.1.is_finite())
        .collect()
}

/// A plot of `curves` against time.
fn xy(stem: &str, title: &str, y: &str, curves: Vec<Curve>) -> Plot {
    Plot::Xy(XyPlot {
        stem: stem.into(),
        title: title.into(),
        x_label: "t (s)".into(),
        y_label: y.into(),
        curves,
        log_y: false,
        equal_aspect: false,
    })
}

/// The jet front, the two fronts and their asymmetry over time, for every run.
fn time_plots(runs: &Runs) -> Vec<Plot> {
    let mut plots = Vec::new();
    let all: Vec<&MouldRun> = runs.convergence.iter().chain(&runs.variants).collect();
    let curves = |f: Measure| -> Vec<Curve> {
        all.iter()
            .map(|r| Curve {
                label: format!("{}, w/dx = {}", r.label, r.case.resolution),
                points: series(r, f),
                dots: false,
            })
            .collect()
    };
    plots.push(xy(
        "jet_front",
        "jet front on the axis before the impact",
        "y (m)",
        curves(|s| s.jet_front),
    ));
    let mut fronts = curves(|s| s.front_right);
    for c in fronts.iter_mut() {
        c.label = format!("φ_R, {}", c.label);
    }
    fronts.extend(curves(|s| s.front_left).into_iter().map(|mut c| {
        c.label = format!("φ_L, {}", c.label);
        c
    }));
    plots.push(xy(
        "fronts",
        "the two fronts round the core (φ = π: the top)",
        "φ (rad)",
        fronts,
    ));
    plots.push(xy(
        "asymmetry",
        "front asymmetry",
        "R |φ_R − φ_L| / R",
        curves(|s| s.asymmetry / crate::cases::mould_filling::MouldCase::paper(1.0).radius),
    ));
    plots
}

/// The filled area against the injected volume and the probe pressures of the gated run.
fn gated_run_plots(r: &MouldRun) -> Vec<Plot> {
    let mut plots = Vec::new();
    plots.push(xy(
        "filled_area",
        &format!(
            "filled area and injected volume, w/dx = {}",
            r.case.resolution
        ),
        "area (m² per m of depth)",
        vec![
            Curve {
                label: "filled area (c ≥ ½)".into(),
                points: series(r, |s| s.filled_area),
                dots: false,
            },
            Curve {
                label: "injected volume M_in / ρ₀".into(),
                points: series(r, |s| s.injected_volume),
                dots: false,
            },
        ],
    ));
    let probes = r.case.probes();
    plots.push(xy(
        "probes",
        &format!("probe pressures, w/dx = {}", r.case.resolution),
        "p (Pa)",
        (0..probes.len())
            .map(|k| Curve {
                label: format!(
                    "{} ({:.4}, {:.4}) m",
                    probes[k].0, probes[k].1.x, probes[k].1.y
                ),
                points: r
                    .samples
                    .iter()
                    .map(|s| (s.time, s.probes[k]))
                    .filter(|p| p.1.is_finite())
                    .collect(),
                dots: false,
            })
            .collect(),
    ));
    plots
}

/// The particle pictures of a run after the impact, one colour scale for all of them.
fn particle_plots(r: &MouldRun) -> Vec<Plot> {
    let mut plots = Vec::new();
    let t_imp = r.impact_time();
    if !t_imp.is_finite() {
        return Vec::new();
    }
    let pictures: Vec<&(f64, run::Cloud)> = PICTURES_AFTER_IMPACT
        .iter()
        .filter_map(|&dt| nearest(r, t_imp + dt))
        .collect();
    let fastest = pictures
        .iter()
        .flat_map(|p| p.1.iter().map(|q| q.2))
        .fold(r.case.speed, f64::max);
    let walls = wall_lines(&r.case);
    for (t, cloud) in pictures {
        plots.push(Plot::Particles(ParticlePlot {
            stem: format!(
                "particles_{}_{}",
                r.case.resolution,
                (t * 1e5).round() as i64
            ),
            title: format!(
                "w/dx = {}, t = {} ms, {} ms after the impact",
                r.case.resolution,
                fmt_num(1e3 * t),
                fmt_num(1e3 * (t - t_imp))
            ),
            value_label: "|v| (m/s)".into(),
            particles: cloud.clone(),
            overlays: walls.clone(),
            range: Some((0.0, fastest)),
        }));
    }
    plots
}

/// The wall lines of the mould, for the pictures.
fn wall_lines(c: &MouldCase) -> Vec<(String, Vec<(f64, f64)>)> {
    let circle = |r: f64, a0: f64, a1: f64| -> Vec<(f64, f64)> {
        (0..=200)
            .map(|k| {
                let a = a0 + (a1 - a0) * k as f64 / 200.0;
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let gap = c.gap_half_angle();
    let half = std::f64::consts::FRAC_PI_2;
    let (w, y) = (0.5 * c.gate_width, c.gate_y());
    let l = crate::cases::mould_filling::RUNNER_LENGTH;
    vec![
        (
            "walls".into(),
            circle(c.radius, -half + gap, 3.0 * half - gap),
        ),
        (
            String::new(),
            circle(c.core_radius, 0.0, std::f64::consts::TAU),
        ),
        (String::new(), vec![(-w, y - l), (-w, y)]),
        (String::new(), vec![(w, y - l), (w, y)]),
    ]
}

/// The study (`galsph report mould_filling`).
pub struct MouldFilling;

impl Study for MouldFilling {
    const NAME: &'static str = "mould_filling";
    const ABOUT: &'static str = "the paper's mould filling through an inlet: fronts round a core";
    const TITLE: &'static str =
        "Mould filling through an inlet (the paper's second example): fronts round the core";
    const SUMMARY: &'static str = "A jet enters a circular mould with a core through a gate at \
        18 m/s (§4, Figures 4–7, geometry reconstructed) and splits round the core. The jet \
        front's speed, the impact time, the two fronts' angular positions, symmetry and meeting \
        time, the filled area against the injected volume, probe pressures and wall \
        penetrations over time; the fronts' self-convergence; the paper's particle walls, \
        classic SPH, the paper's scheme, the centripetal wall pressure and the paper's c₀ as \
        variants; pictures of the velocity magnitude.";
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

    fn plots(_: &Config, runs: &Runs) -> Vec<Plot> {
        plots(runs)
    }
}
