//! The MLS consistency study at its quick resolutions: every gate of the report must pass, and
//! their verdicts are pinned by an insta snapshot; every consistent variant converges at the
//! order theory gives it.

use galsph::ApproxKind;
use galsph_verify::report::{failing_gates, verdicts, Level};
use galsph_verify::studies::mls_consistency::{
    gates, run_all, Config, MlsConsistency, VariantResult,
};
use galsph_verify::studies::Study;

/// The observed orders theory gives for the L2 error over all points of the cloud: values
/// O(dx^{k+1}) and gradients O(dx^k) for a basis reproducing degree k (k = 1 for linear MLS and
/// for the corrected-SPH gradient, which reproduces linear fields; k = 0 for the Shepard values
/// of corrected SPH; k = 2 for quadratic MLS). None for classic SPH, which reproduces nothing.
fn theory(r: &VariantResult) -> Option<(f64, f64)> {
    match r.approx {
        ApproxKind::ClassicSph | ApproxKind::SymmetricSph => None,
        ApproxKind::CorrectedSph => Some((1.0, 1.0)),
        ApproxKind::MlsLinear => Some((2.0, 1.0)),
        ApproxKind::MlsQuadratic => Some((3.0, 2.0)),
    }
}

#[test]
fn mls_consistency_gates_pass_and_summary_is_stable() {
    let results = run_all(&Config::for_level(Level::Quick), &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = MlsConsistency::body(&Config::for_level(Level::Quick), &results);
    assert!(
        body.contains("## What is measured") && body.contains("## Findings"),
        "{body}"
    );
    let failing = failing_gates(&gates(&results));
    assert_eq!(results.len(), 60, "2 clouds × 6 approximations × 5 kernels");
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

    // every consistent variant converges at its theoretical order, to within a quarter (the
    // rows at the edge of the cloud are one-sided and count in the L2 norm)
    for r in &results {
        if let Some((value, gradient)) = theory(r) {
            let what = format!("{} {} {}", r.placement, r.label(), r.kernel.name());
            assert!(
                r.value_order >= value - 0.25,
                "{what}: value order {}",
                r.value_order
            );
            assert!(
                r.grad_order >= gradient - 0.25,
                "{what}: gradient order {}",
                r.grad_order
            );
        }
    }
    let g = gates(&results);
    insta::assert_json_snapshot!("mls_consistency_quick_verdicts", verdicts(&g));
}
