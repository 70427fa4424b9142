//! The mass-matrix study at its quick resolutions (the periodic box at L/dx = 16 … 128, mode
//! n = 2, and modes 1, 2, 4 at L/dx = 64): every gate is evaluated or reported, its verdict
//! pinned; the lumped MLS runs complete and their measured phase error is the lattice
//! analysis's to a thousandth of itself, an exact check of the operators the analysis reads.

use galsph::mass::MassTreatment;
use galsph_verify::report::{verdicts, Level};
use galsph_verify::studies::mass_matrix::MassMatrix;
use galsph_verify::studies::Study;

#[test]
fn mass_matrix_gates_are_evaluated_and_their_verdicts_are_pinned() {
    let cfg = MassMatrix::config(Level::Quick);
    let runs = MassMatrix::run_all(&cfg, &|_| {});
    let lumped: Vec<_> = runs
        .runs
        .iter()
        .filter(|r| {
            r.variant.mass == MassTreatment::Lumped
                && !r.variant.walls
                && !r.variant.recommended
                && r.variant.approximation == galsph::approx::ApproxKind::MlsLinear
        })
        .collect();
    assert_eq!(lumped.len(), cfg.cells.len() + cfg.modes.len() - 1);
    for r in &lumped {
        let o = r.oscillation.expect("the lumped periodic box oscillates");
        let rel = (o.phase_error - o.predicted_phase_error).abs() / o.predicted_phase_error.abs();
        assert!(rel < 1e-3, "L/dx = {}, n = {}: {o:?}", r.cells, r.mode);
        // the paper's scheme is inviscid and adds no dissipation: the mode keeps its amplitude
        assert!(o.damping.abs() < 1e-3, "{o:?}");
    }
    for sp in &runs.spectra {
        let e = &sp.eigenvalues;
        // m is positive definite and bounded by the lumped masses (m ≤ M in the mean)
        assert!(
            !e.is_empty() && e[0] > 0.0 && e[e.len() - 1] < 1.5,
            "{sp:?}"
        );
    }
    let g = MassMatrix::gates(&cfg, &runs);
    insta::assert_json_snapshot!("mass_matrix_quick_verdicts", verdicts(&g));
}
