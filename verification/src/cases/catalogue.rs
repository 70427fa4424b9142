//! The list of cases that the stability map, `galsph compare` and the `variants` study run by
//! name: what each is called, how it is refined, what its reference is and which error
//! measures it has. Each case's scene and measures live in its own file ([`Case`]); nothing
//! here branches on a case but to pick that file.

use super::channel::ChannelCase;
use super::dam_break::DamBreakCase;
use super::drop_impact::ImpactCase;
use super::elliptical_drop::DropCase;
use super::hydrostatic::ColumnCase;
use super::mould_filling::MouldCase;
use super::rotation::{Flow, RotationCase};
use super::standing_wave::StandingWave;
use super::taylor_green::TaylorGreen;
use super::{Case, Reference};
use crate::report::Level;
use galsph::approx::{ApproxKind, WeightingKind};
use galsph::kernel::KernelKind;
use galsph::walls::WallTreatment;
use serde::{Deserialize, Serialize};

/// The cases of the map (the first three) and of `galsph compare` (all seven).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseKind {
    EllipticalDrop,
    HydrostaticColumn,
    DamBreak,
    /// The paper's first example, measured by self-convergence.
    DropImpact,
    /// The paper's mould filling, measured by self-convergence.
    MouldFilling,
    /// The Taylor–Green vortex at Re = 100 on the periodic unit square.
    TaylorGreen,
    /// Plane Poiseuille flow in a channel periodic in x.
    Channel,
    /// A free circular drop in rigid rotation, held by tension alone.
    RotatingDrop,
    /// A circular tank in rigid rotation against a free-slip wall.
    RotatingTank,
    /// The first sloshing mode of a closed tank, viscous, over 50 periods.
    StandingWave,
}

/// Where a case is run: its resolution and end time.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Setting {
    pub case: CaseKind,
    /// dx (m) for the drop, H/dx for the column, a/dx for the dam break, D/dx for the drop
    /// impact, w/dx for the mould, particles per period for the Taylor–Green vortex, H/dx for
    /// the channel.
    pub resolution: f64,
    /// Simulated time (s).
    pub end_time: f64,
}

/// The discretisation of a run: approximation, weighting, kernel and wall treatment (one row of
/// the stability map, the base of a `compare` variant).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Discretisation {
    pub approximation: ApproxKind,
    pub weighting: WeightingKind,
    pub kernel: KernelKind,
    /// Ignored by the cases without walls.
    pub walls: WallTreatment,
}

impl Discretisation {
    /// What a scene gets when it names none: linear MLS W_V, cubic spline, dummy walls
    /// ([`galsph::scene::defaults`]).
    pub fn scene_defaults() -> Self {
        use galsph::scene::defaults;
        Self {
            approximation: defaults::APPROXIMATION,
            weighting: defaults::WEIGHTING,
            kernel: defaults::KERNEL,
            walls: defaults::WALLS,
        }
    }

    /// "MLS W_V · cubic spline · dummy" (no walls for the cases without them).
    pub fn label(&self, case: CaseKind) -> String {
        let approx = match (self.approximation, self.weighting) {
            (ApproxKind::SymmetricSph, _) => "symmetric SPH".to_string(),
            (ApproxKind::ClassicSph, _) => "classic SPH (Galerkin)".to_string(),
            (ApproxKind::CorrectedSph, _) => "corrected SPH".to_string(),
            (a, w) => format!(
                "{} {}",
                if a == ApproxKind::MlsLinear {
                    "MLS"
                } else {
                    "quad. MLS"
                },
                if w == WeightingKind::Volume {
                    "W_V"
                } else {
                    "W"
                }
            ),
        };
        let kernel = self.kernel.name().replace('_', " ");
        if case.has_walls() {
            format!(
                "{approx} · {kernel} · {}",
                galsph::scene::scene_name(&self.walls)
            )
        } else {
            format!("{approx} · {kernel}")
        }
    }
}

/// What `galsph compare` runs a case at, per level: its resolutions, end time (s) and the error
/// targets of the cheapest-variant table.
pub struct ComparisonSetup {
    pub resolutions: Vec<f64>,
    pub end_time: f64,
    pub targets: Vec<f64>,
}

impl CaseKind {
    pub const ALL: [CaseKind; 10] = [
        CaseKind::EllipticalDrop,
        CaseKind::HydrostaticColumn,
        CaseKind::DamBreak,
        CaseKind::DropImpact,
        CaseKind::MouldFilling,
        CaseKind::TaylorGreen,
        CaseKind::Channel,
        CaseKind::RotatingDrop,
        CaseKind::RotatingTank,
        CaseKind::StandingWave,
    ];

    /// The case called `name` on the command line (its [`Self::stem`], or `hydrostatic`).
    pub fn named(name: &str) -> Result<CaseKind, String> {
        if name == "hydrostatic" {
            return Ok(CaseKind::HydrostaticColumn);
        }
        Self::ALL
            .into_iter()
            .find(|c| c.stem() == name)
            .ok_or_else(|| {
                format!(
                    "unknown case '{name}' (known: elliptical_drop, hydrostatic, dam_break, \
                     drop_impact, mould_filling, taylor_green, channel, rotating_drop, \
                     rotating_tank, standing_wave)"
                )
            })
    }

    /// The case at `setting` with `discretisation`, each case's own parameters.
    pub fn at(self, setting: &Setting, d: &Discretisation) -> Box<dyn Case> {
        let res = setting.resolution;
        match self {
            CaseKind::EllipticalDrop => Box::new(DropCase::study(res, d)),
            CaseKind::HydrostaticColumn => Box::new(ColumnCase::study(res, d)),
            CaseKind::DamBreak => Box::new(DamBreakCase::study(res, d)),
            CaseKind::DropImpact => Box::new(ImpactCase::study(res, d)),
            CaseKind::MouldFilling => Box::new(MouldCase::study(res, d)),
            CaseKind::TaylorGreen => Box::new(TaylorGreen::study(res, d)),
            CaseKind::Channel => Box::new(ChannelCase::study(res, d)),
            CaseKind::RotatingDrop => Box::new(RotationCase::study(Flow::Drop, res, d)),
            CaseKind::RotatingTank => Box::new(RotationCase::study(Flow::Tank, res, d)),
            CaseKind::StandingWave => Box::new(StandingWave::study(res, d)),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            CaseKind::EllipticalDrop => "elliptical drop",
            CaseKind::HydrostaticColumn => "hydrostatic column",
            CaseKind::DamBreak => "dam break",
            CaseKind::DropImpact => "drop impact",
            CaseKind::MouldFilling => "mould filling",
            CaseKind::TaylorGreen => "Taylor–Green vortex",
            CaseKind::Channel => "Poiseuille channel",
            CaseKind::RotatingDrop => "free rotating drop",
            CaseKind::RotatingTank => "tank in rigid rotation",
            CaseKind::StandingWave => "standing gravity wave",
        }
    }

    /// The file-name stem of the case's plots.
    pub fn stem(self) -> &'static str {
        match self {
            CaseKind::EllipticalDrop => "elliptical_drop",
            CaseKind::HydrostaticColumn => "hydrostatic_column",
            CaseKind::DamBreak => "dam_break",
            CaseKind::DropImpact => "drop_impact",
            CaseKind::MouldFilling => "mould_filling",
            CaseKind::TaylorGreen => "taylor_green",
            CaseKind::Channel => "channel",
            CaseKind::RotatingDrop => "rotating_drop",
            CaseKind::RotatingTank => "rotating_tank",
            CaseKind::StandingWave => "standing_wave",
        }
    }

    /// Whether the case has walls (the drops have none: the impact's pool is free; the vortex
    /// is periodic).
    pub fn has_walls(self) -> bool {
        !matches!(
            self,
            CaseKind::EllipticalDrop
                | CaseKind::DropImpact
                | CaseKind::TaylorGreen
                | CaseKind::RotatingDrop
        )
    }

    /// What the case's error is measured against.
    pub fn reference(self) -> Reference {
        match self {
            CaseKind::EllipticalDrop
            | CaseKind::HydrostaticColumn
            | CaseKind::TaylorGreen
            | CaseKind::Channel
            | CaseKind::RotatingDrop
            | CaseKind::RotatingTank
            | CaseKind::StandingWave => Reference::Exact,
            CaseKind::DamBreak => Reference::Experiment,
            CaseKind::DropImpact | CaseKind::MouldFilling => Reference::SelfConvergence,
        }
    }

    /// Whether the case has no exact or experimental reference, so that its error is the
    /// difference to the same variant's finest run (its `series`, compared output by output).
    pub fn self_converging(self) -> bool {
        self.reference() == Reference::SelfConvergence
    }

    /// Whether a run stops at the first fluid particle behind a wall (every case but the
    /// mould filling, whose runs go on and count them: its study gates that count, and
    /// `galsph compare` shows it beside the fronts).
    pub fn stops_at_penetration(self) -> bool {
        self != CaseKind::MouldFilling
    }

    /// "dx = 0.025 m", "H/dx = 40", "a/dx = 40", "D/dx = 25", "w/dx = 28".
    pub fn resolution_label(self, resolution: f64) -> String {
        match self {
            CaseKind::EllipticalDrop => format!("dx = {resolution} m"),
            CaseKind::HydrostaticColumn => format!("H/dx = {resolution}"),
            CaseKind::DamBreak => format!("a/dx = {resolution}"),
            CaseKind::DropImpact => format!("D/dx = {resolution}"),
            CaseKind::MouldFilling => format!("w/dx = {resolution}"),
            CaseKind::TaylorGreen => format!("L/dx = {resolution}"),
            CaseKind::Channel => format!("H/dx = {resolution}"),
            CaseKind::RotatingDrop | CaseKind::RotatingTank => format!("R/dx = {resolution}"),
            CaseKind::StandingWave => format!("h/dx = {resolution}"),
        }
    }

    /// The particle spacing (m) at `resolution`.
    pub fn dx(self, resolution: f64) -> f64 {
        match self {
            CaseKind::EllipticalDrop => resolution,
            CaseKind::HydrostaticColumn => 1.0 / resolution,
            CaseKind::DamBreak => super::dam_break::WIDTH / resolution,
            CaseKind::DropImpact => ImpactCase::paper(1.0).diameter / resolution,
            CaseKind::MouldFilling => MouldCase::paper(1.0).gate_width / resolution,
            CaseKind::TaylorGreen => 1.0 / resolution,
            CaseKind::Channel => super::channel::HEIGHT / resolution,
            CaseKind::RotatingDrop | CaseKind::RotatingTank => super::rotation::RADIUS / resolution,
            CaseKind::StandingWave => super::standing_wave::DEPTH / resolution,
        }
    }

    /// The names of the case's error measures, the first the default, with what each
    /// measures.
    pub fn measures(self) -> &'static [(&'static str, &'static str)] {
        match self {
            CaseKind::EllipticalDrop => super::elliptical_drop::MEASURES,
            CaseKind::HydrostaticColumn => super::hydrostatic::MEASURES,
            CaseKind::DamBreak => super::dam_break::MEASURES,
            CaseKind::DropImpact => super::drop_impact::MEASURES,
            CaseKind::MouldFilling => super::mould_filling::MEASURES,
            CaseKind::TaylorGreen => super::taylor_green::MEASURES,
            CaseKind::Channel => super::channel::MEASURES,
            CaseKind::RotatingDrop => super::rotation::DROP_MEASURES,
            CaseKind::RotatingTank => super::rotation::TANK_MEASURES,
            CaseKind::StandingWave => super::standing_wave::MEASURES,
        }
    }

    /// What the case's default error measures.
    pub fn error_name(self) -> &'static str {
        self.measures()[0].1
    }

    /// What the case's error measure does and does not say.
    pub fn error_note(self) -> &'static str {
        match self {
            CaseKind::EllipticalDrop => super::elliptical_drop::ERROR_NOTE,
            CaseKind::HydrostaticColumn => super::hydrostatic::ERROR_NOTE,
            CaseKind::DamBreak => super::dam_break::ERROR_NOTE,
            CaseKind::DropImpact => super::drop_impact::ERROR_NOTE,
            CaseKind::MouldFilling => super::mould_filling::ERROR_NOTE,
            CaseKind::TaylorGreen => super::taylor_green::ERROR_NOTE,
            CaseKind::Channel => super::channel::ERROR_NOTE,
            CaseKind::RotatingDrop | CaseKind::RotatingTank => super::rotation::ERROR_NOTE,
            CaseKind::StandingWave => super::standing_wave::ERROR_NOTE,
        }
    }

    /// What `galsph compare` runs the case at: the quick level is what the default
    /// `galsph report` and the tests run, the default level what `galsph compare` runs. A
    /// self-converging case has one more resolution than its lines' points: the finest run is
    /// the reference.
    pub fn comparison(self, level: Level) -> ComparisonSetup {
        let by_level = |quick: &[f64], default: &[f64], full: &[f64]| match level {
            Level::Quick => quick.to_vec(),
            Level::Default => default.to_vec(),
            Level::Full => full.to_vec(),
        };
        let (resolutions, end_time, targets) = match self {
            CaseKind::EllipticalDrop => (
                by_level(
                    &[0.2, 0.1, 0.05],
                    &[0.1, 0.05, 0.025],
                    &[0.1, 0.05, 0.025, 0.0125],
                ),
                super::elliptical_drop::END_TIME,
                vec![1e-2, 3e-3, 1e-3],
            ),
            CaseKind::HydrostaticColumn => (
                by_level(
                    &[10.0, 15.0, 20.0],
                    &[10.0, 20.0, 40.0],
                    &[10.0, 20.0, 40.0, 80.0],
                ),
                1.0,
                vec![1e-2, 3e-3, 1e-3],
            ),
            CaseKind::DamBreak => (
                by_level(
                    &[10.0, 15.0, 20.0],
                    &[10.0, 20.0, 40.0],
                    &[10.0, 20.0, 40.0, 80.0],
                ),
                super::dam_break::end_time(super::dam_break::HEIGHT_T_MAX),
                vec![0.15, 0.12, 0.10],
            ),
            CaseKind::DropImpact => (
                by_level(
                    &[6.0, 8.0, 10.0, 12.0],
                    &[10.0, 14.0, 20.0, 28.0],
                    &[10.0, 14.0, 20.0, 28.0, 40.0],
                ),
                if level == Level::Quick {
                    // past the impact (at 5 ms) and the crater's first growth
                    0.015
                } else {
                    super::drop_impact::END_TIME
                },
                vec![3e-2, 1e-2, 5e-3],
            ),
            CaseKind::MouldFilling => (
                by_level(
                    &[8.0, 9.0, 10.0, 12.0],
                    &[8.0, 11.0, 16.0, 22.0],
                    &[8.0, 11.0, 16.0, 22.0, 28.0],
                ),
                if level == Level::Quick {
                    // past the impact on the core (at 1.9 ms)
                    0.003
                } else {
                    super::mould_filling::END_TIME
                },
                vec![0.3, 0.1, 0.03],
            ),
            CaseKind::TaylorGreen => (
                by_level(
                    &[16.0, 24.0, 32.0],
                    &[20.0, 40.0, 80.0],
                    &[20.0, 40.0, 80.0, 160.0],
                ),
                if level == Level::Quick {
                    0.5
                } else {
                    super::taylor_green::COMPARE_END
                },
                vec![0.1, 0.03, 0.01],
            ),
            CaseKind::Channel => (
                by_level(
                    &[10.0, 15.0, 20.0],
                    &[10.0, 20.0, 40.0],
                    &[10.0, 20.0, 40.0, 80.0],
                ),
                ChannelCase::new(super::channel::Channel::Poiseuille, 10).settling_time(),
                vec![0.05, 0.02, 0.01],
            ),
            CaseKind::RotatingDrop | CaseKind::RotatingTank => (
                by_level(&[6.0, 8.0, 10.0], &[10.0, 14.0, 20.0], &[10.0, 20.0, 40.0]),
                if level == Level::Quick {
                    super::rotation::period()
                } else {
                    super::rotation::TURNS * super::rotation::period()
                },
                vec![1e-2, 3e-3, 1e-3],
            ),
            CaseKind::StandingWave => (
                by_level(&[6.0, 8.0, 10.0], &[8.0, 12.0, 16.0], &[12.0, 16.0, 24.0]),
                if level == Level::Quick {
                    5.0 * super::standing_wave::period()
                } else {
                    super::standing_wave::PERIODS * super::standing_wave::period()
                },
                vec![1e-2, 3e-3, 1e-3],
            ),
        };
        ComparisonSetup {
            resolutions,
            end_time,
            targets,
        }
    }
}
