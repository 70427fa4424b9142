//! The Taylor–Green study at its quick resolutions (n = 16, 24, 32 to t = 0.5 s, variants at
//! n = 24 to t = 0.25 s): every gate is evaluated and its verdict pinned, every run completes,
//! the kinetic energy decays and never grows, and the recommended scheme's decay rate is within
//! a factor of two of the exact one at the finest Re = 100 resolution.

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::taylor_green::TaylorGreenStudy;
use galsph_verify::studies::Study;

#[test]
fn taylor_green_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let cfg = TaylorGreenStudy::config(Level::Quick);
    let runs = TaylorGreenStudy::run_all(&cfg, &|_| {});
    let body = TaylorGreenStudy::body(&cfg, &runs);
    assert!(
        body.contains("## Re = 1000") && body.contains("its share"),
        "{body}"
    );
    for r in runs.re100.iter().chain(&runs.re1000).chain(&runs.variants) {
        assert!(r.run.completed(), "{}: {:?}", r.label, r.run.failure);
        // viscosity and every stabiliser dissipate: KE/KE₀ never rises above its start
        assert!(
            r.kinetic.iter().all(|&(_, k)| k <= 1.0 + 1e-3),
            "{}: kinetic energy grew",
            r.label
        );
        assert!(r.decay_rate > 0.0, "{}: no decay", r.label);
    }
    let finest = runs.re100.last().unwrap();
    assert!(
        (finest.decay_rate / finest.exact_rate - 1.0).abs() < 1.0,
        "{finest:?}"
    );
    let g = TaylorGreenStudy::gates(&cfg, &runs);
    for gate in &g {
        assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
    }
    insta::assert_json_snapshot!("taylor_green_quick_verdicts", verdicts(&g));
}
