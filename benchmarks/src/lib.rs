//! Shared setup for the criterion benches: seeded inputs built outside the timed closures.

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

/// A rayon pool of `threads` threads (0 = all cores).
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}
