//! Particle clouds filling the unit square: regular lattices and seeded jittered ones.

use galsph::Vector;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

/// How the particles of a cloud are placed.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Cell-centred lattice: x = (i + ½) dx.
    Regular,
    /// The lattice with every coordinate moved by a uniform random amount in ±`jitter`·dx,
    /// from a PCG64 stream seeded with `seed`.
    Jittered { jitter: f64, seed: u64 },
}

/// n × n particles filling [0, 1]², dx = 1/n.
pub fn unit_square(n: usize, placement: Placement) -> Vec<Vector<2>> {
    let dx = 1.0 / n as f64;
    let mut rng = match placement {
        Placement::Jittered { seed, .. } => Some(Pcg64::seed_from_u64(seed ^ n as u64)),
        Placement::Regular => None,
    };
    let mut pts = Vec::with_capacity(n * n);
    for j in 0..n {
        for i in 0..n {
            let mut p = Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            if let (Some(rng), Placement::Jittered { jitter, .. }) = (rng.as_mut(), placement) {
                p.x += rng.gen_range(-jitter..=jitter) * dx;
                p.y += rng.gen_range(-jitter..=jitter) * dx;
            }
            pts.push(p);
        }
    }
    pts
}

/// The (n + 1)² lattice nodes i·dx of [0, 1]², corners and edges included: evaluation points
/// between the particles and on the edge of the cloud, where the support is truncated.
pub fn unit_square_nodes(n: usize) -> Vec<Vector<2>> {
    let dx = 1.0 / n as f64;
    (0..=n)
        .flat_map(|j| (0..=n).map(move |i| Vector::<2>::new(i as f64 * dx, j as f64 * dx)))
        .collect()
}
