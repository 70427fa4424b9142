//! Walls: their geometry (polylines, circular arcs, full circles) and the two wall treatments.
//!
//! - [`WallTreatment::Particle`]: the paper's particle walls (§3.2, eq. 33): one layer of fixed
//!   wall particles on the wall line, spacing dx, each with a boundary area A_k and the fluid's
//!   outward normal n_k. They are nodes of the approximation (carrying the wall velocity) and the
//!   quadrature points of the boundary term Σ_k N_i(x_k) σ_k n_k A_k; their density follows the
//!   continuity equation at their position, which sets their pressure.
//! - [`WallTreatment::Dummy`]: layers of dummy particles filling the wall to one support radius
//!   (Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057, eq. 27–28), with pressure extrapolated
//!   from the fluid. They extend the domain quadrature of eq. 32 into the wall.
//!
//! Both come free-slip or no-slip per wall.

mod geometry;

pub use geometry::{Side, WallShape};

use crate::math::Vector;
use serde::{Deserialize, Serialize};

/// The wall treatment of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallTreatment {
    /// The paper's particle walls with the eq. 33 boundary term.
    Particle,
    /// Dummy particles with extrapolated pressure (Adami et al. 2012).
    Dummy,
}

/// The tangential condition at a wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Slip {
    /// Zero velocity at the wall.
    #[default]
    NoSlip,
    /// Zero normal velocity, free tangential velocity.
    FreeSlip,
}

/// A wall: a shape and its slip condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub shape: WallShape,
    pub slip: Slip,
}

/// The fixed particles that represent the walls of a run.
#[derive(Clone, Debug, Default)]
pub struct WallParticles {
    pub positions: Vec<Vector<2>>,
    /// Unit normal pointing from the wall into the fluid.
    pub normals: Vec<Vector<2>>,
    /// Boundary length per unit depth A_k (m), for the eq. 33 term of particle walls; the lattice
    /// area dx² for dummy particles.
    pub measure: Vec<f64>,
    pub slip: Vec<Slip>,
}

impl WallParticles {
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// One layer of particles on every wall line at spacing ≈ dx (the paper's particle walls).
    pub fn on_lines(walls: &[Wall], dx: f64) -> Self {
        let mut out = Self::default();
        for w in walls {
            for (p, n, a) in w.shape.sample(dx) {
                out.positions.push(p);
                out.normals.push(n);
                out.measure.push(a);
                out.slip.push(w.slip);
            }
        }
        out
    }

    /// Dummy particles on the lattice (i + ½)dx that lie behind a wall, within `thickness` of it
    /// (Adami et al. 2012). A lattice site claimed by two walls is kept once, for the first.
    pub fn dummy_layers(walls: &[Wall], dx: f64, thickness: f64) -> Self {
        let mut out = Self::default();
        let mut taken = std::collections::HashSet::new();
        for w in walls {
            let (lo, hi) = w.shape.bounding_box();
            let (lo, hi) = (lo.add_scalar(-thickness), hi.add_scalar(thickness));
            let (i0, i1) = ((lo.x / dx).floor() as i64, (hi.x / dx).ceil() as i64);
            let (j0, j1) = ((lo.y / dx).floor() as i64, (hi.y / dx).ceil() as i64);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let p = Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                    let (d, n) = w.shape.signed_distance(&p);
                    if d < 0.0 && -d < thickness && taken.insert((i, j)) {
                        out.positions.push(p);
                        out.normals.push(n);
                        out.measure.push(dx * dx);
                        out.slip.push(w.slip);
                    }
                }
            }
        }
        out
    }
}
