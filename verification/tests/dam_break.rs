//! The dam-break study at its quick level (a/dx = 10, 20, 40 to τ = 2.4, the recommended
//! scheme, the wall clearance constraint off): every gate of the study is evaluated (none is
//! NaN), its verdicts are pinned, and the runs complete with the wall treatment holding the
//! fluid on its own, counted every step. The report's verdict, with the variants, is
//! `galsph report dam_break` (reports/dam_break/README.md; a/dx = 80 and 160 with `--full`).

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::dam_break::{gates, run_all, Config, DamBreak};
use galsph_verify::studies::Study;
use std::collections::BTreeMap;

#[test]
fn dam_break_gates_are_evaluated_at_the_quick_level_and_their_verdicts_are_pinned() {
    let cfg = Config::for_level(Level::Quick);
    let runs = run_all(&cfg, &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = DamBreak::body(&cfg, &runs);
    assert!(body.contains("## Setup"), "{body}");
    let g = gates(&runs.convergence, cfg.tau_end);
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    for r in &runs.convergence {
        let res = r.case.resolution;
        assert!(r.run.completed(), "a/dx = {res}: {:?}", r.run.failure);
        // the resolved runs lead the (not instantly released) experimental column; at
        // a/dx = 10 (200 particles) the front is slow enough to need a small positive shift
        // (measured +0.012)
        if res >= 20 {
            assert!(r.shift < 0.0, "a/dx = {res}: best shift {}", r.shift);
        }
        assert_eq!(
            r.run.counters.penetrations, 0,
            "a/dx = {res}: behind a wall"
        );
        assert_eq!(r.run.counters.fallback_rows, 0, "a/dx = {res}");
    }
    // particles a × 2a at (i + ½)dx: 2 (a/dx)², exactly
    let particles: BTreeMap<String, usize> = runs
        .convergence
        .iter()
        .map(|r| (format!("a/dx {}", r.case.resolution), r.run.particles))
        .collect();
    for r in &runs.convergence {
        assert_eq!(r.run.particles, 2 * r.case.resolution * r.case.resolution);
    }
    insta::assert_json_snapshot!("dam_break_quick_verdicts", (verdicts(&g), particles));
}
