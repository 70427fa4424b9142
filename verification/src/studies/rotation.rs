//! `galsph report rotation`: flows in rigid rotation, steady with exact solutions
//! ([`crate::cases::rotation`]): a free drop held by tension alone and a tank against a
//! free-slip circular wall, over three turns at three resolutions with the recommended scheme,
//! then at the middle resolution with the paper's scheme and with each stabiliser switched off
//! in turn, and the tank with its wall's velocities carried shear-free along the circle
//! (`method.wall_mirror = "curved"`, with and without the centripetal wall pressure). Every run keeps the energy budget, so that each stabiliser's and the wall's share
//! of the kinetic energy's change is measured, not guessed. None of these flows tuned a
//! default (the tuning study's rotating tank runs one turn from p = 0, not this start), so
//! every gate here is a held-out check.

use crate::cases::rotation::{period, pressure_error, worst_drifts, Flow, RotationCase, State};
use crate::cases::{Discretisation, Stabilisation};
use crate::report::{fmt_num, worst, Curve, Gate, Level, Plot, Table, XyPlot};
use crate::runner::{run_case, schedule, CollapseJudge, Hooks, RunRecord};
use crate::studies::{Progress, Study};
use galsph::walls::{WallMirror, WallPressure};
use rayon::prelude::*;
use serde::Serialize;

/// |ΔL|/L per turn (issue #47's gate).
pub const L_PER_TURN_LIMIT: f64 = 1e-3;
/// The drop's radius within this many dx of its start.
pub const RADIUS_LIMIT_DX: f64 = 0.5;
/// The tank's pressure L2 error over ρ₀ω²R²/2.
pub const PRESSURE_LIMIT: f64 = 0.02;
/// Outputs per turn.
const OUTPUTS_PER_TURN: usize = 16;

#[derive(Clone, Debug, Serialize)]
pub struct Config {
    /// R/dx of the recommended scheme's runs.
    pub resolutions: Vec<f64>,
    /// R/dx of the stabiliser variants.
    pub variant_resolution: f64,
    pub turns: f64,
}

/// A variant of the recommended scheme.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Variant {
    pub label: &'static str,
    pub stabilisers: Stabilisation,
    /// The wall's mirror and pressure (the tank only).
    pub wall_mirror: WallMirror,
    pub wall_pressure: WallPressure,
}

/// The recommended scheme, the paper's, and the recommended scheme with each stabiliser off.
pub fn variants() -> Vec<Variant> {
    let [paper, _, _, no_hourglass, no_shifting, no_diffusion, _] = Stabilisation::comparisons();
    let v = |label, stabilisers| Variant {
        label,
        stabilisers,
        wall_mirror: WallMirror::Plain,
        wall_pressure: WallPressure::Hydrostatic,
    };
    let rec = Stabilisation::recommended();
    vec![
        v("recommended", rec),
        v("paper's scheme", paper),
        v("no hourglass control", no_hourglass),
        v("no shifting", no_shifting),
        v("no density diffusion", no_diffusion),
        v(
            "adjoint hourglass form",
            Stabilisation::recommended().adjoint_hourglass(),
        ),
        Variant {
            wall_mirror: WallMirror::Curved,
            ..v(CURVED_MIRROR, rec)
        },
        Variant {
            wall_mirror: WallMirror::Curved,
            wall_pressure: WallPressure::Centripetal,
            ..v(CURVED_MIRROR_CENTRIPETAL, rec)
        },
    ]
}

/// The wall variants' labels (the tank's only: the drop has no wall).
const CURVED_MIRROR: &str = "curved wall mirror";
const CURVED_MIRROR_CENTRIPETAL: &str = "curved mirror, centripetal wall pressure";

/// Whether variant `label` runs for `flow`.
fn runs_for(label: &str, flow: Flow) -> bool {
    flow == Flow::Tank || (label != CURVED_MIRROR && label != CURVED_MIRROR_CENTRIPETAL)
}

/// Where the kinetic and elastic energy went (J/m, over K₀ in the tables): each term's
/// work as the budget counts it.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct Budget {
    pub kinetic_change: f64,
    pub elastic_change: f64,
    /// The work the wall did on the fluid.
    pub wall_work: f64,
    /// Energy each stabiliser took out (negative: put in).
    pub hourglass: f64,
    pub shifting: f64,
    pub density_diffusion: f64,
    /// What is left: ΔE − wall work + the stabilisers' share, the time integration's.
    pub time_integration: f64,
}

/// One run and what it measured.
#[derive(Clone, Debug, Serialize)]
pub struct RotationRun {
    pub case: RotationCase,
    pub variant: &'static str,
    pub run: RunRecord,
    /// The state at every output.
    pub history: Vec<State>,
    /// The worst |L(t) − L(0)|/L(0) per turn elapsed (a turn at least).
    pub l_per_turn: f64,
    /// The worst |R(t) − R(0)|/dx of the second-moment radius.
    pub radius_dx: f64,
    /// The pressure's L2 error at the end over ρ₀ω²R²/2.
    pub pressure_error: f64,
    /// K(end)/K(0) − 1.
    pub kinetic_change: f64,
    pub budget: Budget,
}

/// Runs `case` with variant label `variant` for `turns` turns.
pub fn run(case: RotationCase, variant: &'static str, turns: f64) -> RotationRun {
    let end = turns * period();
    let outputs = (turns * OUTPUTS_PER_TURN as f64).round() as usize;
    let scene = case.scene_with_outputs(end, end / outputs as f64);
    let mut history: Vec<State> = Vec::new();
    let mut collapse = CollapseJudge::default();
    let mut observer = Hooks {
        output: |s: &galsph::simulation::Simulation| {
            let mut state = State::of(s);
            state.pressure_error = pressure_error(&case, s);
            history.push(state);
            Ok(())
        },
        step: |s: &galsph::simulation::Simulation, _| {
            if s.counts.penetrations > 0 {
                return Err(format!(
                    "a fluid particle behind the wall at step {} (t = {:.4e} s)",
                    s.steps, s.time
                ));
            }
            collapse.judge(s)
        },
    };
    let mut start_energy = (f64::NAN, f64::NAN);
    let (record, sim) = run_case(
        || {
            let mut sim = scene.build().expect("the rotation scene is valid");
            crate::cases::Case::initial_state(&case, &mut sim)
                .expect("the exact pressure has a density");
            let d = sim.diagnostics();
            start_energy = (d.kinetic, d.elastic);
            sim
        },
        &schedule(end, outputs, None),
        &mut observer,
    );
    let (l_per_turn, radius_dx) = worst_drifts(&history, case.dx());
    let d = sim.diagnostics();
    let dissipation = d.dissipation.unwrap_or_default();
    let kinetic_change = d.kinetic - start_energy.0;
    let elastic_change = d.elastic - start_energy.1;
    let wall_work = d.wall_work.unwrap_or(0.0);
    let budget = Budget {
        kinetic_change,
        elastic_change,
        wall_work,
        hourglass: dissipation.hourglass,
        shifting: dissipation.shifting,
        density_diffusion: dissipation.density_diffusion,
        time_integration: kinetic_change + elastic_change - wall_work + dissipation.total(),
    };
    let completed = record.completed();
    let or_nan = |x: f64| if completed { x } else { f64::NAN };
    RotationRun {
        case,
        variant,
        l_per_turn: or_nan(l_per_turn),
        radius_dx: or_nan(radius_dx),
        pressure_error: or_nan(pressure_error(&case, &sim)),
        kinetic_change: or_nan(kinetic_change / start_energy.0),
        budget,
        run: record,
        history,
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Runs {
    pub runs: Vec<RotationRun>,
}

impl Runs {
    /// The recommended scheme's runs of `flow`, coarse to fine.
    pub fn refinement(&self, flow: Flow, cfg: &Config) -> Vec<&RotationRun> {
        cfg.resolutions
            .iter()
            .filter_map(|&n| {
                self.runs
                    .iter()
                    .find(|r| r.case.flow == flow && r.case.n == n && r.variant == "recommended")
            })
            .collect()
    }

    /// Every variant's run of `flow` at the variant resolution.
    pub fn variants(&self, flow: Flow, cfg: &Config) -> Vec<&RotationRun> {
        variants()
            .iter()
            .filter_map(|v| {
                self.runs.iter().find(|r| {
                    r.case.flow == flow
                        && r.case.n == cfg.variant_resolution
                        && r.variant == v.label
                })
            })
            .collect()
    }
}

const FLOWS: [Flow; 2] = [Flow::Drop, Flow::Tank];

pub struct Rotation;

impl Study for Rotation {
    const NAME: &'static str = "rotation";
    const ABOUT: &'static str =
        "a free drop and a tank in rigid rotation over three turns: angular momentum, radius, pressure, each stabiliser's share";
    const TITLE: &'static str = "Flows in rigid rotation: a free drop and a tank";
    const SUMMARY: &'static str = "Two steady flows in rigid rotation, v = ω ẑ × x with \
        R = 1 m, ω = 1 rad/s, c₀ = 10 ωR, inviscid, no gravity, started from their exact \
        pressure: a free drop held together by tension alone (p = ρ₀ω²(r² − R²)/2 ≤ 0), and \
        a tank full to a free-slip circular wall (p = ρ₀ω²r²/2 + const). An exact scheme keeps \
        the angular momentum L, the kinetic energy, the drop's radius and the pressure; each \
        run measures how far each moves over three turns, with the energy budget saying where \
        the kinetic energy went. The recommended scheme at three resolutions, then the paper's \
        scheme and the recommended one with each stabiliser off in turn, and the tank with the \
        curved wall mirror (method.wall_mirror = \"curved\"). None of these flows tuned a \
        default: every gate is held out.";
    type Config = Config;
    type Runs = Runs;

    fn config(level: Level) -> Config {
        let (resolutions, variant_resolution, turns) = match level {
            Level::Quick => (vec![6.0, 8.0, 10.0], 8.0, 1.0),
            Level::Default => (vec![10.0, 14.0, 20.0], 14.0, 3.0),
            Level::Full => (vec![10.0, 20.0, 40.0], 20.0, 3.0),
        };
        Config {
            resolutions,
            variant_resolution,
            turns,
        }
    }

    fn run_all(cfg: &Config, progress: Progress) -> Runs {
        let d = Discretisation::scene_defaults();
        let mut jobs: Vec<(RotationCase, &'static str)> = Vec::new();
        for flow in FLOWS {
            for &n in &cfg.resolutions {
                jobs.push((
                    RotationCase {
                        energy_budget: true,
                        ..RotationCase::study(flow, n, &d)
                    },
                    "recommended",
                ));
            }
            for v in variants().into_iter().skip(1) {
                if !runs_for(v.label, flow) {
                    continue;
                }
                jobs.push((
                    RotationCase {
                        stabilisers: v.stabilisers,
                        energy_budget: true,
                        wall_mirror: v.wall_mirror,
                        wall_pressure: v.wall_pressure,
                        ..RotationCase::study(flow, cfg.variant_resolution, &d)
                    },
                    v.label,
                ));
            }
        }
        // the recommended scheme's run at the variant resolution is one of the refinement's
        let runs = jobs
            .into_par_iter()
            .map(|(case, label)| {
                let r = run(case, label, cfg.turns);
                progress(&format!(
                    "{}, {label}, R/dx = {}: {}",
                    case.flow.name(),
                    case.n,
                    r.run.summary()
                ));
                r
            })
            .collect();
        Runs { runs }
    }

    fn gates(cfg: &Config, runs: &Runs) -> Vec<Gate> {
        let mut g = Vec::new();
        for flow in FLOWS {
            let rs = runs.refinement(flow, cfg);
            let name = flow.name();
            let all_complete =
                rs.len() == cfg.resolutions.len() && rs.iter().all(|r| r.run.completed());
            g.push(Gate::at_least(
                format!(
                    "{name}: {} turns complete at every resolution (1 = yes)",
                    cfg.turns
                ),
                f64::from(u8::from(all_complete)),
                1.0,
            ));
            g.push(Gate::at_most(
                format!("{name}: worst |L(t) − L(0)| / L(0) per turn, every resolution"),
                worst(rs.iter().map(|r| r.l_per_turn)),
                L_PER_TURN_LIMIT,
            ));
            match flow {
                Flow::Drop => g.push(Gate::at_most(
                    format!("{name}: worst |R(t) − R(0)| / dx of the second-moment radius, every resolution"),
                    worst(rs.iter().map(|r| r.radius_dx)),
                    RADIUS_LIMIT_DX,
                )),
                Flow::Tank => g.push(Gate::at_most(
                    format!("{name}: pressure L2 error / (ρ₀ω²R²/2) at the end, every resolution"),
                    worst(rs.iter().map(|r| r.pressure_error)),
                    PRESSURE_LIMIT,
                )),
            }
        }
        g
    }

    fn body(cfg: &Config, runs: &Runs) -> String {
        let mut b = format!(
            "## Setup\n\nR = 1 m, ω = 1 rad/s (a turn is {} s), c₀ = 10 m/s, ρ₀ = 1000 kg/m³, \
             μ = 0, g = 0; linear MLS W_V, cubic spline, h = 1.3 dx, dummy walls, lumped mass, \
             CFL 0.2; {} turns, {OUTPUTS_PER_TURN} outputs a turn. The fluid starts on the \
             square lattice inside r < R (the tank's inside r < R − dx/2), with v = ω ẑ × x \
             and the density of the exact pressure (mass ρ dx²). L is taken about the centre \
             of mass; R(t) = √(2⟨|x − x̄|²⟩) is the radius of the uniform disc with the \
             particles' second moment; the pressure error is the L2 norm over the particles \
             (the tank's with the mean of each removed). The budget's terms are over K₀ = \
             ½ Σ m |v|² at t = 0: the wall's work on the fluid, the energy each stabiliser took \
             out, and what is left, the time integration's.\n\n",
            fmt_num(period()),
            cfg.turns
        );
        for flow in FLOWS {
            b += &format!(
                "## {}\n\n### The recommended scheme under refinement\n\n",
                capitalise(flow.name())
            );
            b += &table(&runs.refinement(flow, cfg), flow);
            b += &format!(
                "\n### Each stabiliser off, and (the tank) the curved wall mirror, at R/dx = {}\n\n",
                cfg.variant_resolution
            );
            b += &table(&runs.variants(flow, cfg), flow);
            b += "\n";
        }
        b
    }

    fn plots(cfg: &Config, runs: &Runs) -> Vec<Plot> {
        let mut plots = Vec::new();
        for flow in FLOWS {
            let stem = match flow {
                Flow::Drop => "drop",
                Flow::Tank => "tank",
            };
            let curves = |f: &dyn Fn(&State, &State) -> f64| -> Vec<Curve> {
                runs.variants(flow, cfg)
                    .iter()
                    .map(|r| {
                        let s0 = r.history.first().copied().unwrap_or_default();
                        Curve {
                            label: r.variant.to_string(),
                            points: r
                                .history
                                .iter()
                                .map(|s| (s.time / period(), f(s, &s0)))
                                .collect(),
                            dots: false,
                        }
                    })
                    .collect()
            };
            let n = cfg.variant_resolution;
            let xy = |name: &str, title: &str, y_label: &str, curves| {
                Plot::Xy(XyPlot {
                    stem: format!("{stem}_{name}"),
                    title: format!("{}: {title}, R/dx = {n}", flow.name()),
                    x_label: "turns".into(),
                    y_label: y_label.into(),
                    curves,
                    log_y: false,
                    equal_aspect: false,
                })
            };
            plots.push(xy(
                "angular_momentum",
                "L(t)/L(0) − 1",
                "L/L0 - 1",
                curves(&|s, s0| s.angular_momentum / s0.angular_momentum - 1.0),
            ));
            plots.push(xy(
                "kinetic_energy",
                "K(t)/K(0) − 1",
                "K/K0 - 1",
                curves(&|s, s0| s.kinetic / s0.kinetic - 1.0),
            ));
            let dx = crate::cases::rotation::RADIUS / n;
            plots.push(match flow {
                Flow::Drop => xy(
                    "radius",
                    "(R(t) − R(0)) / dx",
                    "(R - R0) / dx",
                    curves(&|s, s0| (s.radius - s0.radius) / dx),
                ),
                Flow::Tank => xy(
                    "pressure",
                    "pressure L2 error / (ρ₀ω²R²/2)",
                    "pressure error",
                    curves(&|s, _| s.pressure_error),
                ),
            });
        }
        plots
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().collect::<String>() + c.as_str())
        .unwrap_or_default()
}

/// The table of `rs`: status, the measures, the budget over K₀.
fn table(rs: &[&RotationRun], flow: Flow) -> String {
    let shape = match flow {
        Flow::Drop => "max |R − R₀| / dx",
        Flow::Tank => "pressure L2 error",
    };
    let mut t = Table::new([
        "variant",
        "R/dx",
        "particles",
        "steps",
        "status",
        "max |ΔL|/L per turn",
        shape,
        "ΔK / K₀",
        "wall work / K₀",
        "hourglass",
        "shift",
        "δ-SPH",
        "time integration",
    ]);
    for r in rs {
        let k0 = r.history.first().map_or(f64::NAN, |s| s.kinetic);
        // a run that stopped has no budget to read: its terms end where it blew up
        let share = |x: f64| {
            if r.run.completed() {
                fmt_num(x / k0)
            } else {
                "—".into()
            }
        };
        t.row([
            r.variant.to_string(),
            fmt_num(r.case.n),
            r.run.particles.to_string(),
            r.run.steps.to_string(),
            r.run.status(),
            fmt_num(r.l_per_turn),
            fmt_num(match flow {
                Flow::Drop => r.radius_dx,
                Flow::Tank => r.pressure_error,
            }),
            fmt_num(r.kinetic_change),
            share(r.budget.wall_work),
            share(r.budget.hourglass),
            share(r.budget.shifting),
            share(r.budget.density_diffusion),
            share(r.budget.time_integration),
        ]);
    }
    t.to_markdown()
}
