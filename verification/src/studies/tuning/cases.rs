//! The declared tuning cases of the defaults (`docs/defaults.md`): the studies' cases at
//! resolutions that no study runs, and two scenes of the project's own that no study runs,
//! with what each measures.

use crate::cases::{CaseKind, Discretisation, Setting, Stabilisation};
use crate::compare::plan::Line;
use crate::runner::{run_case, CollapseJudge, Hooks};
use crate::studies::hydrostatic::kinetic_quarter_ratio;
use crate::trial::{run_trial, Knobs};
use galsph::approx::ApproxKind;
use galsph::run::Schedule;
use galsph::scene::Scene;
use galsph::simulation::Simulation;
use serde::Serialize;
use std::f64::consts::PI;

/// A tuning case.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TuningCase {
    /// `scenes/wall_impact.toml`: a block thrown against a wall, splash and jet tips.
    WallImpact,
    /// `scenes/rotating_tank.toml` for one turn: rigid rotation in a circular tank.
    RotatingTank,
    /// The still column at H/dx = 16 (the study runs 20, 40, 80) to 10 s.
    Column,
    /// The dam break at a/dx = 16 (the study runs 10, 20, 40).
    DamBreak,
    /// The elliptical drop at dx = 0.08 m (the study runs 0.1, 0.05, 0.025 m).
    EllipticalDrop,
    /// The drop impact at D/dx = 16 (the study runs 12.5, 25, 50).
    DropImpact,
    /// The mould filling at w/dx = 10 (the study runs 8, 14, 28): a jet through a gate into a
    /// cavity, the kind of flow where rows fall back.
    MouldFilling,
    /// The column at H/dx = 32 to 10 s: the Courant number's second resolution.
    ColumnFine,
    /// The dam break at a/dx = 32: the Courant number's second resolution.
    DamBreakFine,
    /// The elliptical drop at dx = 0.04 m: the Courant number's second resolution.
    EllipticalDropFine,
}

impl TuningCase {
    pub const ALL: [TuningCase; 7] = [
        TuningCase::WallImpact,
        TuningCase::RotatingTank,
        TuningCase::Column,
        TuningCase::DamBreak,
        TuningCase::EllipticalDrop,
        TuningCase::DropImpact,
        TuningCase::MouldFilling,
    ];

    /// The finer resolutions of the cases with a figure that the Courant number's rule also
    /// judges (a time step's error, unlike a spatial one, need not fall with the resolution's).
    pub const FINE: [TuningCase; 3] = [
        TuningCase::ColumnFine,
        TuningCase::DamBreakFine,
        TuningCase::EllipticalDropFine,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TuningCase::WallImpact => "wall impact (scenes/wall_impact.toml)",
            TuningCase::RotatingTank => "rotating tank, one turn (scenes/rotating_tank.toml)",
            TuningCase::Column => "column, H/dx = 16, to 10 s",
            TuningCase::DamBreak => "dam break, a/dx = 16",
            TuningCase::EllipticalDrop => "elliptical drop, dx = 0.08 m",
            TuningCase::DropImpact => "drop impact, D/dx = 16",
            TuningCase::MouldFilling => "mould filling, w/dx = 10",
            TuningCase::ColumnFine => "column, H/dx = 32, to 10 s",
            TuningCase::DamBreakFine => "dam break, a/dx = 32",
            TuningCase::EllipticalDropFine => "elliptical drop, dx = 0.04 m",
        }
    }

    /// What the case's figure is (the number its runs are compared by).
    pub fn figure(self) -> &'static str {
        match self {
            TuningCase::WallImpact => "Shepard fallback rows per row",
            TuningCase::DropImpact | TuningCase::MouldFilling => {
                "none (self-converging): runs through, and its fallback rows"
            }
            TuningCase::RotatingTank => "angular velocity lost, 1 − ω(T)/ω₀",
            TuningCase::Column | TuningCase::ColumnFine => {
                "KE growth, mean over [7.5, 10] s / mean over [5, 7.5] s, time-weighted over \
                 every step"
            }
            TuningCase::DamBreak | TuningCase::DamBreakFine => {
                "front RMS deviation from Martin & Moyce"
            }
            TuningCase::EllipticalDrop | TuningCase::EllipticalDropFine => {
                "relative error of b (second moments)"
            }
        }
    }
}

/// The shipped defaults with at most one of them changed: what a tuning run runs with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Setup {
    pub stabilisation: Stabilisation,
    pub condition_limit: f64,
    /// The Courant number (`run.cfl`).
    pub cfl: f64,
}

/// How a tuning run ended.
#[derive(Clone, Debug, Serialize)]
pub struct Outcome {
    /// None when the run reached its end; otherwise why it stopped.
    pub failure: Option<String>,
    /// The case's figure ([`TuningCase::figure`]; NaN unless completed).
    pub figure: f64,
    pub steps: u64,
    pub fallback_rows: u64,
}

impl Outcome {
    pub fn completed(&self) -> bool {
        self.failure.is_none()
    }
}

/// Linear MLS W_V, cubic spline, dummy walls: `galsph compare`'s default line.
fn recommended_discretisation() -> Discretisation {
    Line::default_for(ApproxKind::MlsLinear).base
}

/// Runs `case` with `setup`.
pub fn run(case: TuningCase, setup: &Setup) -> Outcome {
    let knobs = Knobs {
        stabilisers: Some(setup.stabilisation),
        condition_limit: Some(setup.condition_limit),
        cfl: Some(setup.cfl),
        ..Knobs::default()
    };
    let trial = |kind: CaseKind, resolution: f64, end_time: f64| {
        let setting = Setting {
            case: kind,
            resolution,
            end_time,
        };
        let t = run_trial(&setting, &recommended_discretisation(), &knobs);
        Outcome {
            figure: if t.completed() { t.error } else { f64::NAN },
            failure: t.failure,
            steps: t.steps,
            fallback_rows: t.fallback_rows,
        }
    };
    match case {
        TuningCase::DamBreak | TuningCase::DamBreakFine => trial(
            CaseKind::DamBreak,
            if case == TuningCase::DamBreak {
                16.0
            } else {
                32.0
            },
            crate::cases::dam_break::end_time(crate::cases::dam_break::HEIGHT_T_MAX),
        ),
        TuningCase::EllipticalDrop | TuningCase::EllipticalDropFine => trial(
            CaseKind::EllipticalDrop,
            if case == TuningCase::EllipticalDrop {
                0.08
            } else {
                0.04
            },
            crate::cases::elliptical_drop::END_TIME,
        ),
        TuningCase::DropImpact => Outcome {
            figure: f64::NAN,
            ..trial(
                CaseKind::DropImpact,
                16.0,
                crate::cases::drop_impact::END_TIME,
            )
        },
        TuningCase::MouldFilling => Outcome {
            figure: f64::NAN,
            ..trial(
                CaseKind::MouldFilling,
                10.0,
                crate::cases::mould_filling::END_TIME,
            )
        },
        TuningCase::Column | TuningCase::ColumnFine => {
            let setting = Setting {
                case: CaseKind::HydrostaticColumn,
                resolution: if case == TuningCase::Column {
                    16.0
                } else {
                    32.0
                },
                end_time: 10.0,
            };
            let scene = crate::trial::scene(&setting, &recommended_discretisation(), &knobs);
            run_scene(scene, 10.0, 0.05, Figure::KineticGrowth)
        }
        TuningCase::WallImpact => {
            let scene = own_scene(include_str!("../../../../scenes/wall_impact.toml"), setup);
            let end = scene.run.end_time;
            run_scene(scene, end, end / 12.0, Figure::Fallbacks)
        }
        TuningCase::RotatingTank => {
            let scene = own_scene(include_str!("../../../../scenes/rotating_tank.toml"), setup);
            run_scene(scene, 2.0 * PI, PI / 10.0, Figure::AngularVelocityLost)
        }
    }
}

/// A scene file of the project's with `setup` applied (the energy budget off: it costs a pass).
fn own_scene(text: &str, setup: &Setup) -> Scene {
    let mut scene = Scene::from_toml(text).expect("the project's scene files parse");
    scene.method = setup.stabilisation.apply(scene.method.clone());
    scene.safeguards.wall_clearance = setup.stabilisation.clearance;
    scene.safeguards.condition_limit = setup.condition_limit;
    scene.run.cfl = setup.cfl;
    scene.run.energy_budget = false;
    scene
}

/// What a scene run is measured by.
#[derive(Clone, Copy)]
enum Figure {
    Fallbacks,
    KineticGrowth,
    AngularVelocityLost,
}

/// The fluid's angular velocity about the origin, L / I.
fn angular_velocity(s: &Simulation) -> f64 {
    let (mut l, mut i) = (0.0, 0.0);
    for k in 0..s.fluid_end() {
        let (x, v, m) = (s.pos[k], s.vel[k], s.mass[k]);
        l += m * (x.x * v.y - x.y * v.x);
        i += m * x.norm_squared();
    }
    l / i
}

/// Runs `scene` to `end_time` (s) with outputs every `interval` and the Δt-collapse judge,
/// and measures `figure`.
fn run_scene(scene: Scene, end_time: f64, interval: f64, figure: Figure) -> Outcome {
    let schedule = Schedule {
        end_time,
        output_interval: interval,
        max_steps: None,
    };
    // ω at every output; the kinetic energy after every step (the column's: sampled at the
    // outputs it aliases with the column's acoustic mode, see hydrostatic::time_mean_kinetic)
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let per_step = matches!(figure, Figure::KineticGrowth);
    let mut collapse = CollapseJudge::default();
    let sim = match scene.build() {
        Ok(sim) => sim,
        Err(e) => {
            return Outcome {
                failure: Some(format!("refused: {e}")),
                figure: f64::NAN,
                steps: 0,
                fallback_rows: 0,
            }
        }
    };
    let mut kinetic = vec![(sim.time, sim.diagnostics().kinetic)];
    let (record, _) = run_case(
        move || sim,
        &schedule,
        &mut Hooks {
            output: |s: &Simulation| {
                samples.push((s.time, angular_velocity(s)));
                Ok(())
            },
            step: |s: &Simulation, _| {
                if per_step {
                    kinetic.push((s.time, s.diagnostics().kinetic));
                }
                collapse.judge(s)
            },
        },
    );
    let value = match figure {
        Figure::Fallbacks => record.counters.fallback_fraction(),
        Figure::KineticGrowth => kinetic_quarter_ratio(&kinetic, end_time),
        Figure::AngularVelocityLost => match (samples.first(), samples.last()) {
            (Some(a), Some(b)) => 1.0 - b.1 / a.1,
            _ => f64::NAN,
        },
    };
    Outcome {
        figure: if record.completed() { value } else { f64::NAN },
        failure: record.failure,
        steps: record.steps,
        fallback_rows: record.counters.fallback_rows,
    }
}
