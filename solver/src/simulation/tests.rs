//! Invariances of the step: the classic-SPH passes that form shape functions from per-pair
//! kernel values give the bits of the stored shape functions they replace, and the neighbour
//! skin changes nothing but round-off.

use crate::approx::{ApproxKind, WeightingKind};
use crate::scene::{FluidRegion, MaterialSection, MethodSection, RunSection, Scene};
use crate::walls::WallTreatment;

/// `scene` with the given approximation and weighting, wall treatment and viscosity μ (Pa·s).
fn variant(
    scene: &Scene,
    approximation: ApproxKind,
    weighting: WeightingKind,
    walls: WallTreatment,
    mu: f64,
) -> Scene {
    let mut s = scene.clone();
    s.method.approximation = approximation;
    s.method.weighting = weighting;
    s.method.walls = walls;
    s.material.mu = Some(mu);
    s
}

/// The example hydrostatic column, and the example wall impact with its block moved next to the
/// wall so that it hits within a few hundred steps.
fn column_and_impact() -> (Scene, Scene) {
    let column = Scene::from_toml(include_str!("../../../scenes/hydrostatic.toml")).unwrap();
    let mut impact = Scene::from_toml(include_str!("../../../scenes/wall_impact.toml")).unwrap();
    let block = &mut impact.fluids[0];
    assert_eq!((block.min, block.max), (Some([0.1, 0.4]), Some([0.3, 0.6])));
    (block.min, block.max) = (Some([0.02, 0.4]), Some([0.22, 0.6]));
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
    use ApproxKind::ClassicSph;
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        for mu in [0.0, 1.0e-3] {
            same_bits(
                &variant(&column, ClassicSph, WeightingKind::Kernel, walls, mu),
                60,
            );
            same_bits(
                &variant(&impact, ClassicSph, WeightingKind::Kernel, walls, mu),
                200,
            );
        }
    }
}

/// The neighbour skin is a performance parameter: the rows carry extra candidates with exactly
/// zero shape functions, so a different skin may change only the order of the sums, never what
/// is summed. (The dummy layers' depth and the particle-wall correction once followed it.)
#[test]
fn the_neighbour_skin_changes_nothing_but_round_off() {
    let (column, impact) = column_and_impact();
    for walls in [WallTreatment::Dummy, WallTreatment::Particle] {
        // the default surface region of the shift (Sun et al.'s two spacings) and one spacing
        for (scene, steps, region) in [
            (&column, 100, 1.0),
            (&impact, 300, 1.0),
            (&impact, 300, 2.0),
        ] {
            let mut scene = variant(
                scene,
                ApproxKind::MlsLinear,
                WeightingKind::Volume,
                walls,
                1.0e-3,
            );
            scene.method.shifting_region = region;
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
            assert!(
                dpos <= tol * dx,
                "{walls:?}, region {region}: positions differ by {dpos:e} m"
            );
            assert!(
                drho <= tol * a.params.material.rho0,
                "{walls:?}: densities differ by {drho:e} kg/m³"
            );
        }
    }
}

/// The internal force of eq. 32 with a uniform pressure vanishes in the interior: for every
/// approximation that reproduces constants, Σ_k ∇N_i(x_k) V_k = 0 away from the surface, so
/// a_i = p Σ_k ∇N_i(x_k) V_k / M_i is round-off there. A free-floating square at uniform
/// density ρ > ρ₀ (no gravity, no walls), one zero-length step, the largest |a_i| over the
/// nodes more than two support radii inside, in units of p/(ρ dx); each term of the sum is of
/// that size and a row has about 30 of them, so 1e3·ε bounds the round-off.
#[test]
fn a_uniform_pressure_gives_no_internal_force_in_the_interior() {
    let (side, dx) = (1.0, 0.025);
    for approximation in [
        ApproxKind::MlsLinear,
        ApproxKind::CorrectedSph,
        ApproxKind::MlsQuadratic,
    ] {
        let method = MethodSection {
            approximation,
            h_over_dx: if approximation == ApproxKind::MlsQuadratic {
                1.6
            } else {
                1.3
            },
            ..MethodSection::new(dx)
        };
        let scene = Scene::new(
            RunSection::new(1.0, 1.0),
            method,
            MaterialSection::new(1000.0, 30.0, 0.0),
        )
        .with_gravity([0.0, 0.0])
        .with_fluid(FluidRegion::rectangle([0.0, 0.0], [side, side]));
        let mut sim = scene.build().expect("builds");
        let p = 1.0e4;
        let rho = sim.params.material.density(p).expect("p > −κ");
        sim.rho.iter_mut().for_each(|r| *r = rho);
        let acc = sim.accelerations().expect("a zero-length step");
        let reach = 2.0 * sim.params.variant.kernel.support() * sim.params.h;
        let (mut interior, mut surface) = (0.0f64, 0.0f64);
        for (a, x) in acc.iter().zip(&sim.pos[..sim.n_fluid]) {
            let gap = x.x.min(x.y).min(side - x.x).min(side - x.y);
            let r = a.norm() / (p / (rho * dx));
            if gap > reach {
                interior = interior.max(r);
            } else {
                surface = surface.max(r);
            }
        }
        assert!(
            interior <= 1e3 * f64::EPSILON,
            "{approximation:?}: interior residual {interior:e} p/(ρ dx)"
        );
        // the free surface, where Σ_k ∇N_i(x_k) V_k = ∮ N_i n dΓ ≠ 0, does feel it: the test
        // looks at the right nodes
        assert!(
            surface > 1e-3,
            "{approximation:?}: surface residual {surface:e}"
        );
    }
}
