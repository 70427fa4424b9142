//! Walls: their geometry (polylines, circular arcs, full circles) and the two wall treatments.
//!
//! - [`WallTreatment::Particle`]: the paper's particle walls (§3.2, eq. 33): one layer of fixed
//!   wall particles on the wall line, spacing dx, each with a boundary area A_k and the fluid's
//!   outward normal n_k. They are nodes of the approximation (carrying the wall velocity) and the
//!   quadrature points of the boundary term Σ_k N_i(x_k) σ_k n_k A_k. Their pressure is
//!   extrapolated from the fluid as for dummies, and the force on a fluid node next to them is
//!   corrected so that a uniform pressure gives none (see the force pass in `simulation/step.rs`).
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
    /// Zero velocity at the wall, through the viscous stress: with dummy walls an inviscid
    /// fluid (μ = 0), which has no tangential condition, runs the same as with free slip.
    #[default]
    NoSlip,
    /// Zero normal velocity, free tangential velocity.
    FreeSlip,
}

/// `method.wall_velocities`: when the wall nodes take their velocities from the fluid's.
///
/// The wall state pass mirrors the fluid's v^{k−½} into the wall nodes at the start of a step;
/// the continuity rate and eq. 36 then run after the kick, on the fluid's v^{k+½}. With
/// [`WallVelocities::AfterKick`] (the default) the wall velocities are taken again from
/// v^{k+½} after the kick (and from the predicted v* for the viscous stress), so that every
/// pass mirrors the fluid velocities it is used with; with [`WallVelocities::StepStart`] they
/// keep those of the step's start, a step behind the fluid's. Measured (README, "Known
/// limitations"): the lag is an energy source in a tank at rest (the energy budget of a column
/// at H/dx = 20 closes to 1.6e-8 M g H over 40 s after the kick; with the lag what no term
/// holds grows to 3.9e-5 M g H, and the kinetic energy's last quarter over its third is 9.9
/// against 1.76), and the mould filling's gated run had fewer fluid particles behind a wall
/// after the kick (835 against 1 382 particle-steps at w/dx = 28, measured while the no-slip
/// dummies still mirrored −ṽ into the continuity rate), but more at w/dx = 8 (1 180
/// against 281) and at the paper's c₀ = 1 000 m/s (787 against 0): the lag's stale approach
/// speed stiffens a wall against a decelerating jet, by accident of the time integration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallVelocities {
    /// The velocities of the step's start, from v^{k−½}, for every pass of the step.
    StepStart,
    /// Taken again from v* for the viscous stress and from v^{k+½} after the kick.
    #[default]
    AfterKick,
}

/// `method.wall_pressure`: what the pressure extrapolated to a wall node (Adami, Hu & Adams
/// 2012, eq. 27) takes for the fluid's acceleration normal to the wall.
///
/// Eq. 27 integrates the normal momentum balance ∂p/∂n = ρ (g − a)·n from the fluid to the
/// wall node with a the *wall's* acceleration (zero for a fixed wall). Fluid that slides along
/// a curved wall accelerates towards the centre of curvature although the wall does not move:
/// a_n = κ |v_t|² (κ the wall's signed curvature, [`WallShape::curvature`]; v_t the fluid's
/// velocity along the wall), and a wall that leaves it out pushes only once the fluid has been
/// squeezed against it. A jet running along the cavity of the mould filling at 18 m/s, R = 5 cm,
/// needs 6 500 m/s² of it, 660 g. Along straight walls the two are the same to the bit.
///
/// Measured, the centripetal part is not the default: in a tank in rigid rotation (R = 1 m,
/// ωR = 1 m/s, c₀ = 10 m/s, dx = R/20, free-slip, three turns) it held the pressure profile
/// worse (L2 error 4.2 % of ρ₀ω²R²/2 at the end against 2.6 %) and lost more of the rotation
/// (ω 0.907 against 0.923 of the initial); in the mould filling it counted fewer penetrations
/// in three runs and more in two (README).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallPressure {
    /// Eq. 27 as published for a fixed wall: the fluid's acceleration left out, only g (the
    /// default).
    #[default]
    Hydrostatic,
    /// p_w = [Σ_f p_f W_wf + Σ_f ρ_f (g − κ |v_t,f|² n)·(x_w − x_f) W_wf] / Σ_f W_wf: the
    /// centripetal acceleration of the fluid in front of a curved wall.
    Centripetal,
}

/// `method.wall_mirror`: how the fluid velocity ṽ interpolated in front of a wall node
/// (Adami, Hu & Adams 2012) is carried to the node, for every pass but a no-slip wall's
/// viscous stress.
///
/// A free-slip wall bears no shear. Along a straight wall that makes the tangential velocity
/// even about the wall line, which the plain mirror gives. Along a curved wall of signed
/// curvature κ it makes u_t / r even, r the distance from the centre of curvature (the shear
/// rate r ∂(u_t/r)/∂r of a flow along a circle): the tangential velocity at the node, depth d
/// behind the line, is ṽ's times (1 + κ d) / (1 − κ s̃), s̃ the kernel-weighted mean distance
/// of the fluid it came from in front of the line. A rigid rotation then continues into the
/// wall as itself, and a circular free-slip wall at rest does no work on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WallMirror {
    /// ṽ as it is, its normal part reversed at a dummy (the default).
    #[default]
    Plain,
    /// ṽ's tangential part scaled by (1 + κ d) / (1 − κ s̃): the same along straight walls.
    Curved,
}

/// A wall: a shape and its slip condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub shape: WallShape,
    pub slip: Slip,
    /// The velocity of a no-slip wall sliding along itself (m/s; zero at rest).
    pub velocity: Vector<2>,
}

/// The tangential part of wall `w`'s sliding velocity at a node of normal `n`.
fn sliding(w: &Wall, n: Vector<2>) -> Vector<2> {
    w.velocity - n * w.velocity.dot(&n)
}

/// The fixed particles that represent the walls of a run.
#[derive(Clone, Debug, Default)]
pub struct WallParticles {
    pub positions: Vec<Vector<2>>,
    /// Unit normal pointing from the wall into the fluid.
    pub normals: Vec<Vector<2>>,
    /// How far behind its wall line each particle lies along its normal (m, ≥ 0; 0 on the
    /// line): a fluid node is in front of the wall, for this particle, when
    /// (x_f − x_w)·n ≥ depth, i.e. in front of the line through the nearest wall point.
    pub depth: Vec<f64>,
    /// Boundary length per unit depth A_k (m), for the eq. 33 term of particle walls; the lattice
    /// area dx² for dummy particles.
    pub measure: Vec<f64>,
    /// The signed curvature of the particle's wall line (1/m, [`WallShape::curvature`]), for
    /// the centripetal part of the extrapolated pressure ([`WallPressure::Centripetal`]).
    pub curvature: Vec<f64>,
    pub slip: Vec<Slip>,
    /// The wall's sliding velocity at each node: its tangential part (m/s; zero at rest).
    pub velocity: Vec<Vector<2>>,
    /// The walls these particles represent, for the clearance constraint
    /// ([`WallParticles::keep_clear`]).
    pub walls: Vec<Wall>,
}

impl WallParticles {
    /// Heap bytes of the per-particle arrays (the wall list itself is left out).
    pub fn heap_bytes(&self) -> usize {
        use crate::simulation::memory::vec_bytes;
        vec_bytes(&self.positions)
            + vec_bytes(&self.normals)
            + vec_bytes(&self.depth)
            + vec_bytes(&self.measure)
            + vec_bytes(&self.curvature)
            + vec_bytes(&self.slip)
            + vec_bytes(&self.velocity)
    }

    pub fn len(&self) -> usize {
        self.positions.len()
    }

    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Keeps the particles at positions where `keep` holds.
    pub fn retain(&mut self, keep: impl Fn(&Vector<2>) -> bool) {
        let kept: Vec<bool> = self.positions.iter().map(&keep).collect();
        let mut k = kept.iter();
        self.positions.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.normals.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.measure.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.slip.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.velocity.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.depth.retain(|_| *k.next().unwrap());
        let mut k = kept.iter();
        self.curvature.retain(|_| *k.next().unwrap());
    }

    /// One layer of particles on every wall line at spacing ≈ dx (the paper's particle walls).
    pub fn on_lines(walls: &[Wall], dx: f64) -> Self {
        let mut out = Self {
            walls: walls.to_vec(),
            ..Self::default()
        };
        for w in walls {
            for (p, n, a) in w.shape.sample(dx) {
                out.positions.push(p);
                out.normals.push(n);
                out.depth.push(0.0);
                out.measure.push(a);
                out.curvature.push(w.shape.curvature());
                out.slip.push(w.slip);
                out.velocity.push(sliding(w, n));
            }
        }
        out
    }

    /// Dummy particles behind every wall, within `thickness` of it (Adami et al. 2012): for
    /// polylines the lattice sites (i + ½)dx, for arcs and circles rings that follow the wall
    /// ([`WallShape::dummy_rings`]). A lattice cell claimed by an earlier wall is not filled
    /// again.
    pub fn dummy_layers(walls: &[Wall], dx: f64, thickness: f64) -> Self {
        let mut out = Self {
            walls: walls.to_vec(),
            ..Self::default()
        };
        let mut taken = std::collections::HashSet::new();
        let cell = |p: &Vector<2>| ((p.x / dx).floor() as i64, (p.y / dx).floor() as i64);
        for w in walls {
            if let Some(rings) = w.shape.dummy_rings(dx, thickness) {
                let mine: Vec<_> = rings
                    .into_iter()
                    .filter(|(p, _, _)| !taken.contains(&cell(p)))
                    .collect();
                for (p, n, depth) in mine {
                    taken.insert(cell(&p));
                    out.positions.push(p);
                    out.normals.push(n);
                    out.depth.push(depth);
                    out.measure.push(dx * dx);
                    out.curvature.push(w.shape.curvature());
                    out.slip.push(w.slip);
                    out.velocity.push(sliding(w, n));
                }
                continue;
            }
            let (lo, hi) = w.shape.bounding_box();
            let (lo, hi) = (lo.add_scalar(-thickness), hi.add_scalar(thickness));
            let (i0, i1) = ((lo.x / dx).floor() as i64, (hi.x / dx).ceil() as i64);
            let (j0, j1) = ((lo.y / dx).floor() as i64, (hi.y / dx).ceil() as i64);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let p = Vector::<2>::new((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                    let (d, n, near) = w.shape.nearest(&p);
                    if d < 0.0 && -d < thickness && taken.insert((i, j)) {
                        out.positions.push(p);
                        out.normals.push(n);
                        // along the normal: beyond an open end of a polyline that is less than
                        // the distance to the end point
                        out.depth.push((near - p).dot(&n));
                        out.measure.push(dx * dx);
                        out.curvature.push(w.shape.curvature());
                        out.slip.push(w.slip);
                        out.velocity.push(sliding(w, n));
                    }
                }
            }
        }
        out
    }

    /// The clearance constraint, a safeguard the paper does not state: a fluid particle that
    /// ends a step less than `clearance` (m) in front of a wall line — or behind it, by less
    /// than `band` (m) — is moved back along the wall normal to `clearance`, and the part of
    /// its velocity towards the wall is removed. Returns whether it was moved. Particles
    /// further behind a wall than `band` are left where they are (and counted as penetrations
    /// by the studies): near the open end of a polyline the side is ambiguous.
    pub fn keep_clear(
        &self,
        x: &mut Vector<2>,
        v: &mut Vector<2>,
        clearance: f64,
        band: f64,
    ) -> bool {
        let mut moved = false;
        for w in &self.walls {
            let (d, n) = w.shape.signed_distance(x);
            if d < clearance && d > -band {
                *x += n * (clearance - d);
                let vn = v.dot(&n);
                if vn < 0.0 {
                    *v -= n * vn;
                }
                moved = true;
            }
        }
        moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_constraint_puts_particles_back_in_front_of_the_wall() {
        // a floor along y = 0 with the fluid above it (left of the direction +x)
        let floor = Wall {
            shape: WallShape::Polyline {
                points: vec![Vector::<2>::new(-1.0, 0.0), Vector::<2>::new(1.0, 0.0)],
                fluid: Side::Left,
            },
            velocity: Vector::<2>::zeros(),
            slip: Slip::FreeSlip,
        };
        let walls = WallParticles::on_lines(&[floor], 0.1);
        let (clearance, band) = (0.025, 0.26);
        let down_right = Vector::<2>::new(0.5, -2.0);

        // slightly behind the wall, moving into it: back to the clearance, normal speed gone
        let (mut x, mut v) = (Vector::<2>::new(0.3, -0.01), down_right);
        assert!(walls.keep_clear(&mut x, &mut v, clearance, band));
        assert!((x.y - clearance).abs() <= 4.0 * f64::EPSILON && x.x == 0.3);
        assert_eq!(v, Vector::<2>::new(0.5, 0.0));

        // inside the clearance but moving away: moved, velocity kept
        let (mut x, mut v) = (Vector::<2>::new(0.3, 0.01), Vector::<2>::new(0.0, 1.0));
        assert!(walls.keep_clear(&mut x, &mut v, clearance, band));
        assert_eq!(v, Vector::<2>::new(0.0, 1.0));

        // clear of the wall, or far behind it (beyond the band): untouched
        for y in [0.05, -0.5] {
            let (mut x, mut v) = (Vector::<2>::new(0.3, y), down_right);
            assert!(!walls.keep_clear(&mut x, &mut v, clearance, band));
            assert_eq!((x, v), (Vector::<2>::new(0.3, y), down_right));
        }
    }
}
