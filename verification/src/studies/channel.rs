//! `galsph report channel`: the viscous term next to walls against exact solutions, plane
//! Poiseuille and Couette flow in a channel periodic in x ([`crate::cases::channel`]), both
//! started from rest: the start-up against its series solution at νt/H² = 0.1 and the steady
//! profile once the slowest mode has decayed to 1e-4, over three resolutions, for dummy and
//! particle walls.

use crate::cases::channel::{Channel, ChannelCase, HEIGHT, NU};
use crate::report::{
    fit_order, fmt_num, Curve, Gate, Level, LogLogPlot, Plot, Series, Table, XyPlot,
};
use crate::runner::{run_case, schedule, watch, RunRecord};
use crate::studies::{Progress, Study};
use galsph::walls::WallTreatment;
use rayon::prelude::*;
use serde::Serialize;

/// The steady profile's L2 error at the middle resolution, relative to U_max.
pub const STEADY_LIMIT: f64 = 0.01;
/// The least observed order of the steady error for linear MLS with dummy walls.
pub const MIN_ORDER: f64 = 1.5;
/// νt/H² of the start-up measurement.
pub const STARTUP: f64 = 0.1;

#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// Particles across the channel.
    pub resolutions: Vec<usize>,
}

/// One run and its errors.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelRun {
    pub case: ChannelCase,
    pub run: RunRecord,
    /// L2 error of u against the series solution at νt/H² = 0.1 and at the end, over U_max.
    pub startup_error: f64,
    pub steady_error: f64,
    /// (y, u) of the fluid particles at the end.
    pub profile: Vec<(f64, f64)>,
}

/// Runs `case` to its settling time.
pub fn run(case: ChannelCase) -> ChannelRun {
    let end = case.settling_time();
    let t_startup = STARTUP * HEIGHT * HEIGHT / NU;
    let scene = case.scene(end);
    let mut startup = f64::NAN;
    let mut observer = watch(
        |s| {
            if (s.time - t_startup).abs() <= 1e-9 * end {
                startup = case.profile_error(s);
            }
        },
        |_| {},
    );
    // outputs every t_startup: the start-up time is one of them
    let outputs = (end / t_startup).round() as usize;
    let sched = schedule(outputs as f64 * t_startup, outputs, None);
    let (record, sim) = run_case(
        || scene.build().expect("the channel scene is valid"),
        &sched,
        &mut observer,
    );
    drop(observer);
    let steady = if record.completed() {
        case.profile_error(&sim)
    } else {
        f64::NAN
    };
    let profile = (0..sim.n_fluid)
        .map(|i| (sim.pos[i].y, sim.vel[i].x))
        .collect();
    ChannelRun {
        case,
        run: record,
        startup_error: startup,
        steady_error: steady,
        profile,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<ChannelRun>,
}

impl Runs {
    /// The runs of one flow and wall treatment, coarse to fine.
    pub fn of(&self, flow: Channel, walls: WallTreatment) -> Vec<&ChannelRun> {
        self.runs
            .iter()
            .filter(|r| r.case.flow == flow && r.case.walls == walls)
            .collect()
    }
}

/// The observed order of the steady error over `runs` (NaN unless all completed).
fn order(runs: &[&ChannelRun]) -> (f64, f64) {
    order_of(runs, |r| r.steady_error)
}

/// The observed order (and the fit's intercept) of the error `error` over `runs`, a
/// least-squares fit over the three resolutions (NaN unless all completed).
fn order_of(runs: &[&ChannelRun], error: impl Fn(&ChannelRun) -> f64) -> (f64, f64) {
    if runs.len() < 3 || !runs.iter().all(|r| r.run.completed()) {
        return (f64::NAN, f64::NAN);
    }
    let dx: Vec<f64> = runs.iter().map(|r| r.case.dx()).collect();
    let e: Vec<f64> = runs.iter().map(|r| error(r)).collect();
    let (p, c, _) = fit_order(&dx, &e);
    (p, c)
}

const FLOWS: [(Channel, &str); 2] = [
    (Channel::Poiseuille, "Poiseuille"),
    (Channel::Couette, "Couette"),
];
const WALLS: [(WallTreatment, &str); 2] = [
    (WallTreatment::Dummy, "dummy walls"),
    (WallTreatment::Particle, "particle walls"),
];

pub struct ChannelStudy;

impl Study for ChannelStudy {
    const NAME: &'static str = "channel";
    const ABOUT: &'static str =
        "Poiseuille and Couette flow in a periodic channel: the viscous term at walls against exact";
    const TITLE: &'static str =
        "Channel flows: Poiseuille and Couette against their exact solutions";
    const SUMMARY: &'static str = "Plane Poiseuille (body force) and Couette (sliding top wall) \
        flow between no-slip walls at y = 0 and y = H = 1 m, periodic in x, Re = 10, started from \
        rest: the x velocity against the series solution of the start-up at νt/H² = 0.1 and \
        against the steady profile once the slowest mode has decayed to 1e-4, at three \
        resolutions, with dummy and with particle walls (the recommended scheme, linear MLS).";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        Config {
            resolutions: match level {
                Level::Quick => vec![8, 12, 16],
                Level::Default => vec![10, 20, 40],
                Level::Full => vec![20, 40, 80],
            },
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let mut cases = Vec::new();
        for (flow, _) in FLOWS {
            for (walls, _) in WALLS {
                for &n in &cfg.resolutions {
                    cases.push(ChannelCase {
                        walls,
                        ..ChannelCase::new(flow, n)
                    });
                }
            }
        }
        let runs = cases
            .into_par_iter()
            .map(|case| {
                let r = run(case);
                progress(&format!(
                    "{:?}, {:?} walls, n = {}: {}",
                    case.flow,
                    case.walls,
                    case.n,
                    r.run.summary()
                ));
                r
            })
            .collect();
        Runs { runs }
    }

    fn gates(_cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let mut g = Vec::new();
        for (flow, name) in FLOWS {
            let rs = runs.of(flow, WallTreatment::Dummy);
            g.push(Gate::at_most(
                format!("{name}, dummy walls: steady L2 error / U_max at the middle resolution"),
                rs[1].steady_error,
                STEADY_LIMIT,
            ));
            g.push(Gate::at_least(
                format!("{name}, dummy walls: observed order of the steady error"),
                order(&rs).0,
                MIN_ORDER,
            ));
        }
        g
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        let mut b = format!(
            "## Setup\n\nH = {HEIGHT} m, a period of {} dx along x, ρ₀ = 1 kg/m³, ν = {NU} m²/s, \
             c₀ = 10 m/s; Poiseuille: g = 8νU/H² along x (U = 1 m/s at the centre line); \
             Couette: the top wall slides at U (`wall.velocity`). No-slip walls, fluid on the \
             lattice (i + ½)dx, dx = H/n for n = {:?}; the recommended scheme, linear MLS, cubic \
             spline, h = 1.3 dx. The error is √(mean over the particles of (u − u_exact)²)/U, \
             u_exact the series solution half a step back (v is v^{{k−½}}).\n\n",
            crate::cases::channel::PERIOD_DX,
            cfg.resolutions
        );
        let mut t = Table::new([
            "flow",
            "walls",
            "n",
            "particles",
            "steps",
            "status",
            "start-up error (νt/H² = 0.1)",
            "steady error",
        ]);
        for r in &runs.runs {
            t.row([
                format!("{:?}", r.case.flow),
                format!("{:?}", r.case.walls),
                r.case.n.to_string(),
                r.run.particles.to_string(),
                r.run.steps.to_string(),
                r.run.status(),
                fmt_num(r.startup_error),
                fmt_num(r.steady_error),
            ]);
        }
        b += &t.to_markdown();
        b += "\nObserved orders (least-squares fits over the three resolutions):\n\n";
        let mut t = Table::new(["flow", "walls", "steady error", "start-up error"]);
        for (flow, name) in FLOWS {
            for (walls, wname) in WALLS {
                let rs = runs.of(flow, walls);
                t.row([
                    name.to_string(),
                    wname.to_string(),
                    fmt_num(order(&rs).0),
                    fmt_num(order_of(&rs, |r| r.startup_error).0),
                ]);
            }
        }
        b += &t.to_markdown();
        b
    }

    fn plots(_cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let mut series = Vec::new();
        for (flow, name) in FLOWS {
            for (walls, wname) in WALLS {
                let rs = runs.of(flow, walls);
                let (p, c) = order(&rs);
                series.push(Series {
                    label: format!("{name}, {wname}"),
                    points: rs.iter().map(|r| (r.case.dx(), r.steady_error)).collect(),
                    fit: p.is_finite().then_some((p, c)),
                });
            }
        }
        let mut plots = vec![Plot::LogLog(LogLogPlot {
            stem: "steady_error".into(),
            title: "channel flows: steady L2 error against dx".into(),
            x_label: "dx (m)".into(),
            y_label: "L2 error / U".into(),
            series,
        })];
        for (flow, name) in FLOWS {
            let mut curves = Vec::new();
            if let Some(r) = runs.of(flow, WallTreatment::Dummy).last() {
                let exact: Vec<(f64, f64)> = (0..=100)
                    .map(|k| {
                        let y = HEIGHT * k as f64 / 100.0;
                        (r.case.steady(y), y)
                    })
                    .collect();
                curves.push(Curve {
                    label: "exact".into(),
                    points: exact,
                    dots: false,
                });
            }
            for (walls, wname) in WALLS {
                if let Some(r) = runs.of(flow, walls).last() {
                    curves.push(Curve {
                        label: format!("{wname}, n = {}", r.case.n),
                        points: r.profile.iter().map(|&(y, u)| (u, y)).collect(),
                        dots: true,
                    });
                }
            }
            plots.push(Plot::Xy(XyPlot {
                stem: format!("{}_profile", name.to_lowercase()),
                title: format!("{name} flow: steady u(y), finest resolution"),
                x_label: "u (m/s)".into(),
                y_label: "y (m)".into(),
                curves,
                log_y: false,
                equal_aspect: false,
            }));
        }
        plots
    }
}
