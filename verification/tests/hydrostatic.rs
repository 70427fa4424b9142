//! The hydrostatic-column study at its quick resolutions (H/dx = 20, 40; t = 0.5 s): the gates
//! of the convergence runs must pass, and a rounded summary is pinned. The long run is only in
//! the report (`galsph report hydrostatic`).

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::walls::WallTreatment;
use galsph_verify::cases::hydrostatic::ColumnCase;
use galsph_verify::report::{round_sig, Level};
use galsph_verify::studies::hydrostatic::{gates, run_column, Config};
use std::collections::BTreeMap;

#[test]
fn hydrostatic_gates_pass_and_summary_is_stable() {
    let cfg = Config::for_level(Level::Quick);
    let conv: Vec<_> = cfg
        .resolutions
        .iter()
        .map(|&res| {
            let case = ColumnCase::standard(
                res,
                ApproxKind::MlsLinear,
                KernelKind::CubicSpline,
                WallTreatment::Dummy,
            );
            run_column(&case, cfg.end_time, None, 10)
        })
        .collect();
    let failing: Vec<String> = gates(&conv, None)
        .iter()
        .filter(|g| !g.pass)
        .map(|g| {
            format!(
                "{}: {} (limit {} {})",
                g.name, g.value, g.comparison, g.limit
            )
        })
        .collect();
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    let summary: BTreeMap<String, BTreeMap<&str, f64>> = conv
        .iter()
        .map(|r| {
            let m = r.history.last().unwrap();
            let mut v = BTreeMap::new();
            v.insert("l2_pressure", round_sig(m.l2_pressure, 2));
            v.insert(
                "bottom_pressure_ratio",
                round_sig(m.bottom_pressure_ratio, 3),
            );
            v.insert("steps", r.steps as f64);
            (format!("H/dx {}", r.case.resolution), v)
        })
        .collect();
    insta::assert_json_snapshot!("hydrostatic_quick", summary);
}
