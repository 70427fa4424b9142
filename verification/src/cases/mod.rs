//! Verification cases: scene builders with their metrics and exact solutions. The same case
//! serves `cargo test` gates, the convergence studies, the report and the benchmarks.

pub mod cloud;
pub mod dam_break;
pub mod elliptical_drop;
pub mod hydrostatic;
