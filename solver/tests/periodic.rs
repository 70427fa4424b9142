//! Periodic boundaries ([`galsph::periodic`]): a uniform flow through a periodic box stays
//! uniform to round-off, linear momentum is kept to round-off, the same bits for any thread
//! count, a particle on the seam has the row of its image, and the scene keys are refused with
//! one line where they cannot work.

use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, Mode, RunSection, Scene,
};
use galsph::simulation::Simulation;
use galsph::Vector;
use std::f64::consts::TAU;

type V2 = Vector<2>;

/// The unit periodic square at dx = 1/`n`, ρ₀ = 1, c₀ = 10 m/s, μ = 0.01 Pa·s, moving with
/// `velocity` plus `modes`, under the default method (the recommended scheme).
fn periodic_box(n: usize, velocity: [f64; 2], modes: Vec<Mode>, jitter: f64) -> Scene {
    let run = RunSection {
        periodic: Some(galsph::scene::PeriodicSpec {
            x: Some([0.0, 1.0]),
            y: Some([0.0, 1.0]),
        }),
        ..RunSection::new(1.0, 0.1)
    };
    Scene::new(
        run,
        MethodSection::new(1.0 / n as f64),
        MaterialSection::new(1.0, 10.0, 0.01),
    )
    .with_gravity([0.0, 0.0])
    .with_fluid(FluidRegion {
        velocity,
        initial_density: Some(InitialDensity::Reference),
        modes,
        jitter,
        jitter_seed: 3,
        ..FluidRegion::rectangle([0.0, 0.0], [1.0, 1.0])
    })
}

/// The Taylor–Green vortex's velocity as two sine modes (U = 1 m/s, L = 1 m).
fn taylor_green() -> Vec<Mode> {
    vec![
        Mode {
            wavevector: [TAU, TAU],
            velocity: [-0.5, 0.5],
            ..Default::default()
        },
        Mode {
            wavevector: [TAU, -TAU],
            velocity: [0.5, 0.5],
            ..Default::default()
        },
    ]
}

fn momentum(sim: &Simulation) -> V2 {
    (0..sim.n_fluid).map(|i| sim.vel[i] * sim.mass[i]).sum()
}

/// The largest |v − v₀| over the fluid (m/s).
fn deviation(sim: &Simulation, v0: V2) -> f64 {
    sim.vel[..sim.n_fluid]
        .iter()
        .map(|v| (v - v0).norm())
        .fold(0.0, f64::max)
}

/// A uniform flow through the periodic box is a solution of the discrete equations: the
/// lattice is uniform across the seam, so every row is the interior row and the forces, the
/// continuity rate and the stabilisers vanish up to round-off. The velocity stays v₀ to a few
/// ε per step (the bound: 10 ε |v₀| per step), the density ρ₀ to the same, and the lattice
/// translates by v₀t.
#[test]
fn a_uniform_flow_through_a_periodic_box_stays_uniform() {
    let v0 = V2::new(0.3, -0.2);
    let mut sim = periodic_box(24, [v0.x, v0.y], Vec::new(), 0.0)
        .build()
        .unwrap();
    let steps = 300;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let bound = 10.0 * f64::EPSILON * v0.norm() * steps as f64;
    let dv = deviation(&sim, v0);
    assert!(dv <= bound, "max |v − v₀| = {dv:e} > {bound:e}");
    let drho = sim.rho[..sim.n_fluid]
        .iter()
        .map(|r| (r - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        drho <= 10.0 * f64::EPSILON * steps as f64,
        "max |ρ − ρ₀| = {drho:e}"
    );
    // every particle inside the period, and it has gone round: the box crossed the seam
    assert!(sim.pos[..sim.n_fluid]
        .iter()
        .all(|p| (0.0..1.0).contains(&p.x) && (0.0..1.0).contains(&p.y)));
    assert!(sim.time * v0.x.abs() > 1.0 / 24.0, "t = {}", sim.time);
}

/// The Galerkin forces of linear MLS sum to zero (Σ_i ∇N_i = 0 at every quadrature point) and
/// the stabilisers act in pairs or take off their mean, so a periodic flow with no wall and no
/// body force keeps its momentum to round-off: |ΔP| ≤ 10 ε √steps Σ M|v| (the bound of the
/// elliptical drop's momentum gate). A jittered Taylor–Green vortex, 200 steps.
#[test]
fn momentum_is_kept_to_round_off() {
    let mut sim = periodic_box(32, [0.0, 0.0], taylor_green(), 0.2)
        .build()
        .unwrap();
    let p0 = momentum(&sim);
    let scale: f64 = (0..sim.n_fluid)
        .map(|i| sim.mass[i] * sim.vel[i].norm())
        .sum();
    let steps = 200;
    for _ in 0..steps {
        sim.step().unwrap();
    }
    let dp = (momentum(&sim) - p0).norm();
    let bound = 10.0 * f64::EPSILON * (steps as f64).sqrt() * scale;
    assert!(dp <= bound, "|ΔP| = {dp:e} > {bound:e}");
}

/// The same bits for one, two and three threads, with pairs across both seams.
#[test]
fn the_same_bits_for_one_two_and_three_threads() {
    let scene = periodic_box(20, [0.1, 0.05], taylor_green(), 0.1);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut sim = scene.build().unwrap();
            for _ in 0..60 {
                sim.step().unwrap();
            }
            (sim.pos.clone(), sim.vel.clone(), sim.rho.clone())
        })
    };
    let one = run(1);
    assert_eq!(one, run(2), "two threads");
    assert_eq!(one, run(3), "three threads");
}

/// A particle on the seam has the row of its image: the linear-MLS row of every particle of a
/// jittered periodic cloud equals the row of the same particle in the cloud tiled 3 × 3 without
/// periodicity, neighbour by neighbour (images mapped back to their particle). The positions
/// are dyadic, so the tiled copies are exact; only the summation order differs, whence the
/// bound of 100 ε (relative to the row's largest entry).
#[test]
fn a_particle_on_the_seam_has_the_row_of_its_image() {
    use galsph::approx::{Linear, Mls, VolumeWeight};
    use galsph::kernel::CubicSpline;
    use galsph::periodic::Periodicity;
    use galsph::{CellGrid, Cloud, NeighbourList, ShapeFunctions};
    let (n, dx) = (16, 1.0 / 16.0);
    let h = 1.3 * dx;
    let radius = 2.0 * h;
    let periodic = Periodicity::new([Some((0.0, 1.0)), Some((0.0, 1.0))]);
    let mut state = 12345u64;
    let mut jitter = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 54) as f64 - 512.0) / 1024.0 * 0.4 * dx // multiples of 2^-14
    };
    // the first row on the seam itself
    let mut pts: Vec<V2> = (0..n * n)
        .map(|k| V2::new((k % n) as f64 * dx, (k / n) as f64 * dx))
        .collect();
    for p in pts.iter_mut().skip(1) {
        *p = periodic.wrap(*p + V2::new(jitter(), jitter()));
    }
    assert_eq!(pts[0], V2::zeros());
    let vol = vec![dx * dx; pts.len()];
    type A = Mls<Linear, VolumeWeight>;
    let cloud = Cloud {
        positions: &pts,
        volumes: &vol,
        periodic,
    };
    let nbrs = NeighbourList::query(&CellGrid::periodic(&pts, radius, periodic), &pts, radius);
    let sf = ShapeFunctions::compute::<CubicSpline, A>(h, &pts, &cloud, &nbrs).unwrap();
    // the tiled cloud: copy c holds particle k at index c·n² + k
    let tiled: Vec<V2> = (0..9)
        .flat_map(|c| {
            let shift = V2::new((c % 3) as f64 - 1.0, (c / 3) as f64 - 1.0);
            pts.iter().map(move |p| p + shift)
        })
        .collect();
    let tiled_vol = vec![dx * dx; tiled.len()];
    let open = Cloud {
        positions: &tiled,
        volumes: &tiled_vol,
        periodic: Periodicity::none(),
    };
    let tiled_nbrs = NeighbourList::query(&CellGrid::new(&tiled, radius), &pts, radius);
    let tiled_sf = ShapeFunctions::compute::<CubicSpline, A>(h, &pts, &open, &tiled_nbrs).unwrap();
    for k in 0..pts.len() {
        let row = |list: &NeighbourList, sf: &ShapeFunctions<2>, modulo: usize| {
            let mut r: Vec<(usize, f64, V2)> = (list.offsets[k]..list.offsets[k + 1])
                .map(|s| (list.indices[s] as usize % modulo, sf.n[s], sf.grad[s]))
                .collect();
            r.sort_by_key(|e| e.0);
            r
        };
        let (a, b) = (
            row(&nbrs, &sf, pts.len()),
            row(&tiled_nbrs, &tiled_sf, pts.len()),
        );
        assert_eq!(
            a.iter().map(|e| e.0).collect::<Vec<_>>(),
            b.iter().map(|e| e.0).collect::<Vec<_>>(),
            "row {k}: neighbours"
        );
        let n_max = a.iter().map(|e| e.1.abs()).fold(0.0, f64::max);
        let g_max = a.iter().map(|e| e.2.norm()).fold(0.0, f64::max);
        for (x, y) in a.iter().zip(&b) {
            assert!(
                (x.1 - y.1).abs() <= 100.0 * f64::EPSILON * n_max,
                "row {k}: N {} vs {}",
                x.1,
                y.1
            );
            assert!(
                (x.2 - y.2).norm() <= 100.0 * f64::EPSILON * g_max,
                "row {k}: ∇N {} vs {}",
                x.2,
                y.2
            );
        }
    }
}

/// The seam is invisible: the Taylor–Green vortex drifting through the period [0, 1)², and
/// the same flow moved by a quarter period on the same lattice (the modes' phases moved), put
/// corresponding particles at the same place after 80 steps up to round-off. The seam crosses
/// different parts of the flow in the two runs, so a pass that missed or mistook the pairs
/// across it would move the particles near it differently.
#[test]
fn moving_the_flow_across_the_seam_moves_nothing_else() {
    let n = 24;
    let shift = 6; // lattice sites: a quarter period
    let offset = shift as f64 / n as f64;
    let flow = |offset: f64| {
        let mut modes = taylor_green();
        for m in &mut modes {
            m.phase = m.wavevector[0] * offset + m.wavevector[1] * offset;
        }
        let mut sim = periodic_box(n, [0.1, 0.05], modes, 0.0).build().unwrap();
        for _ in 0..80 {
            sim.step().unwrap();
        }
        sim
    };
    let (a, b) = (flow(0.0), flow(offset));
    // particle (i, j) of the moved run carries the flow of particle (i + 6, j + 6) of the first
    let mut worst: f64 = 0.0;
    for j in 0..n {
        for i in 0..n {
            let p = a.pos[((j + shift) % n) * n + (i + shift) % n];
            let q = b.pos[j * n + i];
            let d = (p - q).map(|c| c - offset);
            worst = worst.max(d.map(|c| c - c.round()).norm());
        }
    }
    let bound = 1e3 * f64::EPSILON; // a thousand ulps of the unit period
    assert!(
        worst <= bound,
        "largest distance between corresponding particles {worst:e} m > {bound:e}"
    );
}

/// The same with walls: a channel periodic in x with no-slip dummy walls at y = 0 and y = ½,
/// a flow that varies along x moved by a quarter period along x. The wall nodes' state comes
/// from the fluid in front of them, across the seam too.
#[test]
fn moving_a_channel_flow_across_the_seam_moves_nothing_else() {
    use galsph::scene::WallSpec;
    use galsph::walls::{Side, Slip};
    let n = 24;
    let rows = n / 2;
    let shift = 6;
    let offset = shift as f64 / n as f64;
    let flow = |offset: f64| {
        let modes = vec![Mode {
            wavevector: [TAU, 0.0],
            phase: TAU * offset,
            velocity: [0.2, 0.1],
            ..Default::default()
        }];
        let mut scene = periodic_box(n, [0.0, 0.0], modes, 0.0);
        scene.run.periodic = Some(galsph::scene::PeriodicSpec {
            x: Some([0.0, 1.0]),
            y: None,
        });
        scene.fluids[0].max = Some([1.0, 0.5]);
        let wall = |y: f64, side: Side| {
            WallSpec::polyline(vec![[-0.2, y], [1.2, y]], side).with_slip(Slip::NoSlip)
        };
        let mut sim = scene
            .with_wall(wall(0.0, Side::Left))
            .with_wall(wall(0.5, Side::Right))
            .build()
            .unwrap();
        for _ in 0..80 {
            sim.step().unwrap();
        }
        sim
    };
    let (a, b) = (flow(0.0), flow(offset));
    assert_eq!(a.n_fluid, n * rows);
    let mut worst: f64 = 0.0;
    for j in 0..rows {
        for i in 0..n {
            let p = a.pos[j * n + (i + shift) % n];
            let q = b.pos[j * n + i];
            let dx = (p.x - q.x) - offset;
            worst = worst.max((dx - dx.round()).abs()).max((p.y - q.y).abs());
        }
    }
    let bound = 1e3 * f64::EPSILON;
    assert!(
        worst <= bound,
        "largest distance between corresponding particles {worst:e} m > {bound:e}"
    );
}

/// What cannot work is refused with a one-line error naming the key.
#[test]
fn impossible_periods_are_refused_with_their_key() {
    let refused = |scene: Scene, key: &str| {
        let e = scene
            .build()
            .err()
            .unwrap_or_else(|| panic!("{key}: built"));
        assert!(
            e.to_string().contains(key) && !e.to_string().contains('\n'),
            "{e}"
        );
    };
    let mut short = periodic_box(24, [0.0, 0.0], Vec::new(), 0.0);
    short.run.periodic.as_mut().unwrap().x = Some([0.0, 0.1]);
    refused(short, "run.periodic.x");
    let mut outside = periodic_box(24, [0.0, 0.0], Vec::new(), 0.0);
    outside.fluids[0].max = Some([1.5, 1.0]);
    refused(outside, "run.periodic");
    let mut inlet = periodic_box(24, [0.0, 0.0], Vec::new(), 0.0);
    inlet.inlets.push(galsph::scene::InletSpec::new(
        [0.2, 0.2],
        [0.2, 0.4],
        [1.0, 0.0],
    ));
    refused(inlet, "inlet[0].velocity");
    let mut budget = periodic_box(24, [0.0, 0.0], Vec::new(), 0.0).with_gravity([1.0, 0.0]);
    budget.run.energy_budget = true;
    refused(budget, "run.energy_budget");
    let mut reversed = periodic_box(24, [0.0, 0.0], Vec::new(), 0.0);
    reversed.run.periodic.as_mut().unwrap().y = Some([1.0, 0.0]);
    refused(reversed, "run.periodic.y");
}
