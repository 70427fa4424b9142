//! The safeguards' share of a free-surface run, gated in every study that runs free surfaces
//! (drop impact, mould filling, dam break).
//!
//! A Shepard fallback row ([`galsph::simulation::safeguards::CONDITION_LIMIT`]) reproduces
//! constants only: its gradient of a linear field is off by O(1), not O(dx). A splash tension
//! release changes an isolated particle's density, and its pressure, by O(1). Acting on a
//! fraction f of the rows or particle-steps, either adds O(f) to a first-order error O(dx/L)
//! (L the length that sets the resolution). Keeping f at most [`SHARE`] · dx/L keeps the
//! safeguards' part a tenth of the discretisation's: a run above it is decided by its
//! safeguards, not by the scheme.

use crate::report::Gate;
use crate::runner::RunRecord;

/// The largest safeguard fraction, in units of dx/L.
pub const SHARE: f64 = 0.1;

/// The two gates of a run whose resolution is L/dx = `resolution`: fallback rows per row
/// formed, and splash tension releases per free fluid particle-step, each at most
/// [`SHARE`] dx/L (NaN, failing, for a run that did not complete).
pub fn safeguard_gates(at: &str, run: &RunRecord, resolution: f64, length: &str) -> [Gate; 2] {
    let done = |x: f64| if run.completed() { x } else { f64::NAN };
    let limit = SHARE / resolution;
    [
        Gate::at_most(
            format!(
                "{at}: Shepard fallback rows per row formed (limit {SHARE} dx/{length}: a \
                 tenth of a first-order error)"
            ),
            done(run.counters.fallback_fraction()),
            limit,
        ),
        Gate::at_most(
            format!(
                "{at}: splash tension releases per fluid particle-step (limit {SHARE} \
                 dx/{length}: a tenth of a first-order error)"
            ),
            done(run.counters.release_fraction()),
            limit,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use galsph::simulation::Counters;

    fn record(fallback_rows: u64, splash_releases: u64) -> RunRecord {
        RunRecord {
            counters: Counters {
                rows: 10_000,
                particle_steps: 5_000,
                fallback_rows,
                splash_releases,
                ..Counters::default()
            },
            ..RunRecord::default()
        }
    }

    #[test]
    fn the_gates_count_fractions_and_fail_past_a_tenth_of_dx_over_l() {
        // at L/dx = 25 the limit is 0.004: 40 of 10 000 rows, 20 of 5 000 particle-steps
        let at = |f, r| safeguard_gates("x", &record(f, r), 25.0, "D").map(|g| g.pass);
        assert_eq!(at(40, 20), [true, true]);
        assert_eq!(at(41, 20), [false, true]);
        assert_eq!(at(0, 21), [true, false]);
        // a run that stopped, or one without rows, fails
        let mut failed = record(0, 0);
        failed.failure = Some("NaN".into());
        assert!(safeguard_gates("x", &failed, 25.0, "D")
            .iter()
            .all(|g| !g.pass));
        let none = RunRecord::default();
        assert!(safeguard_gates("x", &none, 25.0, "D")
            .iter()
            .all(|g| !g.pass));
    }
}
