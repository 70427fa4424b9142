//! The mould-filling study at its quick level (w/dx = 8, 12 and 16 to t = 3 ms, 1 ms past the
//! impact): every gate is evaluated and its verdict pinned, and the inlet's accounting is
//! checked run by run: the fluid's mass is the injected mass to round-off, and the injected mass
//! follows the prescribed flux ρ₀ U w t to within one layer of inlet particles.

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::mould_filling::{gates, run_all, Config, MouldFilling};
use galsph_verify::studies::Study;

#[test]
fn mould_filling_accounts_for_the_inflow_and_the_gates_are_pinned() {
    let cfg = Config::for_level(Level::Quick);
    let runs = run_all(&cfg, &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = MouldFilling::body(&cfg, &runs);
    assert!(body.contains("## Setup"), "{body}");
    for r in &runs.convergence {
        let key = format!("w/dx = {}", r.case.resolution);
        assert!(r.run.completed(), "{key}: {:?}", r.run.failure);
        let last = r.samples.last().expect("samples");
        assert!((last.time - cfg.end_time).abs() < 1e-12, "{key}");
        // round-off of summing N equal masses in two orders
        let n = last.particles as f64;
        assert!(r.worst_mass_account() <= 4.0 * n * f64::EPSILON, "{key}");
        assert!(
            r.worst_inflow_lag() <= 0.5 + 1e-9,
            "{key}: {}",
            r.worst_inflow_lag()
        );
        // the jet has hit the core within 10 % of the time it takes at the gate speed
        // (1.93 ms) and spread round it
        let (t_imp, free) = (r.impact_time(), r.case.free_flight_impact());
        assert!(
            (t_imp / free - 1.0).abs() < 0.1,
            "{key}: impact at {t_imp}, {free} free"
        );
        assert!(last.front_right > 0.5 && last.front_left > 0.5, "{key}");
    }
    let g = gates(&runs);
    for gate in &g {
        // the fronts do not meet by t = 3 ms, so the meeting gate is NaN at this level
        if !gate.name.contains("fronts meet") {
            assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
        }
    }
    insta::assert_json_snapshot!("mould_filling_quick_verdicts", verdicts(&g));
}
