//! `galsph report taylor_green`: the viscous term against an exact solution, and what each
//! stabiliser adds to the decay a flow should have by viscosity alone (the Taylor–Green vortex
//! on the unit periodic square, [`crate::cases::taylor_green`]).
//!
//! Each run records the kinetic energy at every output; its decay rate is the least-squares
//! slope of ln KE over the run, against the exact 16π²/Re. The L2 velocity error is taken at
//! t = 1 and t = 2 s (Re = 100). The excess decay of a run is its rate less the exact one; the
//! share of one stabiliser is the recommended scheme's rate less that of the recommended scheme
//! without it.

use crate::cases::taylor_green::{fitted_decay_rate, pysph_runs, PeerRun, TaylorGreen};
use crate::cases::Stabilisation;
use crate::report::{
    fit_order, fmt_num, Curve, Gate, Level, LogLogPlot, Plot, Series, Table, XyPlot,
};
use crate::runner::{run_case, schedule, watch, RunRecord};
use crate::studies::{Progress, Study};
use galsph::approx::ApproxKind;
use rayon::prelude::*;
use serde::Serialize;

/// The least observed order of the Re = 100 decay-rate error over the three resolutions.
pub const MIN_DECAY_ORDER: f64 = 1.0;

/// The study's configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// Particles per period of the Re = 100 and Re = 1000 convergence runs.
    pub resolutions: Vec<usize>,
    /// End of the convergence runs (s).
    pub end_time: f64,
    /// Outputs per run (the kinetic-energy samples).
    pub outputs: usize,
    /// Particles per period of the variant runs (the middle resolution).
    pub variant_n: usize,
    /// End of the variant runs (s).
    pub variant_end: f64,
    /// Whether the middle Re = 100 resolution is one PySPH ran at
    /// (`references/taylor_green/`), so that its error is gated against PySPH EDAC's.
    pub peer_check: bool,
}

/// One run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct TgRun {
    pub label: String,
    pub case: TaylorGreen,
    pub run: RunRecord,
    /// (t, KE/KE₀) at every output.
    pub kinetic: Vec<(f64, f64)>,
    /// The fitted kinetic-energy decay rate (1/s) and the exact one.
    pub decay_rate: f64,
    pub exact_rate: f64,
    /// L2 velocity errors relative to the exact amplitude at t = 1 s and t = 2 s (NaN where
    /// the run did not reach them).
    pub l2_t1: f64,
    pub l2_t2: f64,
    /// PySPH's L1 speed error ([`TaylorGreen::speed_l1_error`]) at t = 2 s (NaN where the run
    /// did not reach it).
    pub l1_t2: f64,
}

impl TgRun {
    /// (rate − exact)/exact.
    pub fn rate_error(&self) -> f64 {
        (self.decay_rate - self.exact_rate) / self.exact_rate
    }
    /// rate − exact (1/s): the numerical dissipation's share of the decay.
    pub fn excess(&self) -> f64 {
        self.decay_rate - self.exact_rate
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub re100: Vec<TgRun>,
    pub re1000: Vec<TgRun>,
    pub variants: Vec<TgRun>,
}

/// Runs `case` to `end_time` with `outputs` samples.
pub fn run(label: String, case: TaylorGreen, end_time: f64, outputs: usize) -> TgRun {
    let scene = case.scene(end_time);
    let (mut kinetic, mut l2, mut l1) = (Vec::new(), [f64::NAN; 2], f64::NAN);
    let mut ke0 = f64::NAN;
    let mut observer = watch(
        |s| {
            let ke = TaylorGreen::kinetic(s);
            if s.steps == 0 {
                ke0 = ke;
            }
            kinetic.push((s.time, ke / ke0));
            for (k, t) in [1.0, 2.0].into_iter().enumerate() {
                if (s.time - t).abs() <= 1e-9 {
                    l2[k] = case.velocity_error(s);
                    if k == 1 {
                        l1 = case.speed_l1_error(s);
                    }
                }
            }
        },
        |_| {},
    );
    let (record, _) = run_case(
        || scene.build().expect("the Taylor–Green scene is valid"),
        &schedule(end_time, outputs, None),
        &mut observer,
    );
    drop(observer);
    let decay_rate = if record.completed() {
        fitted_decay_rate(&kinetic)
    } else {
        f64::NAN
    };
    TgRun {
        label,
        case,
        run: record,
        kinetic,
        decay_rate,
        exact_rate: 2.0 * case.decay_rate(),
        l2_t1: l2[0],
        l2_t2: l2[1],
        l1_t2: l1,
    }
}

/// The variant runs: the paper's scheme, the recommended scheme less each stabiliser, the other
/// approximations with the recommended stabilisers, and a jittered start.
fn variants(n: usize) -> Vec<(String, TaylorGreen)> {
    let base = TaylorGreen::new(n, 100.0);
    let rec = Stabilisation::recommended();
    let mut out = vec![
        ("recommended".to_string(), base),
        (
            "paper".into(),
            TaylorGreen {
                stabilisers: Stabilisation::paper(),
                ..base
            },
        ),
    ];
    for (name, s) in [
        (
            "recommended less hourglass",
            rec.with(|s| s.hourglass = None),
        ),
        ("recommended less shifting", rec.with(|s| s.shifting = None)),
        (
            "recommended less density diffusion",
            rec.with(|s| s.density_diffusion = None),
        ),
    ] {
        out.push((
            name.into(),
            TaylorGreen {
                stabilisers: s,
                ..base
            },
        ));
    }
    for a in [
        ApproxKind::MlsQuadratic,
        ApproxKind::CorrectedSph,
        ApproxKind::ClassicSph,
        ApproxKind::SymmetricSph,
    ] {
        out.push((
            format!("recommended, {}", a.name()),
            TaylorGreen {
                approximation: a,
                ..base
            },
        ));
    }
    out.push((
        "recommended, jitter 0.2 dx".into(),
        TaylorGreen {
            jitter: 0.2,
            ..base
        },
    ));
    out
}

pub struct TaylorGreenStudy;

impl Study for TaylorGreenStudy {
    const NAME: &'static str = "taylor_green";
    const ABOUT: &'static str =
        "Taylor–Green vortex on the periodic unit square: viscous decay against exact, each stabiliser's dissipation";
    const TITLE: &'static str =
        "Taylor–Green vortex: the viscous term and the stabilisers' dissipation";
    const SUMMARY: &'static str =
        "The Taylor–Green vortex on the unit periodic square (U = 1 m/s, \
        c₀ = 10 U, ρ₀ = 1 kg/m³) decays by viscosity alone, its kinetic energy as e^{−16π²t/Re}. \
        The study fits the decay rate of each run's kinetic energy and measures the L2 velocity \
        error against the exact field, at Re = 100 and Re = 1000 over three resolutions, and, at \
        the middle resolution, the paper's scheme, the recommended scheme less each stabiliser, \
        the other approximations and a jittered start: the excess decay of each is its numerical \
        dissipation.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        match level {
            Level::Quick => Config {
                resolutions: vec![16, 24, 32],
                end_time: 0.5,
                outputs: 10,
                variant_n: 24,
                variant_end: 0.25,
                peer_check: false,
            },
            Level::Default => Config {
                resolutions: vec![20, 40, 80],
                end_time: 2.0,
                outputs: 20,
                variant_n: 40,
                variant_end: 1.0,
                peer_check: true,
            },
            Level::Full => Config {
                resolutions: vec![40, 80, 160],
                end_time: 2.0,
                outputs: 20,
                variant_n: 100,
                variant_end: 2.0,
                peer_check: true,
            },
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let mut jobs: Vec<(usize, String, TaylorGreen, f64)> = Vec::new();
        for &n in &cfg.resolutions {
            jobs.push((
                0,
                format!("n = {n}"),
                TaylorGreen::new(n, 100.0),
                cfg.end_time,
            ));
            jobs.push((
                1,
                format!("n = {n}"),
                TaylorGreen::new(n, 1000.0),
                cfg.end_time,
            ));
        }
        for (label, case) in variants(cfg.variant_n) {
            jobs.push((2, label, case, cfg.variant_end));
        }
        let done: Vec<(usize, TgRun)> = jobs
            .into_par_iter()
            .map(|(group, label, case, end)| {
                let r = run(label, case, end, cfg.outputs);
                progress(&format!(
                    "Re = {} {}: {}",
                    case.reynolds,
                    r.label,
                    r.run.summary()
                ));
                (group, r)
            })
            .collect();
        let group = |g: usize| {
            done.iter()
                .filter(|d| d.0 == g)
                .map(|d| d.1.clone())
                .collect()
        };
        Runs {
            re100: group(0),
            re1000: group(1),
            variants: group(2),
        }
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let (order, _, _) = decay_order(&runs.re100);
        let finest = runs.re1000.last().expect("three resolutions");
        let completed = runs.re1000.iter().all(|r| r.run.completed());
        let mut gates = vec![
            Gate::at_least(
                "Re = 100: observed order of the decay-rate error over three resolutions",
                order,
                MIN_DECAY_ORDER,
            ),
            Gate::at_least(
                "Re = 1000: runs completed to the end (of three)",
                runs.re1000.iter().filter(|r| r.run.completed()).count() as f64,
                3.0,
            ),
            Gate::at_most(
                "Re = 1000, finest: excess decay over the viscous decay (rate − exact)/exact",
                if completed {
                    finest.rate_error()
                } else {
                    f64::NAN
                },
                1.0,
            ),
        ];
        if cfg.peer_check {
            let middle = &runs.re100[1];
            let peers = pysph_runs();
            let edac = peer(&peers, "edac", middle.case.n);
            gates.push(Gate::at_most(
                format!(
                    "Re = 100, n = {}: size of the decay-rate error within PySPH EDAC's at the same \
                     particle count (references/taylor_green/)",
                    middle.case.n
                ),
                middle.rate_error().abs(),
                edac.map_or(f64::NAN, |p| p.decay_rate_error),
            ));
        }
        gates
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        body(cfg, runs)
    }

    fn plots(_cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let series = |rs: &[TgRun], label: &str| {
            let (order, c, _) = decay_order(rs);
            Series {
                label: label.into(),
                points: rs
                    .iter()
                    .map(|r| (r.case.dx(), r.rate_error().abs()))
                    .collect(),
                fit: order.is_finite().then_some((order, c)),
            }
        };
        let l2 = |rs: &[TgRun]| Series {
            label: "Re = 100, L2 velocity error at t = 1 s".into(),
            points: rs.iter().map(|r| (r.case.dx(), r.l2_t1)).collect(),
            fit: None,
        };
        let exact_rate = runs.re100.first().map_or(f64::NAN, |r| r.exact_rate);
        let t_end = runs.re100.first().map_or(0.0, |r| r.run.end_time);
        let exact = Curve {
            label: "exact, e^(−16π²t/Re)".into(),
            points: (0..=40)
                .map(|k| {
                    let t = t_end * k as f64 / 40.0;
                    (t, (-exact_rate * t).exp())
                })
                .collect(),
            dots: false,
        };
        let curves = std::iter::once(exact)
            .chain(runs.re100.iter().chain(&runs.variants).map(|r| Curve {
                label: format!("Re = {}, {}", r.case.reynolds, r.label),
                points: r.kinetic.clone(),
                dots: false,
            }))
            .collect();
        vec![
            Plot::LogLog(LogLogPlot {
                stem: "decay_rate_error".into(),
                title: "Taylor–Green: |decay-rate error| against dx".into(),
                x_label: "dx (m)".into(),
                y_label: "|λ − λ_exact| / λ_exact, L2 error".into(),
                series: vec![
                    series(&runs.re100, "Re = 100"),
                    series(&runs.re1000, "Re = 1000"),
                    l2(&runs.re100),
                ],
            }),
            Plot::Xy(XyPlot {
                stem: "kinetic_energy".into(),
                title: "Taylor–Green: KE/KE₀ against t (Re = 100)".into(),
                x_label: "t (s)".into(),
                y_label: "KE/KE₀".into(),
                curves,
                log_y: true,
                equal_aspect: false,
            }),
        ]
    }
}

/// PySPH's run of `scheme` at `nx` particles per period, if it ran there.
fn peer<'a>(peers: &'a [PeerRun], scheme: &str, nx: usize) -> Option<&'a PeerRun> {
    peers.iter().find(|p| p.scheme == scheme && p.nx == nx)
}

/// galsph's Re = 100 runs beside PySPH's at the same particle counts.
fn peer_table(runs: &[TgRun]) -> String {
    let peers = pysph_runs();
    let mut t = Table::new([
        "n",
        "code and scheme",
        "steps",
        "decay-rate error",
        "L1 speed error, t = 2 s",
        "wall (s)",
    ]);
    for r in runs {
        t.row([
            r.case.n.to_string(),
            "galsph, recommended".to_string(),
            r.run.steps.to_string(),
            fmt_num(r.rate_error()),
            fmt_num(r.l1_t2),
            fmt_num(r.run.wall_seconds),
        ]);
        for scheme in ["edac", "tvf", "wcsph"] {
            if let Some(p) = peer(&peers, scheme, r.case.n) {
                t.row([
                    p.nx.to_string(),
                    format!("PySPH 1.0b2, {}", scheme.to_uppercase()),
                    p.steps.to_string(),
                    fmt_num(p.signed_decay_rate_error),
                    fmt_num(p.l1_velocity),
                    fmt_num(p.wall_seconds),
                ]);
            }
        }
    }
    t.to_markdown()
}

/// The observed order of |decay-rate error| over the runs (a least-squares fit; NaN unless
/// all three completed).
fn decay_order(runs: &[TgRun]) -> (f64, f64, f64) {
    if runs.len() < 3 || !runs.iter().all(|r| r.run.completed()) {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let dx: Vec<f64> = runs.iter().map(|r| r.case.dx()).collect();
    let e: Vec<f64> = runs.iter().map(|r| r.rate_error().abs()).collect();
    fit_order(&dx, &e)
}

fn table(runs: &[TgRun], with_l2: bool) -> String {
    let mut t = Table::new(
        [
            "run",
            "particles",
            "steps",
            "status",
            "decay rate (1/s)",
            "exact (1/s)",
            "rate error",
            "excess (1/s)",
        ]
        .into_iter()
        .chain(
            with_l2
                .then_some([
                    "L2 error t = 1 s",
                    "L2 error t = 2 s",
                    "L1 speed error t = 2 s",
                ])
                .into_iter()
                .flatten(),
        ),
    );
    for r in runs {
        let mut row = vec![
            r.label.clone(),
            r.run.particles.to_string(),
            r.run.steps.to_string(),
            r.run.status(),
            fmt_num(r.decay_rate),
            fmt_num(r.exact_rate),
            fmt_num(r.rate_error()),
            fmt_num(r.excess()),
        ];
        if with_l2 {
            row.extend([fmt_num(r.l2_t1), fmt_num(r.l2_t2), fmt_num(r.l1_t2)]);
        }
        t.row(row);
    }
    t.to_markdown()
}

fn body(cfg: &Config, runs: &Runs) -> String {
    let mut b = String::new();
    b += &format!(
        "## Setup\n\nThe unit square, periodic in x and y, filled on the lattice (i + ½)dx with \
         dx = 1/n; u = −U cos 2πx sin 2πy, v = U sin 2πx cos 2πy and the exact pressure \
         p = −¼ρU²(cos 4πx + cos 4πy) at t = 0 (`[[fluid.modes]]`, densities by eq. 16), U = 1 m/s, \
         ρ₀ = 1 kg/m³, c₀ = 10 m/s, μ = ρ₀U/Re. The default method (the recommended scheme, \
         linear MLS, cubic spline, h = 1.3 dx). The decay rate λ is the least-squares slope of \
         −ln(KE/KE₀) over the {} outputs to t = {} s (exact: 16π²/Re); the L2 velocity error is \
         √(Σ M|v − v_e|²/Σ M) over the exact amplitude, v_e taken half a step back (the \
         leap-frog's v^{{k−½}}).\n\n",
        cfg.outputs, cfg.end_time
    );
    let (order, _, r2) = decay_order(&runs.re100);
    b += &format!(
        "## Re = 100\n\n{}\nObserved order of the decay-rate error: {} (r² {}).\n\n",
        table(&runs.re100, true),
        fmt_num(order),
        fmt_num(r2)
    );
    b += &format!(
        "### PySPH side by side\n\nPySPH 1.0b2's own `taylor_green` example at the same \
         particle counts, measured with the same decay rate and PySPH's own L1 speed error \
         (`benchmarks/peers/pysph/run.sh`, data in `references/taylor_green/`). Its wall times \
         are one thread pinned to one core; galsph's here are its runs in this study, sharing \
         the cores with the study's other runs: the one-thread, same-core comparison is in \
         [`reports/performance/peers.md`](../performance/peers.md).\n\n{}\n",
        peer_table(&runs.re100)
    );
    let (order, _, _) = decay_order(&runs.re1000);
    b += &format!(
        "## Re = 1000\n\n{}\nObserved order of the decay-rate error: {}. At Re = 1000 the \
         viscous decay is ten times slower, so the same numerical dissipation is ten times its \
         share.\n\n",
        table(&runs.re1000, false),
        fmt_num(order)
    );
    b += &format!(
        "## Variants (Re = 100, n = {}, to t = {} s)\n\n{}\n",
        cfg.variant_n,
        cfg.variant_end,
        table(&runs.variants, true)
    );
    let rate = |l: &str| {
        runs.variants
            .iter()
            .find(|r| r.label == l)
            .map_or(f64::NAN, |r| r.decay_rate)
    };
    let rec = rate("recommended");
    b += "\nEach stabiliser's own dissipation, the recommended scheme's decay rate less that of \
          the scheme without it (1/s; negative: the stabiliser slows the decay):\n\n";
    let mut t = Table::new([
        "stabiliser",
        "its share of the decay rate (1/s)",
        "of the exact rate",
    ]);
    for (name, l) in [
        ("hourglass control", "recommended less hourglass"),
        ("particle shifting", "recommended less shifting"),
        ("density diffusion", "recommended less density diffusion"),
    ] {
        let share = rec - rate(l);
        t.row([
            name.to_string(),
            fmt_num(share),
            fmt_num(share / runs.variants[0].exact_rate),
        ]);
    }
    b += &t.to_markdown();
    b += "\n";
    b
}
