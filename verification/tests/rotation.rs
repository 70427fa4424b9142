//! The rotation study at its quick resolutions (R/dx = 6, 8, 10, one turn): every gate is
//! evaluated and its verdict pinned; the tank's runs complete and keep their energy budget
//! closed to a tenth of K₀ (the budget's terms, the wall's work and the time integration's
//! rest, account for the kinetic energy's change).

use galsph_verify::cases::rotation::Flow;
use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::rotation::{Config, Rotation};
use galsph_verify::studies::Study;

#[test]
fn rotation_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let cfg: Config = Rotation::config(Level::Quick);
    let runs = Rotation::run_all(&cfg, &|_| {});
    let tank = runs.refinement(Flow::Tank, &cfg);
    assert_eq!(tank.len(), 3);
    for r in &tank {
        assert!(r.run.completed(), "{:?}", r.run.failure);
        let k0 = r.history[0].kinetic;
        let b = &r.budget;
        // the terms add up to the change of K + E by construction; what is asserted is that
        // the time integration's rest is small beside K₀, so that the terms explain it
        assert!(
            (b.time_integration / k0).abs() < 0.1,
            "R/dx = {}: {b:?}",
            r.case.n
        );
        assert!(r.l_per_turn.is_finite() && r.pressure_error.is_finite());
    }
    // a drop held by tension alone: the first resolution completes its turn
    assert!(runs.refinement(Flow::Drop, &cfg)[0].run.completed());
    let g = Rotation::gates(&cfg, &runs);
    insta::assert_json_snapshot!("rotation_quick_verdicts", verdicts(&g));
}
