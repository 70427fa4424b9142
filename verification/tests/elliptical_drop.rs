//! The elliptical-drop study at its quick resolutions, with the recommended scheme: every gate
//! (linear MLS, W_V, dx = 0.025 m, to t = 0.0076 s and, for the stability probe, to
//! t = 0.02 s; the shipped scheme's velocity error on the runs from the exact pressure) is
//! evaluated and its verdict pinned, at most one failing (the snapshot says which pass). The
//! step counts lie within what the Courant limit allows. The paper's scheme runs beside it to
//! t = 0.0076 s.

use galsph_verify::cases::elliptical_drop::exact_axes;
use galsph_verify::report::{failing_gates, verdicts, Level};
use galsph_verify::studies::elliptical_drop::{gates, run_all, Config, EllipticalDrop, END_TIME};
use galsph_verify::studies::Study;
use std::collections::BTreeMap;

#[test]
fn elliptical_drop_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let all = run_all(&Config::for_level(Level::Quick), &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = EllipticalDrop::body(&Config::for_level(Level::Quick), &all);
    assert!(
        body.contains("## Setup") && body.contains("## Stability beyond"),
        "{body}"
    );
    let (runs, probe) = (all.runs, all.probe);
    assert!(probe.is_some(), "the quick level has the stability probe");
    let g = gates(&runs, probe.as_ref());
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    let failing = failing_gates(&g);
    assert!(failing.len() <= 1, "failing gates:\n{}", failing.join("\n"));
    let mut particles = BTreeMap::new();
    for r in &runs {
        let key = format!(
            "dx {} exact_p0 {}",
            r.case.dx, r.case.exact_initial_pressure
        );
        assert!(r.run.completed(), "{key}: {:?}", r.run.failure);
        assert_eq!(r.run.counters.fallback_rows, 0, "{key}");
        // Δt = CFL·h / max(c + |v|): c stays within 1 % of c₀ (|Δρ|/ρ₀ ≈ (A₀R/c₀)² ≈ 5e-3 and
        // c ∝ ρ³), |v| grows from A₀R to A₀b(t), so the step count lies between
        // T c₀/(CFL h) and T (1.01 c₀ + A₀ b(T))/(CFL h), give or take the step that lands on
        // the end time
        let h = r.case.h_over_dx * r.case.dx;
        let (_, b_end, _) = exact_axes(r.case.radius, r.case.a0, END_TIME, 20_000);
        let cfl = galsph::scene::defaults::CFL;
        let lower = END_TIME * r.case.c0 / (cfl * h);
        let upper = END_TIME * (1.01 * r.case.c0 + r.case.a0 * b_end) / (cfl * h) + 2.0;
        let steps = r.run.steps as f64;
        assert!(
            lower.floor() <= steps && steps <= upper,
            "{key}: {steps} steps, expected {lower:.0} … {upper:.0}"
        );
        particles.insert(key, r.run.particles);
    }
    insta::assert_json_snapshot!("elliptical_drop_quick_verdicts", (verdicts(&g), particles));
}
