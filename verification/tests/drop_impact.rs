//! The fluid–fluid impact study at its quick level (D/dx = 12.5, 25 and 50 to t = 0.018 s,
//! 13 ms after contact): every gate is evaluated and its verdict pinned, and the budgets are
//! checked run by run. Without walls or gravity the Galerkin forces and every stabiliser of the
//! recommended scheme conserve linear momentum, so its budget closes to round-off at every
//! resolution, and the mass is each particle's own.

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::drop_impact::{gates, run_all, Config, DropImpact};
use galsph_verify::studies::Study;

#[test]
fn drop_impact_budgets_close_and_the_gates_are_pinned() {
    let cfg = Config::for_level(Level::Quick);
    let runs = run_all(&cfg, &|_| {});
    // the report's prose fills from these runs (its template's placeholders and values match)
    let body = DropImpact::body(&cfg, &runs);
    assert!(body.contains("## Setup"), "{body}");
    for r in &runs.convergence {
        let key = format!("D/dx = {}", r.case.resolution);
        assert!(r.run.completed(), "{key}: {:?}", r.run.failure);
        let last = r.last().expect("samples");
        assert!((last.shape.time - cfg.end_time).abs() < 1e-12, "{key}");
        // round-off of the momentum sums: a few ε per particle and step, far below 1e-10
        let worst = r
            .samples
            .iter()
            .map(|s| s.momentum_error)
            .fold(0.0, f64::max);
        let bound = 1e3 * f64::EPSILON * (r.run.particles as f64).sqrt() * r.run.steps as f64;
        assert!(worst < bound.min(1e-10), "{key}: momentum error {worst:e}");
        assert!(
            r.samples.iter().all(|s| s.mass_error == 0.0),
            "{key}: mass changed"
        );
        // viscosity and every stabiliser of the recommended scheme act once the drop hits
        let d = last.dissipation;
        assert!(
            d.viscous > 0.0 && d.hourglass > 0.0 && d.density_diffusion > 0.0,
            "{key}: {d:?}"
        );
        // the drop has hit the pool and sunk into it, and the pool rises round it
        assert!(last.shape.drop_penetration > 0.1 * r.case.diameter, "{key}");
        assert!(last.shape.crown_height > 0.0, "{key}");
    }
    let g = gates(&cfg, &runs);
    for gate in &g {
        // the crater has not opened by t = 0.018 s (the fluid on the axis still reaches above
        // the undisturbed surface), so its self-convergence is 0/0 at this level
        if !gate.name.starts_with("crater depth") {
            assert!(gate.value.is_finite(), "gate not evaluated: {gate:?}");
        }
    }
    insta::assert_json_snapshot!("drop_impact_quick_verdicts", verdicts(&g));
}
