//! The classic-SPH passes that evaluate the kernel estimate from per-pair kernel values must
//! give the bits of the stored shape functions they replace.

use crate::scene::Scene;

/// `scene` with classic SPH, the given wall treatment and viscosity μ (Pa·s).
fn classic(scene: &str, walls: &str, mu: f64) -> Scene {
    let mut v: toml::Table = scene.parse().expect("scene is TOML");
    let method = v["method"].as_table_mut().expect("[method]");
    method.insert("approximation".into(), "classic_sph".into());
    method.insert("walls".into(), walls.into());
    v["material"]
        .as_table_mut()
        .expect("[material]")
        .insert("mu".into(), mu.into());
    Scene::from_toml(&toml::to_string(&v).expect("TOML")).expect("valid scene")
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
    let column = include_str!("../../../scenes/hydrostatic.toml");
    // the impact scene with the block moved next to the wall, so that it hits within the run
    let impact = include_str!("../../../scenes/wall_impact.toml")
        .replace("min = [0.1, 0.4]", "min = [0.02, 0.4]")
        .replace("max = [0.3, 0.6]", "max = [0.22, 0.6]");
    for walls in ["dummy", "particle"] {
        for mu in [0.0, 1.0e-3] {
            same_bits(&classic(column, walls, mu), 60);
            same_bits(&classic(&impact, walls, mu), 200);
        }
    }
}
