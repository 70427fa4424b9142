//! The studies `galsph report` knows, by name.

pub mod channel;
pub mod dam_break;
pub mod drop_impact;
pub mod elliptical_drop;
pub mod hydrostatic;
pub mod inclined_tanks;
pub mod mass_matrix;
pub mod mls_consistency;
pub mod mould_filling;
pub mod rotation;
pub mod safeguard_share;
pub mod stability;
pub mod standing_wave;
pub mod taylor_green;
pub mod tuning;
pub mod variants;

use crate::report::{Gate, Level, Plot, StudyReport};
use serde::Serialize;
use std::time::Instant;

pub use crate::runner::Progress;

/// A study: its configuration per level, its runs of its cases (through [`runner`]), its gates
/// and its report sections. Assembling and timing the report is the same for every study
/// ([`run_study`]); adding a study means writing a case and an implementation of this trait.
pub trait Study {
    /// The name on the command line and the report folder.
    const NAME: &'static str;
    /// One line for `galsph list`.
    const ABOUT: &'static str;
    /// The report's title.
    const TITLE: &'static str;
    /// Whether the study's figures are wall times (run time against error): `galsph report`
    /// then runs it alone, after the others, whose runs would otherwise share its cores.
    const TIMED: bool = false;
    /// One paragraph: what the study checks and how.
    const SUMMARY: &'static str;
    type Config: Serialize;
    type Runs: Serialize;
    /// The configuration at `level`.
    fn config(level: Level) -> Self::Config;
    /// Every run of the study.
    fn run_all(cfg: &Self::Config, progress: Progress) -> Self::Runs;
    /// The pass/fail criteria.
    fn gates(cfg: &Self::Config, runs: &Self::Runs) -> Vec<Gate>;
    /// The markdown sections after the gate table: setup, tables, discussion, with every number
    /// taken from the configuration and the runs.
    fn body(cfg: &Self::Config, runs: &Self::Runs) -> String;
    /// The plots, appended to the report.
    fn plots(cfg: &Self::Config, runs: &Self::Runs) -> Vec<Plot>;
    /// The parameters in metrics.json.
    fn parameters(cfg: &Self::Config) -> serde_json::Value {
        serde_json::to_value(cfg).expect("the configuration serialises")
    }
    /// The results in metrics.json.
    fn results(_cfg: &Self::Config, runs: &Self::Runs) -> serde_json::Value {
        serde_json::to_value(runs).expect("the runs serialise")
    }
}

/// Runs study `S` at `level` and assembles its report.
pub fn run_study<S: Study>(level: Level, progress: Progress) -> StudyReport {
    let start = Instant::now();
    let cfg = S::config(level);
    let runs = S::run_all(&cfg, progress);
    StudyReport {
        name: S::NAME,
        title: S::TITLE,
        summary: S::SUMMARY.into(),
        level,
        parameters: S::parameters(&cfg),
        gates: S::gates(&cfg, &runs),
        body: S::body(&cfg, &runs),
        plots: S::plots(&cfg, &runs),
        results: S::results(&cfg, &runs),
        wall_seconds: start.elapsed().as_secs_f64(),
    }
}

/// A study: its name on the command line and the function that runs it. `progress` receives
/// one line per finished unit of work.
pub struct StudyDef {
    pub name: &'static str,
    pub about: &'static str,
    /// [`Study::TIMED`].
    pub timed: bool,
    pub run: fn(Level, Progress) -> StudyReport,
}

impl StudyDef {
    /// The entry of study `S`.
    pub const fn of<S: Study>() -> Self {
        Self {
            name: S::NAME,
            about: S::ABOUT,
            timed: S::TIMED,
            run: run_study::<S>,
        }
    }
}

/// Every study, in report order.
pub const STUDIES: &[StudyDef] = &[
    StudyDef::of::<mls_consistency::MlsConsistency>(),
    StudyDef::of::<hydrostatic::Hydrostatic>(),
    StudyDef::of::<elliptical_drop::EllipticalDrop>(),
    StudyDef::of::<dam_break::DamBreak>(),
    StudyDef::of::<drop_impact::DropImpact>(),
    StudyDef::of::<mould_filling::MouldFilling>(),
    StudyDef::of::<taylor_green::TaylorGreenStudy>(),
    StudyDef::of::<mass_matrix::MassMatrix>(),
    StudyDef::of::<channel::ChannelStudy>(),
    StudyDef::of::<rotation::Rotation>(),
    StudyDef::of::<standing_wave::StandingWaveStudy>(),
    StudyDef::of::<inclined_tanks::InclinedTanks>(),
    StudyDef::of::<stability::Stability>(),
    StudyDef::of::<tuning::Tuning>(),
    StudyDef::of::<variants::Variants>(),
];

/// The study called `name`.
pub fn find(name: &str) -> Option<&'static StudyDef> {
    STUDIES.iter().find(|s| s.name == name)
}
