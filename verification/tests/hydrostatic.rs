//! The hydrostatic-column study at its quick resolutions (H/dx = 20, 40) over the first 0.5 s:
//! the column initialised by eq. 17 between dummy walls must hold the exact profile (the gates
//! of the study) that long, and a rounded summary is pinned; between the paper's particle walls
//! it must at least hold.
//!
//! The runs use the recommended scheme with the wall clearance constraint off. The full verdict
//! — to 1 s at H/dx = 20, 40, 80 and a 50 000-step long run gated at t = 10 s (250 000 steps
//! with `--full`, whose second half is gated too), beside the
//! paper's unstabilised scheme — is `galsph report hydrostatic` (reports/hydrostatic/README.md).

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::walls::WallTreatment;
use galsph_verify::cases::hydrostatic::ColumnCase;
use galsph_verify::report::{failing_gates, verdicts, Level};
use galsph_verify::studies::hydrostatic::{gates, run_column, Config};
use std::collections::BTreeMap;

#[test]
fn column_holds_the_hydrostatic_profile_for_half_a_second() {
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
    let g = gates(
        &conv,
        None,
        (cfg.long_gate_time, cfg.long_growth_gate()),
        &[],
        cfg.approximations_time,
    );
    let failing = failing_gates(&g);
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    for r in &conv {
        let m = r.history.last().unwrap();
        let res = r.case.resolution;
        // At rest |v| ≈ 0, so Δt is the Courant limit CFL·h / max c: at least T c₀/(CFL h)
        // steps, and at most that times c(ρ_floor)/c₀ = (ρ_floor/ρ₀)^{(γ−1)/2}, with
        // ρ_floor/ρ₀ = (1 + ρ₀gH/κ)^{1/γ} (eq. 17) — 1.029 for this column (ρ₀gH/κ = 0.070).
        let h = r.case.dx() * galsph_verify::cases::h_over_dx(r.case.kernel, r.case.approximation);
        let lower = cfg.end_time * r.case.c0 / (galsph::scene::defaults::CFL * h);
        let gamma = galsph::scene::defaults::GAMMA;
        let kappa = r.case.rho0 * r.case.c0 * r.case.c0 / gamma;
        let rho_floor = (1.0 + r.case.rho0 * r.case.g * r.case.depth / kappa).powf(1.0 / gamma);
        let upper = lower * rho_floor.powf(0.5 * (gamma - 1.0)) + 2.0;
        let steps = r.run.steps as f64;
        assert!(
            lower.floor() <= steps && steps <= upper,
            "H/dx = {res}: {steps} steps, expected {lower:.0} … {upper:.0}"
        );
        // the bottom pressure carries the weight of the column: the extrapolation of the
        // lowest row to z = 0 is first order in dx (its rows are one-sided), so within dx/H
        let dx_over_h = r.case.dx() / r.case.depth;
        assert!(
            (m.bottom_pressure_ratio - 1.0).abs() <= dx_over_h,
            "H/dx = {res}: bottom p / (W/L) = {}",
            m.bottom_pressure_ratio
        );
    }
    // the particle count is (H/dx)·(L/dx), exactly, and the verdicts do not move
    let particles: BTreeMap<String, usize> = conv
        .iter()
        .map(|r| (format!("H/dx {}", r.case.resolution), r.run.particles))
        .collect();
    for r in &conv {
        assert_eq!(r.run.particles, r.case.resolution * r.case.resolution);
    }
    insta::assert_json_snapshot!("hydrostatic_quick_verdicts", (verdicts(&g), particles));
}

/// The uniform-pressure patch test: away from the walls the domain term alone balances a
/// uniform pressure, to round-off (measured 2e-15 p/(ρ dx) at side/dx = 20 and 40; each term of
/// the sum is of order p/(ρ dx) and a row has about 30, so 1e3·ε bounds it). Next to the walls
/// the residual is small but not zero (≈ 5e-3 with dummy walls, 5.6e-3 and 3.6e-3 with the
/// corrected particle walls): the bounds are relative to the eq. 33 boundary term alone (the
/// particle walls with their correction switched off, 0.12–0.15): the dummy walls must remove
/// at least 90 % of that residual, and the corrected particle walls must come within twice the
/// dummy walls' residual.
#[test]
fn uniform_pressure_gives_no_interior_force() {
    use galsph_verify::cases::uniform_pressure::patch_residual;
    for res in [20, 40] {
        for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let run = |walls, correction| {
                patch_residual(res, ApproxKind::MlsLinear, kernel, walls, correction)
            };
            let dummy = run(WallTreatment::Dummy, true);
            let particle = run(WallTreatment::Particle, true);
            let eq33_alone = run(WallTreatment::Particle, false);
            for r in [&dummy, &particle, &eq33_alone] {
                assert!(r.interior <= 1e3 * f64::EPSILON, "{r:?}");
            }
            assert!(
                dummy.near_wall.is_finite() && dummy.near_wall <= 0.1 * eq33_alone.near_wall,
                "{dummy:?} against {eq33_alone:?}"
            );
            assert!(
                particle.near_wall <= 2.0 * dummy.near_wall,
                "{particle:?} against {dummy:?}"
            );
        }
    }
}

/// The paper's particle walls, with the boundary-consistency correction of the force pass, hold
/// the column too (linear MLS, both kernels, H/dx = 20 and 40, 0.5 s): no blow-up, no
/// penetration, and the pressure within 15 % (L2) of the exact profile — a stability guard, not
/// an accuracy claim. Measured: 5.8 % and 3.6 % (cubic spline, H/dx = 20, 40), 5.8 % and 3.0 %
/// (Wendland C2); dummy walls 0.35 % and 0.14 %. Before the correction every particle-wall column
/// blew up within 0.4 s.
#[test]
fn particle_walls_hold_the_column_for_half_a_second() {
    let cfg = Config::for_level(Level::Quick);
    for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
        for &res in &cfg.resolutions {
            let case =
                ColumnCase::standard(res, ApproxKind::MlsLinear, kernel, WallTreatment::Particle);
            let r = run_column(&case, cfg.end_time, None, 10);
            let m = r.history.last().unwrap();
            assert!(
                r.run.completed(),
                "{kernel:?} H/dx = {res}: {:?}",
                r.run.failure
            );
            assert_eq!(r.max_penetrations, 0, "{kernel:?} H/dx = {res}");
            assert_eq!(
                r.run.counters.penetrations, 0,
                "{kernel:?} H/dx = {res}: behind a wall before the clearance constraint"
            );
            assert!(m.l2_pressure <= 0.15, "{kernel:?} H/dx = {res}: {m:?}");
        }
    }
}
