//! The dam-break case at a/dx = 20 to τ = 2.4 (stabilised, α = 0.1): the run completes, leaves
//! no particle behind a wall and leads the experiment; the rounded deviations are pinned so
//! that a change in behaviour shows. The gates (at a/dx = 40, with self-convergence over 20, 40,
//! 80) are judged in `galsph report dam_break` (reports/dam_break/README.md).

use galsph::approx::{ApproxKind, WeightingKind};
use galsph::walls::WallTreatment;
use galsph_verify::cases::dam_break::DamBreakCase;
use galsph_verify::report::round_sig;
use galsph_verify::studies::dam_break::run_dam;
use std::collections::BTreeMap;

#[test]
fn dam_break_at_a_over_dx_20_runs_through_and_its_summary_is_pinned() {
    let case = DamBreakCase::standard(
        20,
        ApproxKind::MlsLinear,
        WeightingKind::Volume,
        WallTreatment::Dummy,
    );
    let r = run_dam(&case, 2.4, 60, false);
    assert!(r.run.completed(), "{:?}", r.run.failure);
    assert_eq!(r.penetrations, 0, "particles behind a wall");
    // every simulation leads the (not instantly released) experimental column
    assert!(r.shift < 0.0, "best shift {}", r.shift);
    let mut m = BTreeMap::new();
    m.insert("front_rms", round_sig(r.front_rms, 2));
    m.insert("front_rms_shifted", round_sig(r.front_rms_shifted, 2));
    m.insert("shift", (r.shift * 100.0).round() / 100.0);
    m.insert("height_rms", round_sig(r.height_rms, 2));
    m.insert("penetrations", r.penetrations as f64);
    insta::assert_json_snapshot!("dam_break_a20", m);
}
