//! The elliptical-drop study at its quick resolutions: the gates (linear MLS, W_V, dx = 0.025 m)
//! must pass, and a rounded summary is pinned.

use galsph_verify::report::{failing_gates, round_sig, Level};
use galsph_verify::studies::elliptical_drop::{gates, run_all, Config};
use std::collections::BTreeMap;

#[test]
fn elliptical_drop_gates_pass_and_summary_is_stable() {
    let runs = run_all(&Config::for_level(Level::Quick), &|_| {}).runs;
    let failing = failing_gates(&gates(&runs));
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    let summary: BTreeMap<String, BTreeMap<&str, f64>> = runs
        .iter()
        .map(|r| {
            let m = r.metrics.expect("run completed");
            let key = format!(
                "dx {} exact_p0 {}",
                r.case.dx, r.case.exact_initial_pressure
            );
            let mut v = BTreeMap::new();
            v.insert("rel_err_b_moments", round_sig(m.rel_err_b_moments, 2));
            v.insert(
                "rms_position_error_dx",
                round_sig(m.rms_position_error_dx, 2),
            );
            v.insert("steps", r.run.steps as f64);
            (key, v)
        })
        .collect();
    insta::assert_json_snapshot!("elliptical_drop_quick", summary);
}
