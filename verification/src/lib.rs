//! # galsph-verify
//!
//! Verification cases, convergence studies and their reports for [`galsph`], and the `galsph`
//! command line. A case is a scene builder with its metrics and exact solution; a study runs
//! cases over resolutions and variants and produces a [`report::StudyReport`]; the same study
//! function serves `cargo test` (at [`report::Level::Quick`]) and `galsph report`.

pub mod batch;
pub mod cases;
pub mod cli;
pub mod compare;
pub mod output;
pub mod report;
pub mod run_scene;
pub mod runner;
pub mod studies;
pub mod trial;
