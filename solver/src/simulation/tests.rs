//! Invariances of the step: the classic-SPH passes that form shape functions from per-pair
//! kernel values give the bits of the stored shape functions they replace, and the neighbour
//! skin changes nothing but round-off.

use crate::scene::Scene;

/// `scene` with the given approximation and weighting, wall treatment and viscosity μ (Pa·s).
fn variant(scene: &str, approximation: &str, weighting: &str, walls: &str, mu: f64) -> Scene {
    let mut v: toml::Table = scene.parse().expect("scene is TOML");
    let method = v["method"].as_table_mut().expect("[method]");
    method.insert("approximation".into(), approximation.into());
    method.insert("weighting".into(), weighting.into());
    method.insert("walls".into(), walls.into());
    v["material"]
        .as_table_mut()
        .expect("[material]")
        .insert("mu".into(), mu.into());
    Scene::from_toml(&toml::to_string(&v).expect("TOML")).expect("valid scene")
}

/// The example hydrostatic column, and the example wall impact with its block moved next to the
/// wall so that it hits within a few hundred steps.
fn column_and_impact() -> (String, String) {
    let column = include_str!("../../../scenes/hydrostatic.toml").to_string();
    let impact = include_str!("../../../scenes/wall_impact.toml")
        .replace("min = [0.1, 0.4]", "min = [0.02, 0.4]")
        .replace("max = [0.3, 0.6]", "max = [0.22, 0.6]");
    (column, impact)
}

/// Runs `steps` steps with the kernel values per pair and with stored shape functions and
/// checks that positions, velocities and densities agree bitwise (or that both fail alike).
fn same_bits(scene: &Scene, steps: usize) {
    let mut fast = scene.build().expect("builds");
    let mut stored = scene.build().expect("builds");
    stored.store_shape_functions();
    for step in 0..steps {
        let (a, b) = (fast.step(), stored.step());
        assert_eq!(a, b, "step {step}: outcomes differ");
        if a.is_err() {
            break;
        }
    }
    assert!(fast.steps > 0);
    assert_eq!(fast.pos, stored.pos, "positions");
    assert_eq!(fast.vel, stored.vel, "velocities");
    assert_eq!(fast.rho, stored.rho, "densities");
}

#[test]
fn classic_sph_kernel_values_give_the_bits_of_stored_shape_functions() {
    let (column, impact) = column_and_impact();
    for walls in ["dummy", "particle"] {
        for mu in [0.0, 1.0e-3] {
            same_bits(&variant(&column, "classic_sph", "kernel", walls, mu), 60);
            same_bits(&variant(&impact, "classic_sph", "kernel", walls, mu), 200);
        }
    }
}

/// The neighbour skin is a performance parameter: the rows carry extra candidates with exactly
/// zero shape functions, so a different skin may change only the order of the sums, never what
/// is summed. (The dummy layers' depth and the particle-wall correction once followed it.)
#[test]
fn the_neighbour_skin_changes_nothing_but_round_off() {
    let (column, impact) = column_and_impact();
    for walls in ["dummy", "particle"] {
        for (scene, steps) in [(&column, 100), (&impact, 300)] {
            let scene = variant(scene, "mls_linear", "volume", walls, 1.0e-3);
            let mut a = scene.build().expect("builds");
            let mut b = scene.build().expect("builds");
            b.set_skin(0.25);
            for _ in 0..steps {
                a.step().expect("step");
                b.step().expect("step");
            }
            // the wider skin lists more candidates
            assert!(a.neighbours().pairs() < b.neighbours().pairs());
            let dx = scene.method.dx;
            let dpos = a
                .pos
                .iter()
                .zip(&b.pos)
                .map(|(p, q)| (p - q).norm())
                .fold(0.0, f64::max);
            let drho = a
                .rho
                .iter()
                .zip(&b.rho)
                .map(|(p, q)| (p - q).abs())
                .fold(0.0, f64::max);
            // round-off of the reordered sums, growing at most linearly over the steps
            // (measured: ≤ 4e-14 dx and 2e-15 ρ₀; a correction that followed the skin moved
            // the particle-wall column by 8e-3 dx and the impact by 1.5e-8 dx)
            let tol = 1e3 * f64::EPSILON * steps as f64;
            assert!(dpos <= tol * dx, "{walls}: positions differ by {dpos:e} m");
            assert!(
                drho <= tol * a.params.material.rho0,
                "{walls}: densities differ by {drho:e} kg/m³"
            );
        }
    }
}
