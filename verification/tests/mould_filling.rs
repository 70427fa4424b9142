//! The mould-filling study at its quick level (w/dx = 8, 12 and 16 to t = 3 ms, 1 ms past the
//! impact): every gate is evaluated and its verdict pinned, and the inlets' bookkeeping is
//! tested run by run (an invariant of the code, not a gate): the fluid's mass is the injected
//! mass to round-off, and the injected mass follows the prescribed flux ρ₀ U w t to within half
//! a layer of inlet particles; perturbed by a particle or a layer, the check fails.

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
        // the inlets' bookkeeping holds, and fails when perturbed by one particle's mass
        // (ρ₀ dx²) in the fluid, or by one layer (ρ₀ w dx) in what the inlets let in
        assert_eq!(r.bookkeeping_errors(), Vec::<String>::new(), "{key}");
        let mut lost = r.clone();
        lost.samples.last_mut().unwrap().mass -= r.layer_mass / r.case.resolution;
        assert_eq!(lost.bookkeeping_errors().len(), 1, "{key}: a particle lost");
        // a layer more or less let in, whichever takes it further from the flux (it is within
        // half a layer of it): the fluid no longer matches either
        let mut off = r.clone();
        let s = off.samples.last_mut().unwrap();
        let ahead = s.injected_mass - r.mass_rate * s.time;
        s.injected_mass += r.layer_mass.copysign(ahead);
        assert_eq!(off.bookkeeping_errors().len(), 2, "{key}: a layer off");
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
        assert!(!gate.value.is_nan(), "gate not evaluated: {gate:?}");
    }
    insta::assert_json_snapshot!("mould_filling_quick_verdicts", verdicts(&g));
}
