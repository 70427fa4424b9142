//! The inclined-tanks study at its quick resolution (H/dx = 8, 2 s): every gate is evaluated
//! and its verdict pinned; every tank's run completes, and the 90° control (the same tank with
//! a vertical side, lattice-aligned) stays at rest to within a hundredth of the least-moving
//! inclined tank's kinetic energy, with no particle behind a wall and its pressure within 1 %
//! of ρ₀g(H − y): what moves the inclined tanks is their inclined wall, not the tank.

use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::inclined_tanks::{Config, InclinedTanks};
use galsph_verify::studies::Study;

#[test]
fn inclined_tank_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let cfg: Config = InclinedTanks::config(Level::Quick);
    let runs = InclinedTanks::run_all(&cfg, &|_| {});
    assert_eq!(runs.runs.len(), 5);
    for r in &runs.runs {
        assert!(
            r.run.completed(),
            "{}°: {:?}",
            r.case.angle_deg,
            r.run.failure
        );
    }
    let control = runs.control().expect("the control ran");
    assert_eq!(control.penetrations, 0);
    assert!(control.pressure_error < 0.01, "{}", control.pressure_error);
    // measured: 1.3e-6 against 2.2e-3 … 4.2e-3
    for r in runs.inclined() {
        assert!(
            control.peak_kinetic < 1e-2 * r.peak_kinetic,
            "{}° moves no more than the control: {} against {}",
            r.case.angle_deg,
            r.peak_kinetic,
            control.peak_kinetic
        );
    }
    let g = InclinedTanks::gates(&cfg, &runs);
    insta::assert_json_snapshot!("inclined_tanks_quick_verdicts", verdicts(&g));
}
