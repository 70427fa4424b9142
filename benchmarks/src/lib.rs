//! Shared setup for the criterion benches: seeded inputs built outside the timed closures.

use galsph::approx::ApproxKind;
use galsph::kernel::KernelKind;
use galsph::method::Scheme;
use galsph::scene::{
    FluidRegion, InitialDensity, MaterialSection, MethodSection, RunSection, Scene,
};
use galsph::Vector;
use galsph_verify::cases::cloud::{unit_square, Placement};

/// A jittered (±30 % of dx) cloud of about `particles` particles in the unit square, with its
/// spacing dx and uniform volumes dx².
pub fn jittered_cloud(particles: usize) -> (Vec<Vector<2>>, Vec<f64>, f64) {
    let n = (particles as f64).sqrt().round() as usize;
    let dx = 1.0 / n as f64;
    let pts = unit_square(
        n,
        Placement::Jittered {
            jitter: 0.3,
            seed: 1,
        },
    );
    let vols = vec![dx * dx; pts.len()];
    (pts, vols, dx)
}

/// The particle counts of the size-scaling benches: 10k, 100k and 1M, or the comma-separated
/// list in `GALSPH_BENCH_SIZES`.
pub fn bench_sizes() -> Vec<usize> {
    match std::env::var("GALSPH_BENCH_SIZES") {
        Ok(list) => list
            .split(',')
            .map(|n| {
                n.trim()
                    .parse()
                    .expect("GALSPH_BENCH_SIZES: comma-separated particle counts")
            })
            .collect(),
        Err(_) => vec![10_000, 100_000, 1_000_000],
    }
}

/// One thread and all threads (just one when the machine has one core).
pub fn thread_counts() -> Vec<usize> {
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    if all > 1 {
        vec![1, all]
    } else {
        vec![1]
    }
}

/// A rayon pool of `threads` threads (0 = all cores).
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

/// A 2D drop of about `particles` particles in rigid rotation (1 rad/s), no gravity, no walls:
/// a flow that moves the particles (so neighbour lists are rebuilt as in a real run) without
/// ever becoming violent, for timing whole steps, with the studies' h/dx for the approximation.
/// The paper's scheme, without stabilisers (the stabilisers bench times those).
pub fn rotating_drop(
    particles: usize,
    approximation: ApproxKind,
) -> galsph::simulation::Simulation {
    rotating_drop_with(particles, approximation, Scheme::Paper)
}

/// [`rotating_drop`] with linear MLS, the kernel `kernel` and the mass matrix `mass`: the step
/// bench's mass-matrix group.
pub fn rotating_drop_mass(
    particles: usize,
    kernel: KernelKind,
    mass: galsph::mass::MassTreatment,
) -> galsph::simulation::Simulation {
    let mut sim_scene = rotating_drop_scene(particles, ApproxKind::MlsLinear, Scheme::Paper);
    sim_scene.method = MethodSection {
        kernel,
        h_over_dx: galsph_verify::cases::h_over_dx(kernel, ApproxKind::MlsLinear),
        ..sim_scene.method.clone()
    }
    .with_mass(mass);
    sim_scene.build().expect("bench scene is valid")
}

/// [`rotating_drop`] with the stabilisers of `scheme`.
pub fn rotating_drop_with(
    particles: usize,
    approximation: ApproxKind,
    scheme: Scheme,
) -> galsph::simulation::Simulation {
    rotating_drop_scene(particles, approximation, scheme)
        .build()
        .expect("bench scene is valid")
}

/// The scene of [`rotating_drop_with`].
pub fn rotating_drop_scene(particles: usize, approximation: ApproxKind, scheme: Scheme) -> Scene {
    let radius = 1.0;
    let dx = (std::f64::consts::PI * radius * radius / particles as f64).sqrt();
    let stabilised = match scheme {
        Scheme::Paper => MethodSection::new(dx).paper(),
        Scheme::Recommended => MethodSection::new(dx),
    };
    let method = MethodSection {
        // the studies' h/dx: 1.3 (cubic spline), 1.6 for quadratic MLS
        h_over_dx: galsph_verify::cases::h_over_dx(KernelKind::CubicSpline, approximation),
        approximation,
        ..stabilised
    };
    let drop = FluidRegion {
        initial_density: Some(InitialDensity::Reference),
        velocity_gradient: [[0.0, -1.0], [1.0, 0.0]],
        ..FluidRegion::circle([0.0, 0.0], radius)
    };
    Scene::new(
        RunSection::new(1.0, 1.0),
        method,
        MaterialSection::new(1000.0, 20.0, 0.0),
    )
    .with_gravity([0.0, 0.0])
    .with_fluid(drop)
}

/// The dam break at a/dx = `resolution` with linear MLS W_V and dummy walls (the studies'
/// gated configuration) and the stabilisers of `stabilisers`, built: the scene the stabiliser
/// benches, `pass_profile` and `scheme_cost` time.
pub fn dam_break(
    resolution: usize,
    stabilisers: galsph_verify::cases::Stabilisation,
) -> galsph::simulation::Simulation {
    use galsph::approx::WeightingKind;
    use galsph::walls::WallTreatment;
    use galsph_verify::cases::dam_break::DamBreakCase;
    DamBreakCase {
        stabilisers,
        ..DamBreakCase::standard(
            resolution,
            ApproxKind::MlsLinear,
            WeightingKind::Volume,
            WallTreatment::Dummy,
        )
    }
    .build()
}

/// The process's peak resident set (KiB), from /proc (0 where there is none).
pub fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

/// Steps a benched run whose state is kept from `start` to 200 steps after it: it is put back
/// to `start` when it gets there (a copy, negligible against a step), so that a scheme that is
/// not stable for long (Galerkin classic SPH, the paper's scheme in an impact) is timed on
/// states like its first ones.
pub struct CyclingRun {
    pub sim: galsph::simulation::Simulation,
    start: galsph::run::Snapshot,
}

impl CyclingRun {
    /// Takes `sim`'s state as the start.
    pub fn new(sim: galsph::simulation::Simulation) -> Self {
        let start = galsph::run::Snapshot::take(&sim);
        Self { sim, start }
    }

    /// One step on `pool`.
    pub fn step(&mut self, pool: &rayon::ThreadPool) {
        if self.sim.steps >= self.start.step + 200 {
            self.start.restore(&mut self.sim);
        }
        time_steps(&mut self.sim, pool, 1, "bench step");
    }
}

/// The benches' one stepping loop: `steps` steps of `sim` on `pool`, with no outputs and no
/// observer (what a bench times is the step alone; runs with outputs go through the harness's
/// run loop, `galsph_verify::runner`). Returns the wall time (s). A failed step panics naming
/// `what`: a bench input that cannot step is a broken bench.
pub fn time_steps(
    sim: &mut galsph::simulation::Simulation,
    pool: &rayon::ThreadPool,
    steps: u64,
    what: &str,
) -> f64 {
    let start = std::time::Instant::now();
    for _ in 0..steps {
        pool.install(|| sim.step())
            .unwrap_or_else(|e| panic!("{what}: {e}"));
    }
    start.elapsed().as_secs_f64()
}
