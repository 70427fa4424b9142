//! The studies `galsph report` knows, by name.

pub mod dam_break;
pub mod elliptical_drop;
pub mod hydrostatic;
pub mod mls_consistency;

use crate::report::{Level, StudyReport};

/// Receives one line per finished unit of work of a study.
pub type Progress<'a> = &'a dyn Fn(&str);

/// A study: its name on the command line and the function that runs it. `progress` receives
/// one line per finished unit of work.
pub struct StudyDef {
    pub name: &'static str,
    pub about: &'static str,
    pub run: fn(Level, Progress) -> StudyReport,
}

/// Every study, in report order.
pub const STUDIES: &[StudyDef] = &[
    StudyDef {
        name: "mls_consistency",
        about: "reproducing conditions and convergence of every shape-function variant",
        run: mls_consistency::run,
    },
    StudyDef {
        name: "hydrostatic",
        about: "water column at rest in a tank against p = ρ₀g(H − z)",
        run: hydrostatic::run_study,
    },
    StudyDef {
        name: "elliptical_drop",
        about: "Monaghan's elliptical drop against its exact solution",
        run: elliptical_drop::run_study,
    },
    StudyDef {
        name: "dam_break",
        about: "dam break against the Martin & Moyce (1952) experiment",
        run: dam_break::run_study,
    },
];

/// The study called `name`.
pub fn find(name: &str) -> Option<&'static StudyDef> {
    STUDIES.iter().find(|s| s.name == name)
}
