//! The Galerkin step: conservation of linear and angular momentum by the linearly complete
//! internal forces, rest states, and bitwise determinism across thread counts.

use galsph::approx::{ApproxKind, WeightingKind};
use galsph::mass::MassTreatment;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene, WallSpec,
};
use galsph::simulation::Simulation;
use galsph::walls::{Side, Slip, WallTreatment, WallVelocities};
use galsph::Vector;

/// A viscous elliptical patch without gravity or walls, moving with a uniform velocity plus a
/// linear field.
fn drop_scene(approximation: ApproxKind, weighting: WeightingKind) -> Scene {
    let method = MethodSection {
        h_over_dx: if approximation == ApproxKind::MlsQuadratic {
            1.6
        } else {
            1.3
        },
        approximation,
        weighting,
        ..MethodSection::new(0.1)
    };
    Scene::new(
        RunSection::new(1.0, 0.1),
        method,
        MaterialSection::new(1000.0, 100.0, 0.05),
    )
    .with_gravity([0.0, 0.0])
    .with_fluid(FluidRegion {
        velocity: [0.3, -0.2],
        velocity_gradient: [[-2.0, 1.0], [0.5, 2.0]],
        ..FluidRegion::ellipse([0.1, -0.2], [1.0, 0.7])
    })
}

/// The same patch at rest.
fn drop_at_rest() -> Scene {
    let mut s = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
    s.fluids[0].velocity = [0.0; 2];
    s.fluids[0].velocity_gradient = [[0.0; 2]; 2];
    s
}

/// Σ_i M_i a_i = Σ_k σ_k V_k Σ_i ∇N_i(x_k) = 0 because Σ_i ∇N_i = 0 (eq. 32): the internal
/// forces conserve linear momentum to round-off, without walls or gravity. With a complete
/// linear basis also Σ_i x_i ⊗ ∇N_i(x_k) = I, so the torque of a symmetric stress,
/// Σ_i x_i × f_i = −Σ_k V_k ε:(σ_k Σ_i ∇N_i(x_k) ⊗ x_i) = −Σ_k V_k ε:σ_k, vanishes: angular
/// momentum is conserved to round-off too. The viscous stress and the hourglass control
/// (central pair forces) are on; the density field is perturbed so that the pressure is far
/// from uniform.
#[test]
fn linearly_complete_internal_forces_conserve_linear_and_angular_momentum() {
    use ApproxKind::*;
    use WeightingKind::*;
    for (approx, weighting) in [
        (MlsLinear, Kernel),
        (MlsLinear, Volume),
        (MlsQuadratic, Volume),
        (CorrectedSph, Volume),
    ] {
        let scene = drop_scene(approx, weighting);
        assert!(scene.method.stabilisers().hourglass.is_some() && scene.material.mu > Some(0.0));
        let (linear, angular) = force_and_torque_over_round_off(scene);
        assert!(
            linear < 1.0,
            "{approx:?}/{weighting:?}: Σ f is {linear} of round-off"
        );
        assert!(
            angular < 1.0,
            "{approx:?}/{weighting:?}: Σ x × f is {angular} of round-off"
        );
    }
}

/// |Σ_i M_i a_i| and |Σ_i x_i × M_i a_i| at t = 0 of `scene` with its densities perturbed (so
/// that the pressure is far from uniform), each over its round-off bound, 64 ε √N times the sum
/// of the magnitudes of its terms: below 1 means conserved to round-off.
fn force_and_torque_over_round_off(scene: Scene) -> (f64, f64) {
    let mut sim = scene.build().unwrap();
    for i in 0..sim.n_fluid {
        let x = sim.pos[i];
        sim.rho[i] *= 1.0 + 0.01 * (3.0 * x.x).sin() * (2.0 * x.y).cos();
    }
    let acc = sim.accelerations().unwrap();
    let (mut total, mut scale, mut torque, mut torque_scale) =
        (Vector::<2>::zeros(), 0.0, 0.0, 0.0);
    for (i, a) in acc.iter().enumerate() {
        let f = a * sim.mass[i];
        total += f;
        scale += f.norm();
        torque += sim.pos[i].perp(&f);
        torque_scale += sim.pos[i].norm() * f.norm();
    }
    assert!(scale > 0.0 && torque_scale > 0.0);
    let roots = 64.0 * f64::EPSILON * (sim.n_fluid as f64).sqrt();
    (
        total.norm() / (roots * scale),
        torque.abs() / (roots * torque_scale),
    )
}

/// The linear bulk viscosity p_b = −b ρ c h ∇·v acts on the divergence alone: a
/// divergence-free linear field (the drop's, tr l = 0), which linear MLS reproduces, feels it
/// only to round-off, while a uniform expansion does feel it; and, isotropic like the pressure,
/// it keeps the Galerkin forces' linear and angular momentum to round-off.
#[test]
fn the_bulk_viscosity_acts_on_the_divergence_only_and_conserves_momentum() {
    let with = |b: f64, gradient: [[f64; 2]; 2]| {
        let mut scene = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
        scene.method.bulk_viscosity = Some(b);
        scene.fluids[0].velocity_gradient = gradient;
        scene
    };
    let accelerations = |scene: Scene| scene.build().unwrap().accelerations().unwrap();
    let largest_change = |b: f64, gradient| {
        let (on, off) = (
            accelerations(with(b, gradient)),
            accelerations(with(0.0, gradient)),
        );
        on.iter()
            .zip(&off)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max)
    };
    let shear = [[-2.0, 1.0], [0.5, 2.0]];
    let expansion = [[2.0, 0.0], [0.0, 2.0]];
    let (divergence_free, expanding) = (largest_change(0.5, shear), largest_change(0.5, expansion));
    // the expansion's bulk pressure is b ρ c h |∇·v| at every node; the shear's is that times
    // the relative round-off of its divergence, a few ε per row term (about 20 of them), and
    // the forces carry both alike
    assert!(expanding > 0.0);
    assert!(
        divergence_free <= 1e3 * f64::EPSILON * expanding,
        "a divergence-free field moved by {divergence_free:e}, the expansion by {expanding:e}"
    );
    let (linear, angular) = force_and_torque_over_round_off(with(0.5, expansion));
    assert!(linear < 1.0, "Σ f is {linear} of round-off");
    assert!(angular < 1.0, "Σ x × f is {angular} of round-off");
}

/// The bulk viscosity is a viscosity to the time step: ν_b = b c h joins the viscous limit
/// C_ν h²/ν, which binds past b = C_ν/CFL. At b = 2 and CFL 0.2 the first step is
/// C_ν h/(b (c + |v|)) against the Courant step 0.2 h/(c + |v|): their ratio C_ν/(0.2 b) =
/// 0.3125, less the drop's own ν = 5e-5 m²/s, about 2e-6 of b c h.
#[test]
fn the_bulk_viscosity_limits_the_time_step_as_a_viscosity() {
    let first_step = |b: f64| {
        let mut scene = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
        scene.method.bulk_viscosity = Some(b);
        let mut sim = scene.build().unwrap();
        sim.step().unwrap();
        sim.dt_prev
    };
    let (plain, bulk) = (first_step(0.0), first_step(2.0));
    let expected = galsph::simulation::C_VISCOUS / (0.2 * 2.0);
    assert!(
        (bulk / plain / expected - 1.0).abs() < 1e-4,
        "Δt {plain:e} s without, {bulk:e} s with b = 2: ratio {} against {expected}",
        bulk / plain
    );
}

/// Classic SPH's symmetric form (`symmetric_sph`): its pair terms m_i m_j (σ_i/ρ_i² + σ_j/ρ_j²)
/// ∇_i W_ij are antisymmetric, so the forces conserve linear momentum to round-off, viscous or
/// not; inviscid they are central (along x_ij), so they conserve angular momentum as well. The
/// Galerkin form with the same kernel estimate (`classic_sph`) does neither (checked, so that
/// the test can tell the two apart).
#[test]
fn the_symmetric_sph_form_conserves_momentum() {
    let forces = |approx: ApproxKind, mu: f64| {
        let mut scene = drop_scene(approx, WeightingKind::Volume);
        scene.material.mu = Some(mu);
        scene.method.hourglass = Some(0.0);
        force_and_torque_over_round_off(scene)
    };
    let (linear, _) = forces(ApproxKind::SymmetricSph, 0.05);
    assert!(
        linear < 1.0,
        "viscous: Σ f is {linear} of its round-off bound"
    );
    let (linear, angular) = forces(ApproxKind::SymmetricSph, 0.0);
    assert!(
        linear < 1.0 && angular < 1.0,
        "inviscid: {linear}, {angular}"
    );
    let (linear, angular) = forces(ApproxKind::ClassicSph, 0.0);
    assert!(
        linear > 1e3 && angular > 1e3,
        "classic_sph: {linear}, {angular}"
    );
}

/// Over steps the angular momentum drifts only by the position update of eq. 36, which moves
/// the particles with the interpolated velocity v̂ instead of v (Σ M v̂ × v ≠ 0): 1.1e-7 of
/// Σ M|x||v| in 50 steps of this patch, with the recommended stabilisers and without the
/// shift. The shift, which would change it by 2.9e-4 here, takes its change off with a rigid
/// rotation, so the drift with it is the same size, not bitwise the same (the particles are
/// elsewhere).
#[test]
fn angular_momentum_drifts_only_by_the_interpolated_position_update() {
    let run = |shifting: f64| {
        let mut scene = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
        scene.method.shifting = Some(shifting);
        let mut sim = scene.build().unwrap();
        let l0 = sim.diagnostics().angular_momentum;
        let scale: f64 = (0..sim.n_fluid)
            .map(|i| sim.mass[i] * sim.pos[i].norm() * sim.vel[i].norm())
            .sum();
        for _ in 0..50 {
            sim.step().unwrap();
        }
        (sim.diagnostics().angular_momentum - l0).abs() / scale
    };
    let (without, with) = (run(0.0), run(4.0));
    assert!(without < 1e-6, "drift {without} without the shift");
    assert!(
        with < 2.0 * without.max(1e3 * f64::EPSILON),
        "drift {with} with the shift, {without} without"
    );
}

/// Over steps, with the artificial-viscosity pair term on as well (its pair forces cancel).
#[test]
fn momentum_stays_constant_over_steps() {
    let mut scene = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
    scene.method.artificial_viscosity = 0.1;
    let mut sim = scene.build().unwrap();
    let p0 = sim.diagnostics().momentum;
    let scale: f64 = (0..sim.n_fluid)
        .map(|i| sim.mass[i] * sim.vel[i].norm())
        .sum();
    for _ in 0..50 {
        sim.step().unwrap();
    }
    let p1 = sim.diagnostics().momentum;
    let drift = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt();
    assert!(
        drift < 1e3 * f64::EPSILON * scale,
        "momentum drift {drift} of {scale}"
    );
}

#[test]
fn fluid_at_rest_without_gravity_stays_at_rest() {
    let mut sim = drop_at_rest().build().unwrap();
    let x0 = sim.pos.clone();
    for _ in 0..100 {
        sim.step().unwrap();
    }
    assert_eq!(sim.pos, x0);
    assert!(sim.vel.iter().all(|v| *v == Vector::<2>::zeros()));
    assert!(sim.rho[..sim.n_fluid].iter().all(|&r| r == 1000.0));
}

fn tank(walls: WallTreatment, approximation: ApproxKind) -> Simulation {
    tank_with_mass(walls, approximation, MassTreatment::Lumped)
}

fn tank_with_mass(
    walls: WallTreatment,
    approximation: ApproxKind,
    mass: MassTreatment,
) -> Simulation {
    let method = MethodSection {
        approximation,
        walls,
        artificial_viscosity: 0.1,
        hourglass: Some(0.1),
        shifting: Some(4.0),
        density_diffusion: Some(0.1),
        // the consistent mass blows up with the cubic spline (reports/mass_matrix)
        kernel: if mass == MassTreatment::Lumped {
            galsph::kernel::KernelKind::CubicSpline
        } else {
            galsph::kernel::KernelKind::WendlandC2
        },
        ..MethodSection::new(0.02)
    }
    .with_mass(mass);
    Scene::new(
        RunSection::new(1.0, 0.1),
        method,
        MaterialSection::preset("water_20c", 20.0),
    )
    .with_fluid(FluidRegion::rectangle([0.0, 0.0], [0.4, 0.6]))
    .with_wall(WallSpec::polyline(
        vec![[0.0, 1.0], [0.0, 0.0], [1.2, 0.0], [1.2, 1.0]],
        Side::Left,
    ))
    .build()
    .unwrap()
}

/// The width and depth of [`open_column`]'s water (m).
const OPEN_COLUMN: (f64, f64) = (1.0, 1.0);

/// A column of water [`OPEN_COLUMN`] in eq. 17's state in an open tank as wide as it, whose
/// walls reach 1.5 times its depth, with the wall condition `slip`.
fn open_column(
    run: RunSection,
    method: MethodSection,
    material: MaterialSection,
    slip: Slip,
) -> Scene {
    let (w, h) = OPEN_COLUMN;
    Scene::new(run, method, material)
        .with_fluid(FluidRegion {
            surface_level: Some(h),
            ..FluidRegion::rectangle([0.0, 0.0], [w, h])
        })
        .with_wall(
            WallSpec::polyline(
                vec![[0.0, 1.5 * h], [0.0, 0.0], [w, 0.0], [w, 1.5 * h]],
                Side::Left,
            )
            .with_slip(slip),
        )
}

/// `f` run in a rayon pool of `threads` threads.
fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Both wall treatments (the particle walls with their boundary-quadrature correction), viscous,
/// with the three pair stabilisers (artificial viscosity, hourglass control, density
/// diffusion), linear MLS and classic SPH (whose passes form the kernel estimate from per-pair
/// kernel values), 600 fluid particles: several row blocks ([`galsph::par::ROW_BLOCK`]) per pass, so that the passes do
/// split between threads.
#[test]
fn one_two_and_three_threads_give_bitwise_identical_states() {
    use ApproxKind::{ClassicSph, MlsLinear};
    use WallTreatment::{Dummy, Particle};
    for (walls, approximation) in [
        (Dummy, MlsLinear),
        (Particle, MlsLinear),
        (Dummy, ClassicSph),
        (Particle, ClassicSph),
    ] {
        let run = |threads| {
            on_threads(threads, || {
                let mut sim = tank(walls, approximation);
                for _ in 0..100 {
                    sim.step().unwrap();
                }
                (sim.pos, sim.vel, sim.rho, sim.time)
            })
        };
        let (a, b, c) = (run(1), run(2), run(3));
        assert!(
            a.0.len() > 4 * galsph::par::ROW_BLOCK,
            "{} nodes",
            a.0.len()
        );
        for o in [b, c] {
            assert!(
                a.0 == o.0 && a.1 == o.1 && a.2 == o.2 && a.3 == o.3,
                "{walls:?} walls, {approximation:?}"
            );
        }
    }
}

/// The consistent mass (sparse Cholesky, whose factorisation runs on one thread; its assembly
/// and residual are parallel gathers) and the mixed mass (CG with block-ordered dot products)
/// give the same bits on one, two and three threads.
#[test]
fn the_mass_solves_give_the_same_bits_for_any_thread_count() {
    for mass in [MassTreatment::Consistent, MassTreatment::Mixed(0.5)] {
        let run = |threads| {
            on_threads(threads, || {
                let mut sim = tank_with_mass(WallTreatment::Dummy, ApproxKind::MlsLinear, mass);
                for _ in 0..20 {
                    sim.step().unwrap();
                }
                let it = sim.counters().cg_iterations;
                (sim.pos, sim.vel, sim.rho, it)
            })
        };
        let (a, b, c) = (run(1), run(2), run(3));
        assert!(a.0.len() > 4 * galsph::par::ROW_BLOCK);
        assert!(a == b && a == c, "{mass:?}");
    }
}

/// Row-sum lumping (eq. 31) with the body force of the same quadrature: a drop at rest with
/// p = 0 (no internal forces) in gravity accelerates at exactly g everywhere, surface included,
/// while the lumped physical masses leave the surface rows off g.
#[test]
fn row_sum_mass_gives_free_fall_exactly() {
    let mut scene = drop_at_rest().with_gravity([0.0, -9.81]);
    scene.fluids[0].initial_density = Some(InitialDensity::Reference);
    let worst = |mass: MassTreatment| {
        let mut scene = scene.clone();
        scene.method = scene.method.clone().with_mass(mass);
        let mut sim = scene.build().unwrap();
        let acc = sim.accelerations().unwrap();
        acc.iter()
            .map(|a| (a - Vector::<2>::new(0.0, -9.81)).norm())
            .fold(0.0, f64::max)
    };
    let (row_sum, lumped) = (worst(MassTreatment::RowSum), worst(MassTreatment::Lumped));
    assert!(
        row_sum <= 64.0 * f64::EPSILON * 9.81,
        "row-sum: |a − g| = {row_sum:e}"
    );
    assert!(lumped > 1e-3 * 9.81, "lumped: |a − g| = {lumped:e}");
}

/// Particle walls take their pressure from the fluid's (eq. 17 for the fluid at rest, the
/// extrapolation of its pressure for the walls): after the first step the floor particles under
/// a column at rest carry ρ₀gH, to within the column's own compressibility (the fluid densities
/// differ from ρ₀ by up to ρ₀gH/κγ, which the extrapolation weights by ρ_f).
#[test]
fn particle_walls_start_with_the_hydrostatic_pressure() {
    let method = MethodSection {
        walls: WallTreatment::Particle,
        ..MethodSection::new(0.05)
    };
    let mut sim = open_column(
        RunSection::new(1.0, 0.1),
        method,
        MaterialSection::new(1000.0, 20.0, 0.0),
        Slip::FreeSlip,
    )
    .build()
    .unwrap();
    sim.step().unwrap();
    let m = sim.params.material;
    let exact = m.rho0 * 9.81 * 1.0;
    let rho_max = sim.rho[..sim.n_fluid].iter().cloned().fold(0.0, f64::max);
    let tol = 2.0 * (rho_max / m.rho0 - 1.0) * exact;
    let p = sim.pressures();
    let floor: Vec<usize> = (sim.n_fluid..sim.pos.len())
        .filter(|&w| sim.pos[w].y == 0.0 && sim.pos[w].x > 0.2 && sim.pos[w].x < 0.8)
        .collect();
    assert!(floor.len() >= 10);
    for w in floor {
        assert!(
            (p[w] - exact).abs() <= tol,
            "floor particle at {}: p = {} Pa",
            sim.pos[w],
            p[w]
        );
    }
}

/// A tank filled to its lid, at rest under gravity (the recommended scheme, dummy walls): with
/// `safeguards.wall_mirrors_tension` the lid's dummies mirror the fluid below them, slight
/// tension included, and the water stays at rest. With the default wall tension floor, which
/// clamps every wall node to p ≥ 0, the lid's dummies take p = 0 where their hydrostatic
/// extrapolation is slightly negative, and the fluid under the lid goes into tension (ρ_min
/// 0.99926 ρ₀ at t = 1.5 s, 0.82 ρ₀ and KE/(M g H) ≈ 0.1 at 3 s): asserted too, so that this
/// test says when the default changes.
#[test]
fn a_tank_full_to_its_lid_stays_at_rest_when_walls_mirror_tension() {
    let (h, w) = (1.0, 1.0);
    let run = |mirror: bool| {
        let mut scene = Scene::new(
            RunSection::new(1.5, 0.1),
            MethodSection::new(0.05),
            MaterialSection::new(1000.0, 31.32, 0.0),
        )
        .with_fluid(FluidRegion {
            initial_density: Some(InitialDensity::Equilibrium),
            ..FluidRegion::rectangle([0.0, 0.0], [w, h])
        })
        .with_wall(
            WallSpec::polyline(
                vec![[0.0, h], [0.0, 0.0], [w, 0.0], [w, h], [0.0, h]],
                Side::Left,
            )
            .with_slip(Slip::FreeSlip),
        );
        scene.safeguards.wall_mirrors_tension = mirror;
        let mut sim = scene.build().unwrap();
        let mut rho_min = f64::INFINITY;
        while sim.time < 1.5 {
            sim.step().unwrap();
            rho_min = rho_min.min(sim.diagnostics().rho_min);
        }
        (rho_min, sim.diagnostics().kinetic)
    };
    let (rho0, mgh) = (1000.0, 1000.0 * w * h * 9.81 * h);
    let (rho_min, kinetic) = run(true);
    assert!(rho_min > rho0 * (1.0 - 1e-4), "ρ_min {rho_min}");
    assert!(kinetic < 1e-6 * mgh, "KE/(M g H) {:e}", kinetic / mgh);
    let (rho_min, _) = run(false);
    assert!(
        rho_min < rho0 * (1.0 - 1e-4),
        "default floor: ρ_min {rho_min}"
    );
}

/// The hydrostatic column of eq. 17 at H/dx = 10 (1 m of water, c₀ = 10√(gH), free-slip dummy
/// walls, the recommended scheme, CFL 0.2) loses kinetic energy from its start-up over 20 s
/// with `method.wall_velocities = "after_kick"` (the default): the mean over the last eighth
/// stays below the mean over the second, with the recommended bulk viscosity and without it
/// (0.47 without it). Without it, with `"step_start"`, the wall nodes' velocities of the step's
/// start, mirrored from v^{k−½} while the fluid's continuity uses v^{k+½}, an acoustic mode of
/// the column grows at a rate that falls as Δt² (the same ratio 9.9): asserted too, so that
/// this test says when the lag stops being a source (the bulk viscosity damps the mode it
/// grows, so it would hide the source).
#[test]
fn a_column_at_rest_does_not_gain_kinetic_energy_with_walls_after_the_kick() {
    let ((w, h), end) = (OPEN_COLUMN, 20.0);
    let run = |wall_velocities: WallVelocities, bulk_viscosity: Option<f64>| {
        let mut sim = open_column(
            RunSection::new(end, 1.0),
            MethodSection {
                wall_velocities,
                bulk_viscosity,
                ..MethodSection::new(0.1)
            },
            MaterialSection::new(1000.0, 31.32, 0.0),
            Slip::FreeSlip,
        )
        .build()
        .unwrap();
        // time-weighted mean kinetic energy over each eighth of the run
        let mut eighths = [0.0; 8];
        while sim.time < end {
            let t0 = sim.time;
            sim.step().unwrap();
            let slot = ((0.5 * (t0 + sim.time) / end * 8.0) as usize).min(7);
            eighths[slot] += sim.diagnostics().kinetic * (sim.time - t0) / (end / 8.0);
        }
        let mgh = 1000.0 * w * h * 9.81 * h;
        [eighths[1], eighths[7]].map(|k| k / mgh)
    };
    for bulk in [None, Some(0.0)] {
        let [second, last] = run(WallVelocities::AfterKick, bulk);
        assert!(
            last <= second,
            "after the kick, b = {bulk:?}, mean KE/(M g H): {second:e} over [2.5, 5] s, \
             {last:e} over [17.5, 20] s"
        );
    }
    let [second, last] = run(WallVelocities::StepStart, Some(0.0));
    assert!(
        last > second,
        "the step's start, b = 0, mean KE/(M g H): {second:e} over [2.5, 5] s, {last:e} over [17.5, 20] s"
    );
}

/// A dummy wall's tangential condition acts through the viscous stress alone: every other pass
/// (the continuity rate, eq. 36, the stabilisers' velocity gradients) reads the dummies'
/// kinematic velocity, the fluid's mirrored in its normal part. So an inviscid column runs to
/// the same bits with no-slip walls as with free-slip ones (with the no-slip mirror in the
/// continuity rate too, the H/dx = 20 column of `scenes/hydrostatic.toml` with no-slip walls
/// reached KE = 1.1e-3 M g H by 40 s against 5.3e-8 with free-slip ones), and with μ > 0 a
/// layer sliding along a no-slip floor loses its momentum to the wall, along a free-slip one
/// keeps it.
#[test]
fn a_dummy_wall_holds_its_tangential_condition_through_the_viscous_stress_alone() {
    let column = |slip: Slip| {
        let mut sim = open_column(
            RunSection::new(1.0, 1.0),
            MethodSection::new(0.1),
            MaterialSection::new(1000.0, 31.32, 0.0),
            slip,
        )
        .build()
        .unwrap();
        for _ in 0..300 {
            sim.step().unwrap();
        }
        (sim.pos, sim.vel, sim.rho)
    };
    let (no_slip, free_slip) = (column(Slip::NoSlip), column(Slip::FreeSlip));
    assert!(
        no_slip == free_slip,
        "an inviscid column differs between no-slip and free-slip walls"
    );
    // a layer 0.2 m × 0.05 m at 1 m/s along a floor, μ = 1 Pa·s, no gravity, 0.05 s: viscous
    // time 0.05² ρ/μ = 2.5 s, so the wall's shear reaches about √(ν t) = 7 mm into it
    let layer = |slip: Slip| {
        let mut sim = Scene::new(
            RunSection::new(0.05, 0.05),
            MethodSection::new(0.005),
            MaterialSection::new(1000.0, 20.0, 1.0),
        )
        .with_gravity([0.0, 0.0])
        .with_fluid(FluidRegion {
            velocity: [1.0, 0.0],
            ..FluidRegion::rectangle([0.0, 0.0], [0.2, 0.05])
        })
        .with_wall(WallSpec::polyline(vec![[-1.0, 0.0], [2.0, 0.0]], Side::Left).with_slip(slip))
        .build()
        .unwrap();
        let momentum = |s: &Simulation| s.diagnostics().momentum[0];
        let start = momentum(&sim);
        while sim.time < 0.05 {
            sim.step().unwrap();
        }
        momentum(&sim) / start
    };
    let (kept_no_slip, kept_free_slip) = (layer(Slip::NoSlip), layer(Slip::FreeSlip));
    // Stokes' first problem: a wall that stops a semi-infinite fluid at U takes the momentum
    // 2 μ U √(t/(π ν)) per unit length by t; over the layer's, against its ρ U L H
    let (mu, rho, t, thickness) = (1.0, 1000.0, 0.05, 0.05);
    let stokes = 2.0 * mu * (t / (std::f64::consts::PI * mu / rho)).sqrt() / (rho * thickness);
    let taken = kept_free_slip - kept_no_slip;
    // the boundary layer is 1.4 dx thick here, so only its size is asserted (measured: 0.96
    // of Stokes' with the dummies' linear continuation of the velocity, 0.69 with Adami et
    // al.'s mirror 2u − ṽ before it; the free-slip floor keeping 0.989)
    assert!(
        (0.5..1.5).contains(&(taken / stokes)),
        "the no-slip floor took {taken} of the momentum beyond the free-slip floor's \
         ({kept_free_slip} kept), Stokes' first problem {stokes}"
    );
}

/// The consistent mass with the cubic spline blows up on the stretching drop (its
/// checkerboard's mass is 2.5e-7 of the lumped one, `reports/mass_matrix/`), and the error
/// that stops the run names method.mass; the mixed mass runs through the same steps.
#[test]
fn a_consistent_mass_blow_up_names_the_mass_matrix() {
    let run = |mass: MassTreatment, steps: u64| {
        let mut scene = drop_scene(ApproxKind::MlsLinear, WeightingKind::Volume);
        scene.method = scene.method.clone().with_mass(mass);
        let mut sim = scene.build().unwrap();
        while sim.steps < steps {
            sim.step()?;
        }
        Ok::<_, galsph::simulation::StepError>(sim.steps)
    };
    let err = run(MassTreatment::Consistent, 3000).expect_err("the consistent mass blows up");
    assert!(err.hint.contains("method.mass"), "{err}");
    assert_eq!(
        run(MassTreatment::Mixed(0.5), err.step).map_err(|e| e.to_string()),
        Ok(err.step)
    );
}

/// A rigid rotation in a circular free-slip tank (`scenes/rotating_tank.toml`, R = 1 m,
/// ω = 1 rad/s, dx = R/20): after a step, the dummies' velocities, which the fluid's passes
/// read, are the rigid rotation ω ẑ × x_w itself with `method.wall_mirror = "curved"`, to an
/// error of order ω dx² / R, while the plain mirror, which carries ṽ from the fluid in front
/// unchanged, is short of it by about ω (d + s̃): a first-order kink in the velocity field at
/// the wall.
#[test]
fn the_curved_mirror_continues_a_rigid_rotation_into_a_circular_wall() {
    use galsph::walls::WallMirror;
    let worst = |mirror: WallMirror| -> f64 {
        let mut scene = Scene::from_toml(include_str!("../../scenes/rotating_tank.toml")).unwrap();
        scene.method.wall_mirror = mirror;
        scene.run.energy_budget = false;
        let mut sim = scene.build().unwrap();
        sim.step().unwrap();
        let nf = sim.n_fluid;
        // the wall nodes that took a velocity from the fluid (the deepest ring may have none)
        (nf..sim.pos.len())
            .filter(|&w| sim.vel[w] != Vector::<2>::zeros())
            .map(|w| {
                let x = sim.pos[w];
                (sim.vel[w] - Vector::<2>::new(-x.y, x.x)).norm()
            })
            .fold(0.0, f64::max)
    };
    let (curved, plain) = (worst(WallMirror::Curved), worst(WallMirror::Plain));
    let dx = 0.05;
    assert!(
        curved < 0.5 * dx * dx && curved < 0.05 * plain,
        "worst |v_w − ω ẑ × x_w| / ωR: curved {curved:e}, plain {plain:e}"
    );
}

/// The hourglass control's accelerations on a free patch at ρ₀ (no pressure, viscosity,
/// gravity or wall: nothing else acts), the paper's scheme with β = 0.5 in `form`, for the
/// velocity field `v(i, x)`, as forces M_i a_i.
fn hourglass_forces(
    form: galsph::physics::HourglassForm,
    v: impl Fn(usize, Vector<2>) -> Vector<2>,
) -> (Simulation, Vec<Vector<2>>) {
    let method = MethodSection {
        hourglass: Some(0.5),
        hourglass_form: form,
        ..MethodSection::new(0.1).paper()
    };
    let scene = Scene::new(
        RunSection::new(1.0, 0.1),
        method,
        MaterialSection::new(1000.0, 100.0, 0.0),
    )
    .with_gravity([0.0, 0.0])
    .with_fluid(FluidRegion {
        initial_density: Some(InitialDensity::Reference),
        ..FluidRegion::ellipse([0.1, -0.2], [1.0, 0.7])
    });
    let mut sim = scene.build().unwrap();
    for i in 0..sim.n_fluid {
        sim.vel[i] = v(i, sim.pos[i]);
    }
    let a = sim.accelerations().unwrap();
    let f = (0..sim.n_fluid).map(|i| a[i] * sim.mass[i]).collect();
    (sim, f)
}

/// A velocity field with no smoothness: each component uniform in ±1 m/s, from a seeded
/// stream.
fn rough_field(seed: u64) -> impl Fn(usize, Vector<2>) -> Vector<2> {
    move |i, _| {
        let mut x = seed ^ (i as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        Vector::<2>::new(next(), next())
    }
}

/// The adjoint hourglass form is the force of a dissipation function, F = −∂D/∂v with
/// D = ¼ Σ κ u² (`solver/src/simulation/passes/hourglass_adjoint.rs`). So on a free patch
/// its forces are a linear operator of the velocities that is symmetric, w·F(v) = v·F(w),
/// and never does positive work, v·F(v) ≤ 0, for any fields v and w, however rough. Like
/// the pair form it conserves linear and angular momentum, and vanishes on a linear field
/// (linear MLS reproduces it). The pair form's operator is not symmetric: the same check
/// fails for it by orders of magnitude, so this test tells the two apart.
#[test]
fn the_adjoint_hourglass_form_is_a_dissipation_functions_force() {
    use galsph::physics::HourglassForm;
    let dot =
        |a: &[Vector<2>], b: &[Vector<2>]| a.iter().zip(b).map(|(x, y)| x.dot(y)).sum::<f64>();
    let scale = |a: &[Vector<2>], b: &[Vector<2>]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.norm() * y.norm())
            .sum::<f64>()
    };
    let asymmetry = |form| {
        let (sim, fv) = hourglass_forces(form, rough_field(1));
        let (_, fw) = hourglass_forces(form, rough_field(2));
        let v: Vec<Vector<2>> = sim.vel[..sim.n_fluid].to_vec();
        let w: Vec<Vector<2>> = (0..sim.n_fluid)
            .map(|i| rough_field(2)(i, sim.pos[i]))
            .collect();
        ((dot(&w, &fv) - dot(&v, &fw)).abs() / scale(&w, &fv), v, fv)
    };
    // round-off: each force sums a few dozen terms of one size, the products a few hundred
    // (measured: 2.4e-16 for the adjoint form, 4.8e-4 for the pair form)
    let tol = 1e3 * f64::EPSILON;
    let (adjoint, v, fv) = asymmetry(HourglassForm::Adjoint);
    assert!(
        adjoint < tol,
        "adjoint: w·F(v) − v·F(w) = {adjoint:e} of the scale"
    );
    let (pair, _, _) = asymmetry(HourglassForm::Pair);
    assert!(
        pair > 1e6 * tol,
        "the pair form's asymmetry {pair:e} is not told apart"
    );
    for seed in 1..=8 {
        let (sim, f) = hourglass_forces(HourglassForm::Adjoint, rough_field(seed));
        let v = &sim.vel[..sim.n_fluid];
        let work = dot(v, &f);
        assert!(
            work < tol * scale(v, &f),
            "seed {seed}: v·F(v) = {work:e} > 0"
        );
        let total: Vector<2> = f.iter().sum();
        let torque: f64 = (0..sim.n_fluid).map(|i| sim.pos[i].perp(&f[i])).sum();
        let size: f64 = f.iter().map(|x| x.norm()).sum();
        let arm: f64 = (0..sim.n_fluid)
            .map(|i| sim.pos[i].norm() * f[i].norm())
            .sum();
        assert!(total.norm() < tol * size, "seed {seed}: Σ F = {total:?}");
        assert!(
            torque.abs() < tol * arm,
            "seed {seed}: Σ x × F = {torque:e}"
        );
    }
    // a linear field: U + G x, of the rough field's size
    let (_, fl) = hourglass_forces(HourglassForm::Adjoint, |_, x| {
        Vector::<2>::new(0.3 - 0.8 * x.x + 0.5 * x.y, -0.2 + 0.6 * x.x + 0.4 * x.y)
    });
    let linear: f64 = fl.iter().map(|x| x.norm()).sum();
    let rough: f64 = fv.iter().map(|x| x.norm()).sum();
    assert!(
        linear < tol * rough,
        "a linear field: Σ|F| = {linear:e} against {rough:e}"
    );
    assert!(dot(&v, &fv) < 0.0);
}
