//! The hydrostatic-column study at its quick resolutions (H/dx = 20, 40) over the first 0.5 s:
//! the column initialised by eq. 17 between dummy walls must hold the exact profile (the gates
//! of the study) that long, and a rounded summary is pinned; between the paper's particle walls
//! it must at least hold.
//!
//! The runs use the study's stabilised configuration (Monaghan's artificial viscosity α = 0.1).
//! The full verdict — to 1 s at H/dx = 20, 40, 80 and a 50 000-step long run, beside the
//! paper's unstabilised scheme — is `galsph report hydrostatic` (reports/hydrostatic/README.md).

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::walls::WallTreatment;
use galsph_verify::cases::hydrostatic::ColumnCase;
use galsph_verify::report::{failing_gates, round_sig, Level};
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
    let failing = failing_gates(&gates(&conv, None));
    assert!(failing.is_empty(), "failing gates:\n{}", failing.join("\n"));
    let summary: BTreeMap<String, BTreeMap<&str, f64>> = conv
        .iter()
        .map(|r| {
            let m = r.history.last().unwrap();
            let mut v = BTreeMap::new();
            v.insert("l2_pressure", round_sig(m.l2_pressure, 2));
            v.insert(
                "bottom_pressure_ratio",
                round_sig(m.bottom_pressure_ratio, 3),
            );
            v.insert("steps", r.run.steps as f64);
            (format!("H/dx {}", r.case.resolution), v)
        })
        .collect();
    insta::assert_json_snapshot!("hydrostatic_quick", summary);
}

/// The uniform-pressure patch test: away from the walls the domain term alone balances a
/// uniform pressure, to round-off (measured 2e-15 p/(ρ dx) at side/dx = 20 and 40). Next to the
/// walls the residual is small but not zero: ≈ 5e-3 with dummy walls, and with particle walls,
/// once the force of the nodes whose rows hold wall nodes is corrected for the boundary
/// quadrature, 5.6e-3 (cubic spline) and 3.6e-3 (Wendland C2), where the eq. 33 term alone left
/// 0.12 and 0.15. Gate: particle walls within twice the dummy walls' residual.
#[test]
fn uniform_pressure_gives_no_interior_force() {
    use galsph_verify::cases::uniform_pressure::patch_residual;
    for res in [20, 40] {
        for kernel in [KernelKind::CubicSpline, KernelKind::WendlandC2] {
            let run = |walls| patch_residual(res, ApproxKind::MlsLinear, kernel, walls, true);
            let (dummy, particle) = (run(WallTreatment::Dummy), run(WallTreatment::Particle));
            for r in [&dummy, &particle] {
                assert!(r.interior <= 1e3 * f64::EPSILON, "{r:?}");
            }
            assert!(
                dummy.near_wall.is_finite() && dummy.near_wall < 0.05,
                "{dummy:?}"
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
            assert!(m.l2_pressure <= 0.15, "{kernel:?} H/dx = {res}: {m:?}");
        }
    }
}
