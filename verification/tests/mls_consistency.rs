//! The MLS consistency study at its quick resolutions: every gate of the report must pass, and
//! the rounded summary (observed orders, error magnitudes) is pinned by an insta snapshot.

use galsph::ApproxKind;
use galsph_verify::report::{failing_gates, round_sig, Level};
use galsph_verify::studies::mls_consistency::{gates, run_all, Config, VariantResult};
use std::collections::BTreeMap;

fn summary(results: &[VariantResult]) -> BTreeMap<String, BTreeMap<&'static str, f64>> {
    results
        .iter()
        .map(|r| {
            let last = r.resolutions.last().unwrap();
            let mut m = BTreeMap::new();
            m.insert("value_order", (r.value_order * 100.0).round() / 100.0);
            m.insert("grad_order", (r.grad_order * 100.0).round() / 100.0);
            m.insert("value_l2_finest", round_sig(last.value_l2, 2));
            m.insert("grad_l2_finest", round_sig(last.grad_l2, 2));
            (
                format!("{} {} {}", r.placement, r.label(), r.kernel.name()),
                m,
            )
        })
        .collect()
}

#[test]
fn mls_consistency_gates_pass_and_summary_is_stable() {
    let results = run_all(&Config::for_level(Level::Quick), &|_| {});
    let failing = failing_gates(&gates(&results));
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));

    // What the issue expects of classic SPH on disordered points: its gradient does not
    // converge (observed order near zero or negative).
    for r in results
        .iter()
        .filter(|r| r.placement == "jittered" && r.approx == ApproxKind::ClassicSph)
    {
        assert!(
            r.grad_order < 0.5,
            "{}: classic SPH gradient order {} on jittered points",
            r.kernel.name(),
            r.grad_order
        );
    }

    insta::assert_json_snapshot!("mls_consistency_quick", summary(&results));
}
